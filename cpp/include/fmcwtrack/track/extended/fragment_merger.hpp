// FragmentMerger: the refine step between association and update. An extended object split by
// the clustering arrives as several clusters; an unassigned cluster that is another piece of a
// matched track's object joins that track's measurement (count-weighted means, union box) and
// seeds nothing. Three rules (tracker_params.hpp) decide what a piece is:
//  - FragmentRule: its centroid inside the predicted box grown by fragment_margin_m;
//  - StaticMergeRule: for a static track, within static_merge_margin_m and the same radial
//    velocity (within duplicate_speed_mps);
//  - MovingMergeRule: for a moving track, within moving_merge_margin_m and the radial velocity
//    the track's velocity gives there (rigid body), with Doppler of its own;
// and HoldOutRule keeps a static-looking cluster beside a slow mover out (not merged, no birth).
// The nearest track wins a cluster (ties: the older track). Writes fragments_merged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/motion.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/association/cluster_index.hpp"
#include "fmcwtrack/track/extended/extent_model.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/track_frame.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class FragmentMerger {
 public:
  void configure(const TrackerCapacity& capacity, const TrackerParams& p);  // allocates

  // Predict stage, per track: static (predicted ground speed below static_merge_speed_mps, with
  // the static merge rule on).
  void prepare_track(std::size_t t, const Track& track, const EgoMotion* ego) noexcept;
  Span<const std::uint8_t> static_flags(std::size_t nt) const noexcept {
    return {track_static_.data(), nt};
  }

  // The measurement of every matched track: its cluster plus the fragments it takes.
  void run(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
           Span<const std::int32_t> track_match, Span<const std::int32_t> cluster_match,
           const ClusterIndex& index, const ClusterFeatures* clusters, const ExtentModel& extent,
           const EgoMotion* ego, TrackerStats* stats) noexcept;

  Span<const ClusterFeatures> merged(std::size_t nt) const noexcept { return {merged_.data(), nt}; }
  bool is_fragment(std::size_t c) const noexcept { return fragment_of_[c] >= 0; }
  bool held_out(std::size_t c) const noexcept { return fragment_of_[c] == kHeldOut; }

 private:
  static constexpr std::int32_t kHeldOut = -2;  // fragment_of_ of a held-out cluster
  void search(std::size_t t, const Track& track, const ClusterFeatures& p,
              Span<const std::int32_t> cluster_match, const ClusterIndex& index,
              const ClusterFeatures* clusters, const EgoMotion* ego) noexcept;

  bool on_ = false;
  float fragment_m_ = 0.0f, static_m_ = 0.0f, moving_m_ = 0.0f;
  float static_speed_ = 0.0f, static_tol_ = 0.0f, moving_tol_ = 0.0f, min_doppler_ = 0.0f;
  float hold_out_speed_ = 0.0f;
  std::vector<ClusterFeatures> merged_;                    // per track
  std::vector<std::uint8_t> track_static_, has_fragment_;  // per track
  std::vector<std::int32_t> fragment_of_;  // per cluster: owner track, -1 or kHeldOut
  std::vector<float> fragment_d2_;         // per cluster: squared distance to the owner
  std::vector<std::int32_t> order_;        // fragments in merge order
};

}  // namespace fmcwtrack
