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
  const float bx = vx_rel_mps + ego.vx_mps - ego.yaw_rate_rad_per_s * y_m;
  const float by = vy_rel_mps + ego.vy_mps + ego.yaw_rate_rad_per_s * x_m;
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

Pose2 integrate_twist(const Pose2& pose, const EgoMotion& ego, double dt_s) noexcept {
  const double w = ego.yaw_rate_rad_per_s;
  const double f = w * dt_s;
  double s_term = 0.0;  // sin(f) / w
  double c_term = 0.0;  // (1 - cos(f)) / w
  if (std::fabs(f) < 1e-3) {
    const double f2 = f * f;
    s_term = dt_s * (1.0 - f2 / 6.0 + f2 * f2 / 120.0);
    c_term = dt_s * f * (0.5 - f2 / 24.0 + f2 * f2 / 720.0);
  } else {
    s_term = std::sin(f) / w;
    c_term = (1.0 - std::cos(f)) / w;
  }
  const double vx = ego.vx_mps;
  const double vy = ego.vy_mps;
  const double bx = s_term * vx - c_term * vy;  // displacement in the frame at the start
  const double by = c_term * vx + s_term * vy;
  const double c = std::cos(pose.yaw_rad);
  const double s = std::sin(pose.yaw_rad);
  Pose2 out;
  out.x_m = pose.x_m + c * bx - s * by;
  out.y_m = pose.y_m + s * bx + c * by;
  out.yaw_rad = pose.yaw_rad + f;
  return out;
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
