#include "fmcwtrack/track/extended/fragment_merger.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/track/feature_order.hpp"

namespace fmcwtrack {

using namespace state_index;

namespace {

// Adds cluster `c` to the merged measurement `m`: count-weighted means, union of the boxes.
void merge_features(const ClusterFeatures& c, ClusterFeatures* m) noexcept {
  const float w1 = static_cast<float>(m->count > 0 ? m->count : 1);
  const float w2 = static_cast<float>(c.count > 0 ? c.count : 1);
  const float inv = 1.0f / (w1 + w2);
  m->px_m = (w1 * m->px_m + w2 * c.px_m) * inv;
  m->py_m = (w1 * m->py_m + w2 * c.py_m) * inv;
  m->vr_mps = (w1 * m->vr_mps + w2 * c.vr_mps) * inv;
  m->amplitude_db = (w1 * m->amplitude_db + w2 * c.amplitude_db) * inv;
  m->bx_max_m = std::max(m->bx_max_m, c.bx_max_m);
  m->bx_min_m = std::min(m->bx_min_m, c.bx_min_m);
  m->by_max_m = std::max(m->by_max_m, c.by_max_m);
  m->by_min_m = std::min(m->by_min_m, c.by_min_m);
  m->area_m2 = (m->bx_max_m - m->bx_min_m) * (m->by_max_m - m->by_min_m);
  m->count = static_cast<std::int32_t>(w1 + w2);
}

}  // namespace

void FragmentMerger::configure(const TrackerCapacity& capacity, const TrackerParams& p) {
  fragment_m_ = p.fragments.enabled ? p.fragments.margin_m : 0.0f;
  static_m_ = p.static_merge.enabled ? p.static_merge.margin_m : 0.0f;
  moving_m_ = p.moving_merge.enabled ? p.moving_merge.margin_m : 0.0f;
  on_ = fragment_m_ > 0.0f || static_m_ > 0.0f || moving_m_ > 0.0f;
  static_speed_ = p.static_merge.speed_mps;
  static_tol_ = p.duplicates.speed_mps;
  moving_tol_ = p.moving_merge.speed_mps;
  min_doppler_ = p.moving_merge.min_doppler_mps;
  hold_out_speed_ = p.hold_out.enabled ? p.hold_out.max_speed_mps : 0.0f;
  const std::size_t nt = capacity.max_tracks, nc = capacity.max_clusters;
  merged_.assign(nt, ClusterFeatures());
  track_static_.assign(nt, 0);
  has_fragment_.assign(nt, 0);
  fragment_of_.assign(nc, -1);
  fragment_d2_.assign(nc, 0.0f);
  order_.assign(nc, 0);
}

void FragmentMerger::prepare_track(std::size_t t, const Track& track,
                                   const EgoMotion* ego) noexcept {
  const auto& x = track.kf.state();
  float vx = 0.0f, vy = 0.0f;
  ground_velocity(ego, x(kPx), x(kPy), x(kVx), x(kVy), &vx, &vy);
  track_static_[t] = static_m_ > 0.0f && vx * vx + vy * vy < static_speed_ * static_speed_;
}

void FragmentMerger::search(std::size_t t, const Track& track, const ClusterFeatures& p,
                            Span<const std::int32_t> cluster_match, const ClusterIndex& index,
                            const ClusterFeatures* clusters, const EgoMotion* ego) noexcept {
  const float mf = fragment_m_;
  const bool st = track_static_[t] != 0;
  const float m = st ? std::max(mf, static_m_) : track.moving ? std::max(mf, moving_m_) : mf;
  if (m <= 0.0f) return;
  const auto& xs = track.kf.state();
  const float x0 = p.bx_min_m - m, x1 = p.bx_max_m + m;
  const float y0 = p.by_min_m - m, y1 = p.by_max_m + m;
  for (std::size_t k = index.first_at(x0); k < index.size(); ++k) {
    if (index.px(k) > x1) break;
    if (index.py(k) < y0 || index.py(k) > y1) continue;
    const std::size_t c = static_cast<std::size_t>(index.cluster(k));
    if (cluster_match[c] >= 0) continue;
    const ClusterFeatures& f = clusters[c];
    const bool near = mf > 0.0f && f.px_m >= p.bx_min_m - mf && f.px_m <= p.bx_max_m + mf &&
                      f.py_m >= p.by_min_m - mf && f.py_m <= p.by_max_m + mf;
    // The radial velocity the track's velocity gives at the cluster (rigid body), and a static
    // point's there.
    const float vr = radial_velocity(xs(kVx), xs(kVy), f.px_m, f.py_m);
    const float vr_static = static_radial_velocity(ego, f.px_m, f.py_m);
    const bool looks_static = std::fabs(f.vr_mps - vr_static) < min_doppler_;
    // Hold-out: a slow moving track (a pedestrian) does not take a near cluster that looks static
    // while its own velocity says a piece of it there would show Doppler (a post beside it, a
    // planted foot). Not for fast tracks: near broadside a car's own pieces look static.
    const float vh = hold_out_speed_;
    if (vh > 0.0f && near && track.moving && !st && moving_m_ > 0.0f &&
        xs(kVx) * xs(kVx) + xs(kVy) * xs(kVy) < vh * vh && looks_static &&
        std::fabs(f.vr_mps - vr) >= min_doppler_) {
      if (fragment_of_[c] < 0) fragment_of_[c] = kHeldOut;
      continue;
    }
    if (!near) {
      // Beyond fragment_margin_m: the cluster's radial velocity must be the one the track's
      // velocity gives at its position; a moving track takes only clusters whose own Doppler
      // says they move (at broadside, v . u_r ~ 0 cannot tell a post from a piece of it).
      const float tol = st ? static_tol_ : moving_tol_;
      if (!(std::fabs(f.vr_mps - vr) < tol)) continue;
      if (!st && looks_static) continue;
    }
    const float dx = f.px_m - p.px_m, dy = f.py_m - p.py_m;
    const float d2 = dx * dx + dy * dy;
    if (fragment_of_[c] < 0 || d2 < fragment_d2_[c]) {
      fragment_of_[c] = static_cast<std::int32_t>(t);
      fragment_d2_[c] = d2;
    }
  }
}

void FragmentMerger::run(Span<const Track> tracks, Span<const ClusterFeatures> predicted,
                         Span<const std::int32_t> track_match,
                         Span<const std::int32_t> cluster_match, const ClusterIndex& index,
                         const ClusterFeatures* clusters, const ExtentModel& extent,
                         const EgoMotion* ego, TrackerStats* stats) noexcept {
  const std::size_t nt = tracks.size(), nc = cluster_match.size();
  for (std::size_t t = 0; t < nt; ++t)
    if (track_match[t] >= 0) merged_[t] = clusters[static_cast<std::size_t>(track_match[t])];
  for (std::size_t c = 0; c < nc; ++c) {
    fragment_of_[c] = -1;
    fragment_d2_[c] = 0.0f;
  }
  if (!on_) return;
  for (std::size_t t = 0; t < nt; ++t) {
    has_fragment_[t] = 0;
    if (track_match[t] >= 0)
      search(t, tracks[t], predicted[t], cluster_match, index, clusters, ego);
  }
  // Merge in a canonical order (by track, then by cluster content) so that the float sums do not
  // depend on the input order.
  std::size_t nf = 0;
  for (std::size_t c = 0; c < nc; ++c)
    if (fragment_of_[c] >= 0) order_[nf++] = static_cast<std::int32_t>(c);
  const std::int32_t* owner = fragment_of_.data();
  std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(nf),
            [clusters, owner](std::int32_t a, std::int32_t b) {
              if (owner[a] != owner[b]) return owner[a] < owner[b];
              return feature_less(clusters[a], clusters[b]);
            });
  for (std::size_t k = 0; k < nf; ++k) {
    const std::size_t c = static_cast<std::size_t>(order_[k]);
    merge_features(clusters[c], &merged_[static_cast<std::size_t>(fragment_of_[c])]);
    has_fragment_[static_cast<std::size_t>(fragment_of_[c])] = 1;
    stats->fragments_merged++;
  }
  // The merged measurement's point: from its union box, as for a single cluster.
  for (std::size_t t = 0; t < nt; ++t)
    if (has_fragment_[t]) extent.centre(&merged_[t]);
}

}  // namespace fmcwtrack
