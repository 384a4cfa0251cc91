// EgoMotion: the radar's own motion over the ground at one frame. This header holds only the
// struct so that every stage (ego-motion, tracking, pipeline) can share one definition.
#pragma once

namespace fmcwtrack {

// Conventions: core/units_and_frames.hpp. (vx, vy) is the radar's velocity over the ground,
// expressed in the radar's own frame at that instant (y boresight, x right); yaw_rate_rad_per_s is
// the rotation rate of the radar frame, positive counter-clockwise seen from above. A static radar
// is EgoMotion{} (all zeros). A static reflector at azimuth az then shows the radial velocity
// static_radial_velocity(vx, vy, az) = -(vx sin az + vy cos az), eq. (11) in our signs.
struct EgoMotion {
  float vx_mps = 0.0f;
  float vy_mps = 0.0f;
  float yaw_rate_rad_per_s = 0.0f;
};

}  // namespace fmcwtrack
