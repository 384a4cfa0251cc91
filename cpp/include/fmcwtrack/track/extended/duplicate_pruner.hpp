// DuplicatePruner (DuplicateRule): two tracks of one object, the younger goes. A track whose box
// (grown by fragment_margin_m, or for two static tracks by half of static_merge_margin_m, or for
// two moving ones by half of moving_merge_margin_m, if larger) overlaps the grown box of an older
// confirmed track is its duplicate when their velocities differ by less than duplicate_speed_mps,
// or (rigid-body duplicates, MovingMergeRule) when both move, the younger has fewer than
// moving_duplicate_max_hits hits, each velocity gives the other's radial velocity within
// moving_merge_speed_mps and both show Doppler of their own. Off when no margin is set.
// Static extent (StaticExtentRule): two static tracks (static_track()) are judged by the size
// prior instead: one object when the union of their boxes fits one static object, the boxes lie
// within static_extent_gap_m and one of them is extended (a track that is not extended goes,
// even when it is the older; of two extended ones the one with fewer hits); otherwise never
// duplicates, unless both are narrow sections of a rail (then the rules above decide).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/motion.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class DuplicatePruner {
 public:
  void configure(std::size_t max_tracks, const TrackerParams& p);  // allocates
  // Marks the duplicates among tracks (in id order); `is_static`: FragmentMerger's flags.
  void run(Span<const Track> tracks, Span<const std::uint8_t> is_static,
           const EgoMotion* ego) noexcept;
  bool duplicate(std::size_t t) const noexcept { return duplicate_[t] != 0; }

  // Whether an axis-aligned box of width w (along x) and height h (along y) fits the
  // axis-aligned box of one static object of the size prior at some heading.
  bool fits_prior(float w, float h) const noexcept;

 private:
  enum class StaticPair : std::uint8_t { kOneObject, kTwo, kLine };
  StaticPair judge_static(const TrackState& a, const TrackState& b) const noexcept;
  // The one of tracks i (a, the older) and j that goes when they are one static object.
  std::size_t static_loser(const Track& a, std::size_t i, const Track& b,
                           std::size_t j) const noexcept;
  // Headings of the size prior's test, 0 to 90 degrees.
  static constexpr int kHeadings = 19;

  struct KeyIndex {
    float key;
    std::int32_t index;
  };
  bool on_ = false;
  float fragment_m_ = 0.0f, static_m_ = 0.0f, moving_m_ = 0.0f;
  float speed_ = 0.0f, moving_tol_ = 0.0f, min_doppler_ = 0.0f;
  int max_hits_ = 0;
  bool extent_on_ = false;
  float extent_gap_ = 0.0f, extent_min_len_ = 0.0f, extent_line_ = 0.0f, extent_doppler_ = 0.0f;
  std::array<float, kHeadings> prior_w_{}, prior_h_{};  // the prior's box at each heading
  std::vector<std::uint8_t> duplicate_;
  std::vector<KeyIndex> keys_;       // per track: (px, index), sorted
  std::vector<std::int32_t> order_;  // track indices by px
  std::vector<float> sorted_px_;     // track px in order_
};

}  // namespace fmcwtrack
