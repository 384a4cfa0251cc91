// The pair scorers of the association: a score > 0 (higher is better) and a gate decision for
// one (predicted track, cluster) pair, and the search radius around the prediction outside which
// no cluster can pass the gate.
//  - WeightedSimilarityScorer: the paper's Sim, eqs. (2)-(7), gated by acceptance_gate, with the
//    centroid distance capped at d_thres_m; with the extent-match rule the better of the plain
//    and the completed readings of the cluster counts (ExtentModel).
//  - MahalanobisScorer: the baseline, gnn_gate_chi2 - d^2 with d the Mahalanobis distance of the
//    centroids under the predicted position covariance plus the measurement noise.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/track/extended/extent_model.hpp"
#include "fmcwtrack/track/similarity.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class WeightedSimilarityScorer {
 public:
  void configure(std::size_t max_tracks, const TrackerParams& p);  // allocates

  // Predict stage, per track: the tolerance of its velocity term. With the motion states on,
  // V_thres of eq. (4) is grown by the uncertainty of the predicted radial velocity:
  // sqrt(V_thres^2 + (k sigma_vr)^2), sigma_vr^2 = u^T P_v u with P_v the predicted velocity
  // covariance and u the line of sight, k = motion_velocity_sigma_scale. A stopped track (whose
  // process noise lets it start again) or a young one does not lose a cluster for a radial
  // velocity its own estimate cannot tell; a settled track keeps the paper's tolerance.
  void prepare_track(std::size_t t, const Track& track, const ClusterFeatures& predicted) noexcept;

  // The similarity parameters for track t (contained views only for a moving track when the
  // containment rule says moving_only: a rail would match any section of itself inside its box).
  SimilarityParams params_for(std::size_t t, bool moving) const noexcept {
    SimilarityParams s = sim_;
    if (moving_only_ && !moving) s.containment_weight = 0.0f;
    s.v_thres_mps = v_thres_[t];
    return s;
  }
  float search_radius() const noexcept { return d_thres_m_; }

  float score(const ClusterFeatures& p, const SimilarityParams& sp, std::uint8_t reads,
              const ExtentModel& extent, const ClusterFeatures& c, bool* gated) const noexcept {
    const auto one = [&](const ClusterFeatures& q) {
      const float dx = q.px_m - p.px_m, dy = q.py_m - p.py_m;
      return dx * dx + dy * dy > d2max_ ? 0.0f : similarity(p, q, sp).total;
    };
    float s = one(c);
    for (std::uint8_t k = 0; k < reads; ++k) {
      ClusterFeatures cc = c;
      extent.complete(p, &cc, k == 1);
      s = std::max(s, one(cc));
    }
    *gated = s >= gate_ && s > 0.0f;
    return s;
  }

 private:
  SimilarityParams sim_;
  bool moving_only_ = false;
  float d_thres_m_ = 0.0f, d2max_ = 0.0f, gate_ = 0.0f;
  float velocity_sigma_scale_ = 0.0f;  // k (0: the paper's V_thres for every track)
  std::vector<float> v_thres_;         // per track
};

class MahalanobisScorer {
 public:
  void configure(std::size_t max_tracks, const TrackerParams& p);  // allocates
  // Predict stage, per track: the inverse innovation covariance and the search radius.
  void prepare_track(std::size_t t, const Track& track) noexcept;
  float search_radius(std::size_t t) const noexcept { return radius_[t]; }

  float score(std::size_t t, const ClusterFeatures& p, const ClusterFeatures& c,
              bool* gated) const noexcept {
    const float dx = c.px_m - p.px_m, dy = c.py_m - p.py_m;
    const float* si = &s_inv_[3 * t];
    const float d2 = dx * dx * si[0] + 2.0f * dx * dy * si[1] + dy * dy * si[2];
    const float score = chi2_ - d2;
    *gated = score > 0.0f;
    return score;
  }

 private:
  float chi2_ = 0.0f, r2_ = 0.0f;
  std::vector<float> s_inv_;   // per track: (xx, xy, yy)
  std::vector<float> radius_;  // per track
};

}  // namespace fmcwtrack
