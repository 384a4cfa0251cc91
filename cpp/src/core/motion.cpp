#include "fmcwtrack/core/motion.hpp"

#include <cmath>

namespace fmcwtrack {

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

}  // namespace fmcwtrack
