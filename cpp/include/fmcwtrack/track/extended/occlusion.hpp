// Occlusion: what an unmatched track hides, and what hides it.
//  - MergedCoast (MergedCoastRule): an unmatched confirmed track whose predicted centroid lies
//    inside the measured box (grown by fragment_margin_m) of another track's matched measurement
//    is most likely merged into that cluster (two objects close together), not gone: it is
//    `hidden` and survives merged_coast_s after its last hit (TrackManager::should_delete).
//  - BirthExclusion (BirthExclusionRule): unassigned clusters within birth_exclusion_m of an
//    unmatched track's prediction seed no track (most likely that track's object on a
//    poor-similarity frame: the track coasts instead of being duplicated).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/association/cluster_index.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class MergedCoast {
 public:
  void configure(std::size_t max_tracks, const TrackerParams& p);  // allocates
  // `merged`: the matched tracks' measurements (FragmentMerger).
  void run(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
           Span<const std::int32_t> track_match, Span<const ClusterFeatures> merged) noexcept;
  bool hidden(std::size_t t) const noexcept { return hidden_[t] != 0; }

 private:
  bool on_ = false;
  float margin_m_ = 0.0f;
  std::vector<std::uint8_t> hidden_;
};

class BirthExclusion {
 public:
  void configure(std::size_t max_clusters, const TrackerParams& p);  // allocates
  void run(Span<const ClusterFeatures> predicted, Span<const std::int32_t> track_match,
           const ClusterIndex& index) noexcept;
  bool excluded(std::size_t c) const noexcept { return excluded_[c] != 0; }

 private:
  float radius_m_ = 0.0f;
  std::vector<std::uint8_t> excluded_;
};

}  // namespace fmcwtrack
