#include "fmcwtrack/track/motion_state.hpp"

#include <cmath>

namespace fmcwtrack {

void MotionStateStage::configure(const TrackerParams& p) noexcept {
  p_ = p.motion;
  enabled_ = p.motion.enabled;
  moving_coast_s_ = p.management.max_coast_s;
  accel_psd_ = p.filter.accel_psd_m2_per_s3;
  shape_psd_ = p.filter.shape_psd_m2_per_s;
  stop_model_ = p.motion.enabled && p.stop_model.enabled;
  stop_velocity_var_ = p.stop_model.velocity_sigma_mps * p.stop_model.velocity_sigma_mps;
  stop_min_age_s_ = p.stop_model.min_age_s;
}

void MotionStateStage::begin_frame(float dt_s) noexcept {
  q_moving_ = cv_process_noise(dt_s, accel_psd_, shape_psd_);
  if (!enabled_) return;
  q_stopped_ = cv_process_noise(dt_s, p_.stopped_accel_psd_m2_per_s3, shape_psd_);
  q_static_ = cv_process_noise(dt_s, p_.static_accel_psd_m2_per_s3, shape_psd_);
}

void MotionStateStage::on_birth(Track* t, float wx_m, float wy_m) const noexcept {
  t->motion = MotionState::kStatic;
  t->rest_x_m = wx_m;
  t->rest_y_m = wy_m;
}

namespace {
// The squared distance from (x, y) to the nearest cluster measurement point within r of it, or
// r^2 + 1 when there is none; with `owner`, only clusters matched to a track (owner >= 0) whose
// moving flag is off: a cluster at rest.
float nearest_within(const ClusterIndex& index, float x, float y, float r,
                     const std::int32_t* owner = nullptr, const Track* tracks = nullptr) noexcept {
  float best = r * r + 1.0f;
  for (std::size_t k = index.first_at(x - r); k < index.size(); ++k) {
    if (index.px(k) > x + r) break;
    if (owner != nullptr) {
      const std::int32_t o = owner[index.cluster(k)];
      if (o < 0 || tracks[o].moving) continue;
    }
    const float dx = index.px(k) - x, dy = index.py(k) - y;
    const float d2 = dx * dx + dy * dy;
    if (d2 <= r * r && d2 < best) best = d2;
  }
  return best;
}
}  // namespace

bool MotionStateStage::stop_if_merged(Track* t, const ClusterFeatures& predicted,
                                      const ClusterIndex& index, Span<const std::int32_t> owner,
                                      Span<const Track> tracks, double time_s) const noexcept {
  using namespace state_index;
  if (!stop_model_ || t->motion == MotionState::kStatic || t->status == TrackStatus::kTentative)
    return false;
  if (time_s - t->birth_time_s < static_cast<double>(stop_min_age_s_)) return false;
  const float r = p_.occupied_radius_m;
  TrackState x = t->kf.state();
  const float stop_x = t->hit_px_m, stop_y = t->hit_py_m;
  const float at_rest = nearest_within(index, stop_x, stop_y, r, owner.data(), tracks.data());
  if (at_rest > r * r) return false;
  if (nearest_within(index, predicted.px_m, predicted.py_m, r) <= at_rest) return false;
  TrackCov P = t->kf.covariance();
  const float dx = stop_x - x(kPx), dy = stop_y - x(kPy);
  x(kPx) += dx;
  x(kBxMax) += dx;
  x(kBxMin) += dx;
  x(kPy) += dy;
  x(kByMax) += dy;
  x(kByMin) += dy;
  x(kVx) = 0.0f;
  x(kVy) = 0.0f;
  for (int k : {kVx, kVy}) {
    P.row(k).setZero();
    P.col(k).setZero();
    P(k, k) = stop_velocity_var_;
  }
  if (!t->kf.init(x, P).is_ok()) return false;
  t->moving = false;
  t->motion = MotionState::kStopped;
  return true;
}

void MotionStateStage::on_stop(Track* t, float wx_m, float wy_m) const noexcept {
  t->rest_x_m = wx_m;
  t->rest_y_m = wy_m;
}

void MotionStateStage::mark_occupied(Track* t, const ClusterFeatures& predicted,
                                     const ClusterIndex& index, double time_s) const noexcept {
  if (!enabled_ || t->motion == MotionState::kMoving || t->status == TrackStatus::kTentative)
    return;
  const float r = p_.occupied_radius_m;
  if (nearest_within(index, predicted.px_m, predicted.py_m, r) <= r * r)
    t->occupied_time_s = time_s;
}

void MotionStateStage::update(Track* t, float wx_m, float wy_m) const noexcept {
  if (!enabled_) return;
  if (t->motion == MotionState::kMoving) {
    if (!t->moving) {
      t->motion = MotionState::kStopped;
      t->rest_x_m = wx_m;
      t->rest_y_m = wy_m;
    }
    return;
  }
  if (!t->moving) return;
  const float dx = wx_m - t->rest_x_m, dy = wy_m - t->rest_y_m;
  if (dx * dx + dy * dy >= p_.start_travel_m * p_.start_travel_m) t->motion = MotionState::kMoving;
}

}  // namespace fmcwtrack
