#include "fmcwtrack/track/motion_state.hpp"

namespace fmcwtrack {

void MotionStateStage::configure(const TrackerParams& p) noexcept {
  p_ = p.motion;
  enabled_ = p.motion.enabled;
  moving_coast_s_ = p.management.max_coast_s;
  accel_psd_ = p.filter.accel_psd_m2_per_s3;
  shape_psd_ = p.filter.shape_psd_m2_per_s;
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

void MotionStateStage::mark_occupied(Track* t, const ClusterFeatures& predicted,
                                     const ClusterIndex& index, double time_s) const noexcept {
  if (!enabled_ || t->motion == MotionState::kMoving || t->status == TrackStatus::kTentative)
    return;
  const float r = p_.occupied_radius_m;
  const float x0 = predicted.px_m - r, x1 = predicted.px_m + r;
  for (std::size_t k = index.first_at(x0); k < index.size(); ++k) {
    if (index.px(k) > x1) break;
    const float dx = index.px(k) - predicted.px_m, dy = index.py(k) - predicted.py_m;
    if (dx * dx + dy * dy <= r * r) {
      t->occupied_time_s = time_s;
      return;
    }
  }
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
