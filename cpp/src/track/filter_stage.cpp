#include "fmcwtrack/track/filter_stage.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

using namespace state_index;

void FilterStage::configure(const TrackerParams& params) noexcept {
  const FilterParams& p = params.filter;
  amplitude_tau_s_ = p.amplitude_tau_s;
  amplitude_weight_ = 0.0f;
  init_pos_sigma_ = p.init_pos_sigma_m;
  init_box_sigma_ = p.init_box_sigma_m;
  confirm_hits_ = params.management.confirm_hits;
  noise_.pos_sigma_m = p.meas_pos_sigma_m;
  noise_.vr_sigma_mps = p.meas_vr_sigma_mps;
  noise_.box_sigma_m = p.meas_box_sigma_m;
  noise_.tangential_prior_sigma_mps = p.tangential_prior_sigma_mps;
  noise_.xi = p.xi;
  noise_.azimuth_sigma_rad = p.meas_azimuth_sigma_rad;
}

void FilterStage::begin_frame(double dt_s) noexcept {
  amplitude_weight_ =
      static_cast<float>(1.0 - std::exp(-dt_s / static_cast<double>(amplitude_tau_s_)));
}

void FilterStage::predict(Span<Track> tracks, float dt, const MotionStateStage& motion,
                          TrackerStats* stats) const noexcept {
  // A x and A P A^T by row/column operations (cv_apply), equal to cv_transition(dt) products.
  const auto transition = [dt](TrackState* x, TrackCov* P) { cv_apply(dt, x, P); };
  for (Track& t : tracks)
    if (!t.kf.predict_with(transition, motion.process_noise(t)).is_ok()) stats->filter_failures++;
}

ClusterFeatures FilterStage::predicted_features(const Track& t) noexcept {
  const auto& x = t.kf.state();
  ClusterFeatures f;
  f.px_m = x(kPx);
  f.py_m = x(kPy);
  f.bx_max_m = x(kBxMax);
  f.bx_min_m = x(kBxMin);
  f.by_max_m = x(kByMax);
  f.by_min_m = x(kByMin);
  f.area_m2 = std::max(0.0f, f.bx_max_m - f.bx_min_m) * std::max(0.0f, f.by_max_m - f.by_min_m);
  // Predicted radial velocity: the predicted velocity on the line of sight u_r = p / |p|
  // (= (sin az, cos az)). The azimuth itself is not needed by the similarity.
  f.range_m = std::sqrt(f.px_m * f.px_m + f.py_m * f.py_m);
  f.azimuth_rad = 0.0f;
  f.vr_mps = f.range_m > 0.0f ? (x(kVx) * f.px_m + x(kVy) * f.py_m) / f.range_m : 0.0f;
  f.amplitude_db = t.amplitude_db;
  f.count = 0;
  return f;
}

bool FilterStage::update(const ClusterFeatures& cf, double time_s, Track* tr,
                         TrackerStats* stats) const noexcept {
  ClusterFeatures polar = cf;
  xy_to_polar(cf.px_m, cf.py_m, &polar.range_m, &polar.azimuth_rad);
  TrackState z;
  TrackCov R;
  cluster_measurement(polar, tr->last_centroid, time_s, noise_, &z, &R);
  if (!tr->kf.update_identity(z, R).is_ok()) {
    stats->filter_failures++;
    return false;
  }
  tr->last_centroid = PreviousCentroid{polar.range_m, polar.azimuth_rad, time_s};
  tr->occupied_time_s = time_s;
  tr->hit_px_m = tr->kf.state()(kPx);
  tr->hit_py_m = tr->kf.state()(kPy);
  tr->amplitude_db += amplitude_weight_ * (cf.amplitude_db - tr->amplitude_db);
  stats->matched++;
  return true;
}

bool FilterStage::init(const ClusterFeatures& c, double time_s, Track* t) const noexcept {
  float range = 0.0f, az = 0.0f;
  xy_to_polar(c.px_m, c.py_m, &range, &az);
  TrackState x;
  x << c.px_m, c.py_m, c.vr_mps * std::sin(az), c.vr_mps * std::cos(az), c.bx_max_m, c.bx_min_m,
      c.by_max_m, c.by_min_m;
  TrackCov P = TrackCov::Zero();
  const float vp = init_pos_sigma_ * init_pos_sigma_;
  const float vb = init_box_sigma_ * init_box_sigma_;
  P(kPx, kPx) = vp;
  P(kPy, kPy) = vp;
  float cxx, cxy, cyy;
  polar_velocity_covariance(az, noise_.vr_sigma_mps, noise_.tangential_prior_sigma_mps, &cxx, &cxy,
                            &cyy);
  P(kVx, kVx) = cxx;
  P(kVx, kVy) = cxy;
  P(kVy, kVx) = cxy;
  P(kVy, kVy) = cyy;
  for (int k = kBxMax; k <= kByMin; ++k) P(k, k) = vb;
  if (!t->kf.init(x, P).is_ok()) return false;
  t->status = confirm_hits_ <= 1 ? TrackStatus::kConfirmed : TrackStatus::kTentative;
  t->amplitude_db = c.amplitude_db;
  t->last_centroid = PreviousCentroid{range, az, time_s};
  t->hit_history = 1u;
  t->age = 1;
  t->hits = 1;
  t->misses = 0;
  t->moving = false;
  t->motion = MotionState::kStatic;
  t->birth_time_s = time_s;
  t->occupied_time_s = time_s;
  t->rest_x_m = c.px_m;  // radar frame here; the tracker sets the world point after the births
  t->rest_y_m = c.py_m;
  t->hit_px_m = c.px_m;
  t->hit_py_m = c.py_m;
  return true;
}

}  // namespace fmcwtrack
