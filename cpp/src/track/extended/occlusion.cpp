#include "fmcwtrack/track/extended/occlusion.hpp"

namespace fmcwtrack {

void MergedCoast::configure(std::size_t max_tracks, const TrackerParams& p) {
  on_ = p.merged_coast.enabled && p.merged_coast.coast_s > 0.0f;
  margin_m_ = p.fragments.enabled ? p.fragments.margin_m : 0.0f;
  hidden_.assign(max_tracks, 0);
}

void MergedCoast::run(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
                      Span<const std::int32_t> track_match,
                      Span<const ClusterFeatures> merged) noexcept {
  const std::size_t nt = tracks.size();
  for (std::size_t t = 0; t < nt; ++t) hidden_[t] = 0;
  if (!on_) return;
  const float g = margin_m_;
  for (std::size_t t = 0; t < nt; ++t) {
    if (track_match[t] >= 0 || tracks[t].status == TrackStatus::kTentative) continue;
    const float px = predicted[t].px_m, py = predicted[t].py_m;
    for (std::size_t u = 0; u < nt && !hidden_[t]; ++u) {
      if (u == t || track_match[u] < 0) continue;
      const ClusterFeatures& m = merged[u];
      hidden_[t] = px >= m.bx_min_m - g && px <= m.bx_max_m + g && py >= m.by_min_m - g &&
                   py <= m.by_max_m + g;
    }
  }
}

void BirthExclusion::configure(std::size_t max_clusters, const TrackerParams& p) {
  radius_m_ = p.birth_exclusion.enabled ? p.birth_exclusion.radius_m : 0.0f;
  excluded_.assign(max_clusters, 0);
}

void BirthExclusion::run(Span<const ClusterFeatures> predicted,
                         Span<const std::int32_t> track_match, const ClusterIndex& index) noexcept {
  const std::size_t nc = index.size();
  for (std::size_t c = 0; c < nc; ++c) excluded_[c] = 0;
  if (radius_m_ <= 0.0f) return;
  const float r = radius_m_;
  for (std::size_t t = 0; t < predicted.size(); ++t) {
    if (track_match[t] >= 0) continue;
    const float px = predicted[t].px_m, py = predicted[t].py_m;
    for (std::size_t k = index.first_at(px - r); k < nc; ++k) {
      if (index.px(k) > px + r) break;
      const float dx = index.px(k) - px, dy = index.py(k) - py;
      if (dx * dx + dy * dy <= r * r) excluded_[static_cast<std::size_t>(index.cluster(k))] = 1;
    }
  }
}

}  // namespace fmcwtrack
