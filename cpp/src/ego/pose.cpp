#include "fmcwtrack/ego/pose.hpp"

#include <cmath>

namespace fmcwtrack {

void rotate_to_world(const Pose2& pose, float ux, float uy, float* wx, float* wy) noexcept {
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  *wx = static_cast<float>(c * ux - s * uy);
  *wy = static_cast<float>(s * ux + c * uy);
}

void rotate_to_radar(const Pose2& pose, float wx, float wy, float* ux, float* uy) noexcept {
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  *ux = static_cast<float>(c * wx + s * wy);
  *uy = static_cast<float>(-s * wx + c * wy);
}

void to_world(const Pose2& pose, float x_m, float y_m, float* wx_m, float* wy_m) noexcept {
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  *wx_m = static_cast<float>(pose.x_m + c * x_m - s * y_m);
  *wy_m = static_cast<float>(pose.y_m + s * x_m + c * y_m);
}

void to_radar(const Pose2& pose, float wx_m, float wy_m, float* x_m, float* y_m) noexcept {
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  const double dx = static_cast<double>(wx_m) - pose.x_m;
  const double dy = static_cast<double>(wy_m) - pose.y_m;
  *x_m = static_cast<float>(c * dx + s * dy);
  *y_m = static_cast<float>(-s * dx + c * dy);
}

void velocity_to_world(const Pose2& pose, const EgoMotion& ego, float x_m, float y_m,
                       float vx_rel_mps, float vy_rel_mps, float* wvx_mps,
                       float* wvy_mps) noexcept {
  float bx = 0.0f;
  float by = 0.0f;
  ground_velocity(&ego, x_m, y_m, vx_rel_mps, vy_rel_mps, &bx, &by);
  rotate_to_world(pose, bx, by, wvx_mps, wvy_mps);
}

void velocity_to_radar(const Pose2& pose, const EgoMotion& ego, float x_m, float y_m, float wvx_mps,
                       float wvy_mps, float* vx_rel_mps, float* vy_rel_mps) noexcept {
  float bx = 0.0f;
  float by = 0.0f;
  rotate_to_radar(pose, wvx_mps, wvy_mps, &bx, &by);
  *vx_rel_mps = bx - ego.vx_mps + ego.yaw_rate_rad_per_s * y_m;
  *vy_rel_mps = by - ego.vy_mps - ego.yaw_rate_rad_per_s * x_m;
}

void DeadReckoner::reset() noexcept {
  pose_ = Pose2{};
  last_ego_ = EgoMotion{};
  last_time_s_ = 0.0;
  started_ = false;
}

Status DeadReckoner::step(double time_s, const EgoMotion& ego, Pose2* out) noexcept {
  if (!std::isfinite(time_s)) return Status::invalid("time_s", "non-finite time");
  if (!(std::isfinite(ego.vx_mps) && std::isfinite(ego.vy_mps) &&
        std::isfinite(ego.yaw_rate_rad_per_s)))
    return Status::invalid("ego", "non-finite ego velocity");
  if (started_) {
    if (time_s < last_time_s_) return Status::invalid("time_s", "time went backwards");
    EgoMotion mean;
    mean.vx_mps = 0.5f * (last_ego_.vx_mps + ego.vx_mps);
    mean.vy_mps = 0.5f * (last_ego_.vy_mps + ego.vy_mps);
    mean.yaw_rate_rad_per_s = 0.5f * (last_ego_.yaw_rate_rad_per_s + ego.yaw_rate_rad_per_s);
    pose_ = integrate_twist(pose_, mean, time_s - last_time_s_);
  } else {
    pose_ = Pose2{};
    started_ = true;
  }
  last_ego_ = ego;
  last_time_s_ = time_s;
  if (out != nullptr) *out = pose_;
  return Status::ok();
}

}  // namespace fmcwtrack
