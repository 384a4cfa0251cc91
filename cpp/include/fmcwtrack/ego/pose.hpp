// The radar's pose in the world frame, integrated from its ego motion, and the transforms
// between the radar and world frames.
//
// World frame: the radar frame at the first frame (x right, y boresight, seen from above).
// Pose (x, y, yaw): the radar's origin in the world and the angle of its frame, positive
// counter-clockwise. A vector u in the radar frame is R(yaw) u in the world, with
// R(a) = [cos a, -sin a; sin a, cos a].
//
// Integration between frames k-1 and k (dt = t_k - t_{k-1}): the twist (v, w) is held constant
// over dt at the mean of the two frames' twists (v in the body frame, w the yaw rate). For a
// constant twist the motion is exact:
//   yaw_k = yaw_{k-1} + w dt
//   p_k   = p_{k-1} + R(yaw_{k-1}) * M(w, dt) * v,
//   M     = [S, -C; C, S],  S = sin(w dt) / w,  C = (1 - cos(w dt)) / w,
// with the series S = dt (1 - f^2/6 + f^4/120), C = dt (f/2 - f^3/24 + f^5/720), f = w dt,
// used for |f| < 1e-3 (no division by a small w). With w = 0 this is p + R v dt.
// The mean twist makes a linearly changing velocity second-order accurate and is exact for
// a constant one. The state is kept in double: poses accumulate over long drives.
#pragma once

#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion_state.hpp"

namespace fmcwtrack {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// Point in the radar frame at `pose` -> world frame, and back.
void to_world(const Pose2& pose, float x_m, float y_m, float* wx_m, float* wy_m) noexcept;
void to_radar(const Pose2& pose, float wx_m, float wy_m, float* x_m, float* y_m) noexcept;

// A free vector (e.g. a velocity difference) rotated between the frames (no translation).
void rotate_to_world(const Pose2& pose, float ux, float uy, float* wx, float* wy) noexcept;
void rotate_to_radar(const Pose2& pose, float wx, float wy, float* ux, float* uy) noexcept;

// Velocity of a target at (x, y) in the radar frame whose coordinates change at (vx, vy) in that
// (moving, rotating) frame -> its velocity over the ground in world axes:
//   v_world = R(yaw) (v_rel + v_ego + w z x r),  z x r = (-y, x).
void velocity_to_world(const Pose2& pose, const EgoMotion& ego, float x_m, float y_m,
                       float vx_rel_mps, float vy_rel_mps, float* wvx_mps, float* wvy_mps) noexcept;
// The inverse: a world velocity of a target at radar-frame (x, y) -> its rate in the radar frame.
void velocity_to_radar(const Pose2& pose, const EgoMotion& ego, float x_m, float y_m, float wvx_mps,
                       float wvy_mps, float* vx_rel_mps, float* vy_rel_mps) noexcept;

// Pose after moving with the constant twist `ego` for dt seconds from `pose` (above).
Pose2 integrate_twist(const Pose2& pose, const EgoMotion& ego, double dt_s) noexcept;

// Dead reckoning: the radar's pose in the world frame, integrating its ego twist frame by frame.
class DeadReckoner {
 public:
  void reset() noexcept;
  // The pose at time_s given the ego motion at that frame. The first call gives the identity
  // (the world frame). Non-finite input: invalid("ego"/"time_s"); time going backwards:
  // invalid("time_s"); the pose is then unchanged.
  [[nodiscard]] Status step(double time_s, const EgoMotion& ego, Pose2* out) noexcept;
  const Pose2& pose() const noexcept { return pose_; }
  bool started() const noexcept { return started_; }

 private:
  Pose2 pose_{};
  EgoMotion last_ego_{};
  double last_time_s_ = 0.0;
  bool started_ = false;
};

}  // namespace fmcwtrack
