// Motion of the radar and of targets, shared by every stage: the ego motion, the ground velocity
// of a target, radial velocities (of a moving point and of a static one) and the radar's pose
// integrated from its ego motion. Conventions: core/units_and_frames.hpp.
#pragma once

#include <cmath>

namespace fmcwtrack {

// The radar's own motion over the ground at one frame. (vx, vy) is the radar's velocity over the
// ground, expressed in the radar's own frame at that instant (y boresight, x right);
// yaw_rate_rad_per_s is the rotation rate of the radar frame, positive counter-clockwise seen
// from above. A static radar is EgoMotion{} (all zeros).
struct EgoMotion {
  float vx_mps = 0.0f;
  float vy_mps = 0.0f;
  float yaw_rate_rad_per_s = 0.0f;
};

// Velocity over the ground, radar axes, of a target at (x, y) in the radar frame whose
// coordinates change at (vx, vy) in that moving, rotating frame:
//   v_ground = v_rel + v_ego + w z x r,  z x r = (-y, x).
// A null `ego` is a static radar (v_ground = v_rel).
inline void ground_velocity(const EgoMotion* ego, float x_m, float y_m, float vx_mps, float vy_mps,
                            float* gx_mps, float* gy_mps) noexcept {
  if (ego != nullptr) {
    vx_mps += ego->vx_mps - ego->yaw_rate_rad_per_s * y_m;
    vy_mps += ego->vy_mps + ego->yaw_rate_rad_per_s * x_m;
  }
  *gx_mps = vx_mps;
  *gy_mps = vy_mps;
}

// Radial velocity (v . u_r, positive receding) of a point at (x, y) moving at (vx, vy);
// 0 at the origin.
inline float radial_velocity(float vx_mps, float vy_mps, float x_m, float y_m) noexcept {
  const float r = std::sqrt(x_m * x_m + y_m * y_m);
  return r > 0.0f ? (vx_mps * x_m + vy_mps * y_m) / r : 0.0f;
}

// Radial velocity, relative to the radar, of a static point at (x, y):
// -(v_ego + w z x r) . u_r, eq. (11) in our signs; 0 for a static radar (null `ego`).
inline float static_radial_velocity(const EgoMotion* ego, float x_m, float y_m) noexcept {
  if (ego == nullptr) return 0.0f;
  return radial_velocity(-(ego->vx_mps - ego->yaw_rate_rad_per_s * y_m),
                         -(ego->vy_mps + ego->yaw_rate_rad_per_s * x_m), x_m, y_m);
}

// The radar's pose in the world frame (the radar frame at the first frame): its origin and the
// angle of its frame, positive counter-clockwise. A vector u in the radar frame is R(yaw) u in
// the world, R(a) = [cos a, -sin a; sin a, cos a]. Kept in double: poses accumulate.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// Pose after moving with the constant twist `ego` (v in the body frame, w the yaw rate) for dt
// seconds from `pose`, exactly:
//   yaw' = yaw + w dt
//   p'   = p + R(yaw) * M(w, dt) * v,  M = [S, -C; C, S],  S = sin(w dt) / w,
//   C = (1 - cos(w dt)) / w,
// with the series S = dt (1 - f^2/6 + f^4/120), C = dt (f/2 - f^3/24 + f^5/720), f = w dt, used
// for |f| < 1e-3 (no division by a small w). With w = 0 this is p + R v dt.
Pose2 integrate_twist(const Pose2& pose, const EgoMotion& ego, double dt_s) noexcept;

}  // namespace fmcwtrack
