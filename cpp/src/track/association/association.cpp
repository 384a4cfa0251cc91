#include "fmcwtrack/track/association/association.hpp"

namespace fmcwtrack {

Status Association::configure(const TrackerCapacity& capacity, const TrackerParams& p) {
  const std::size_t nt = capacity.max_tracks, nc = capacity.max_clusters;
  gnn_ = p.association.associator == Associator::kMahalanobisGnn;
  greedy_ = p.association.solver == AssignmentSolver::kGreedy;
  similarity_.configure(nt, p);
  mahalanobis_.configure(nt, p);
  FMCWTRACK_RETURN_IF_ERROR(optimal_.configure(nt, nc));
  pairs_.reset_capacity(nt * nc);
  track_match_.assign(nt, -1);
  cluster_match_.assign(nc, -1);
  track_gated_.assign(nt, 0);
  cluster_gated_.assign(nc, 0);
  nt_ = nc_ = 0;
  return Status::ok();
}

void Association::begin(std::size_t nt, std::size_t nc) noexcept {
  for (std::size_t t = 0; t < nt; ++t) {
    track_match_[t] = -1;
    track_gated_[t] = 0;
  }
  for (std::size_t c = 0; c < nc; ++c) {
    cluster_match_[c] = -1;
    cluster_gated_[c] = 0;
  }
  nt_ = nt;
  nc_ = nc;
}

Matches Association::matches() noexcept {
  return Matches{{track_match_.data(), nt_},
                 {cluster_match_.data(), nc_},
                 {track_gated_.data(), nt_},
                 {cluster_gated_.data(), nc_}};
}

template <typename Score>
void Association::gather(Span<const ClusterFeatures> predicted, const ClusterIndex& index,
                         const ClusterFeatures* cl, Score&& score) noexcept {
  pairs_.clear();
  const std::size_t nc = index.size();
  for (std::size_t t = 0; t < predicted.size(); ++t) {
    const float r = gnn_ ? mahalanobis_.search_radius(t) : similarity_.search_radius();
    const float x0 = predicted[t].px_m - r, x1 = predicted[t].px_m + r;
    const float y0 = predicted[t].py_m - r, y1 = predicted[t].py_m + r;
    // The window test reads the contiguous sorted coordinates; only clusters inside it are
    // looked up.
    for (std::size_t k = index.first_at(x0); k < nc; ++k) {
      if (index.px(k) > x1) break;
      if (index.py(k) < y0 || index.py(k) > y1) continue;
      const std::int32_t ci = index.cluster(k);
      bool gated = false;
      const float s = score(t, cl[ci], &gated);
      if (!gated) continue;
      pairs_.push_back(GatedPair{static_cast<std::int32_t>(t), ci, s});  // never full: nt*nc
      track_gated_[t] = 1;
      cluster_gated_[static_cast<std::size_t>(ci)] = 1;
    }
  }
}

void Association::associate(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
                            const ClusterIndex& index, const ClusterFeatures* clusters,
                            const ExtentModel& extent, TrackerStats* stats) noexcept {
  if (gnn_) {
    gather(predicted, index, clusters, [&](std::size_t t, const ClusterFeatures& c, bool* g) {
      return mahalanobis_.score(t, predicted[t], c, g);
    });
  } else {
    gather(predicted, index, clusters, [&](std::size_t t, const ClusterFeatures& c, bool* g) {
      return similarity_.score(predicted[t], similarity_.params_for(t, tracks[t].moving),
                               extent.reads(t), extent, c, g);
    });
  }
  stats->candidate_pairs = pairs_.size();
  if (greedy_) {
    greedy_assignment(&pairs_, clusters, matches());
  } else {
    optimal_.solve(pairs_, nt_, nc_, matches(), stats);
  }
}

float Association::pair_score(std::size_t t, const Track& track, const ClusterFeatures& p,
                              const ClusterFeatures& c, const ExtentModel& extent,
                              bool* gated) const noexcept {
  if (gnn_) return mahalanobis_.score(t, p, c, gated);
  return similarity_.score(p, similarity_.params_for(t, track.moving), extent.reads(t), extent, c,
                           gated);
}

void Association::fill_diagnostics(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
                                   const ClusterFeatures* clusters, std::size_t nc,
                                   const ExtentModel& extent, TrackDiagnostics* d) const noexcept {
  const std::size_t nt = tracks.size();
  d->rows = nt;
  d->cols = nc;
  for (std::size_t t = 0; t < nt; ++t) {
    d->row_ids[t] = tracks[t].id;
    const SimilarityParams sp = similarity_.params_for(t, tracks[t].moving);
    for (std::size_t c = 0; c < nc; ++c) {
      const std::size_t k = t * nc + c;
      const SimilarityTerms s = similarity(predicted[t], clusters[c], sp);
      d->distance[k] = s.distance;
      d->velocity[k] = s.velocity;
      d->area[k] = s.area;
      d->overlap[k] = s.overlap;
      d->amplitude[k] = s.amplitude;
      bool gated = false;
      const float score = pair_score(t, tracks[t], predicted[t], clusters[c], extent, &gated);
      d->total[k] = gnn_ ? score : s.total;
      d->gated[k] = gated ? 1 : 0;
    }
    d->track_reason[t] = track_match_[t] >= 0 ? MatchReason::kMatched
                         : track_gated_[t]    ? MatchReason::kLostConflict
                                              : MatchReason::kNoCandidate;
  }
}

}  // namespace fmcwtrack
