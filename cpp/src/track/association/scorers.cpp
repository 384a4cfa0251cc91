#include "fmcwtrack/track/association/scorers.hpp"

namespace fmcwtrack {

using namespace state_index;

void WeightedSimilarityScorer::configure(std::size_t max_tracks, const TrackerParams& p) {
  const AssociationParams& a = p.association;
  sim_.w_distance = a.w_distance;
  sim_.w_velocity = a.w_velocity;
  sim_.w_area = a.w_area;
  sim_.w_overlap = a.w_overlap;
  sim_.w_amplitude = a.w_amplitude;
  sim_.d_thres_m = a.d_thres_m;
  sim_.v_thres_mps = a.v_thres_mps;
  sim_.area_thres_m2 = a.area_thres_m2;
  sim_.containment_weight = p.containment.enabled ? p.containment.weight : 0.0f;
  sim_.containment_min_area_m2 = p.containment.min_area_m2;
  moving_only_ = p.containment.moving_only;
  d_thres_m_ = a.d_thres_m;
  d2max_ = a.d_thres_m * a.d_thres_m;
  gate_ = a.acceptance_gate;
  velocity_sigma_scale_ = p.motion.enabled ? p.motion.velocity_sigma_scale : 0.0f;
  v_thres_.assign(max_tracks, a.v_thres_mps);
}

void WeightedSimilarityScorer::prepare_track(std::size_t t, const Track& track,
                                             const ClusterFeatures& predicted) noexcept {
  const float v = sim_.v_thres_mps;
  if (!(velocity_sigma_scale_ > 0.0f) || !(predicted.range_m > 0.0f)) {
    v_thres_[t] = v;
    return;
  }
  const TrackCov& P = track.kf.covariance();
  const float ux = predicted.px_m / predicted.range_m, uy = predicted.py_m / predicted.range_m;
  const float var = ux * ux * P(kVx, kVx) + 2.0f * ux * uy * P(kVx, kVy) + uy * uy * P(kVy, kVy);
  const float k = velocity_sigma_scale_;
  v_thres_[t] = std::sqrt(v * v + k * k * std::max(var, 0.0f));
}

void MahalanobisScorer::configure(std::size_t max_tracks, const TrackerParams& p) {
  chi2_ = p.association.gnn_gate_chi2;
  r2_ = p.filter.meas_pos_sigma_m * p.filter.meas_pos_sigma_m;
  s_inv_.assign(3 * max_tracks, 0.0f);
  radius_.assign(max_tracks, 0.0f);
}

void MahalanobisScorer::prepare_track(std::size_t t, const Track& track) noexcept {
  const TrackCov& P = track.kf.covariance();
  const float sxx = P(kPx, kPx) + r2_, sxy = P(kPx, kPy), syy = P(kPy, kPy) + r2_;
  const float det = sxx * syy - sxy * sxy;
  s_inv_[3 * t] = syy / det;
  s_inv_[3 * t + 1] = -sxy / det;
  s_inv_[3 * t + 2] = sxx / det;
  radius_[t] = std::sqrt(chi2_ * (sxx + syy));
}

}  // namespace fmcwtrack
