// Association: Algorithm 2 steps 3-4. Scores every (predicted track, cluster) pair inside the
// scorer's search window (ClusterIndex), keeps the gated ones, and assigns them (optimal per
// component, or greedy). Writes candidate_pairs, components and largest_component into the
// frame stats, and the similarity diagnostics when asked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/track/association/assignment_stage.hpp"
#include "fmcwtrack/track/association/cluster_index.hpp"
#include "fmcwtrack/track/association/scorers.hpp"
#include "fmcwtrack/track/extended/extent_model.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/track_frame.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class Association {
 public:
  Status configure(const TrackerCapacity& capacity, const TrackerParams& p);  // allocates

  // Clears the matches of nt tracks and nc clusters.
  void begin(std::size_t nt, std::size_t nc) noexcept;
  // Predict stage, per track (after its prediction): the scorer's per-track state.
  void prepare_track(std::size_t t, const Track& track, const ClusterFeatures& predicted) noexcept {
    if (gnn_) {
      mahalanobis_.prepare_track(t, track);
    } else {
      similarity_.prepare_track(t, track, predicted);
    }
  }

  // Steps 3-4 over tracks[0..nt) predicted as `predicted`, and the indexed clusters.
  void associate(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
                 const ClusterIndex& index, const ClusterFeatures* clusters,
                 const ExtentModel& extent, TrackerStats* stats) noexcept;
  // The similarity split by term, dense over (track, cluster), and each track's reason.
  void fill_diagnostics(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
                        const ClusterFeatures* clusters, std::size_t nc, const ExtentModel& extent,
                        TrackDiagnostics* d) const noexcept;

  Span<const std::int32_t> track_match() const noexcept { return {track_match_.data(), nt_}; }
  Span<const std::int32_t> cluster_match() const noexcept { return {cluster_match_.data(), nc_}; }
  bool cluster_gated(std::size_t c) const noexcept { return cluster_gated_[c] != 0; }

 private:
  template <typename Score>
  void gather(Span<const ClusterFeatures> predicted, const ClusterIndex& index,
              const ClusterFeatures* clusters, Score&& score) noexcept;
  float pair_score(std::size_t t, const Track& track, const ClusterFeatures& predicted,
                   const ClusterFeatures& c, const ExtentModel& extent, bool* gated) const noexcept;
  Matches matches() noexcept;

  bool gnn_ = false, greedy_ = false;
  std::size_t nt_ = 0, nc_ = 0;
  WeightedSimilarityScorer similarity_;
  MahalanobisScorer mahalanobis_;
  ComponentAssignment optimal_;
  BoundedVector<GatedPair> pairs_;
  std::vector<std::int32_t> track_match_, cluster_match_;
  std::vector<std::uint8_t> track_gated_, cluster_gated_;
};

}  // namespace fmcwtrack
