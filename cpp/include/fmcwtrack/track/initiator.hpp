// TrackInitiator: births. Every candidate cluster (unassigned, not a fragment, not held out, not
// excluded: the tracker decides) inside the field of view seeds a tentative track, in a canonical
// order (by content, so that ids do not depend on the input order), until max_tracks is reached
// (births_dropped). Writes born and births_dropped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/filter_stage.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/track_frame.hpp"
#include "fmcwtrack/track/track_manager.hpp"

namespace fmcwtrack {

class TrackInitiator {
 public:
  void configure(std::size_t max_clusters);  // allocates
  void clear() noexcept { n_ = 0; }
  void add(std::size_t cluster) noexcept { candidates_[n_++] = static_cast<std::int32_t>(cluster); }

  // Seeds the candidates in the field of view; new tracks get ids from *next_id.
  void spawn(const ClusterFeatures* clusters, double time_s, const TrackManager& manager,
             const FilterStage& filter, BoundedVector<Track>* tracks, std::uint64_t* next_id,
             TrackerStats* stats) noexcept;
  // The clusters spawn() tried, in its order (those that did not become a track hit capacity).
  Span<const std::int32_t> tried() const noexcept { return {candidates_.data(), n_}; }

 private:
  struct KeyIndex {
    float key;
    std::int32_t index;
  };
  std::size_t n_ = 0;
  std::vector<std::int32_t> candidates_;
  std::vector<KeyIndex> keys_;
};

}  // namespace fmcwtrack
