// Physical constants and the project's one definition of frames and signs.
//
// Radar frame: y along boresight, x to the right (seen from above), metres.
// Azimuth: radians, measured from +y toward +x, so x = r*sin(az), y = r*cos(az).
// Radial velocity: m/s, positive when the target recedes (range increasing).
// World frame: the radar frame at the first frame. Yaw rate: rad/s, positive counter-clockwise
// seen from above. Ego velocity (vx, vy): the radar's own velocity over the ground, in its own
// frame. Amplitudes and SNRs are in dB. Time is in seconds.
#pragma once

#include <cmath>

namespace fmcwtrack {

inline constexpr double kSpeedOfLight = 299792458.0;  // m/s
inline constexpr double kPi = 3.14159265358979323846;

// Polar (range, azimuth) in the radar frame to Cartesian (x, y).
inline void polar_to_xy(float range_m, float azimuth_rad, float* x_m, float* y_m) noexcept {
  *x_m = range_m * std::sin(azimuth_rad);
  *y_m = range_m * std::cos(azimuth_rad);
}

// Range, azimuth and elevation (up positive) to x, y, z.
inline void spherical_to_xyz(float range_m, float azimuth_rad, float elevation_rad, float* x_m,
                             float* y_m, float* z_m) noexcept {
  const float ground = range_m * std::cos(elevation_rad);
  *x_m = ground * std::sin(azimuth_rad);
  *y_m = ground * std::cos(azimuth_rad);
  *z_m = range_m * std::sin(elevation_rad);
}

inline void xy_to_polar(float x_m, float y_m, float* range_m, float* azimuth_rad) noexcept {
  *range_m = std::hypot(x_m, y_m);
  *azimuth_rad = std::atan2(x_m, y_m);
}

// Radial velocity of a static reflector at `azimuth_rad` seen from a radar moving with
// (vx, vy) over the ground in its own frame (positive = receding). Eq. (11), in our signs.
inline float static_radial_velocity(float vx_mps, float vy_mps, float azimuth_rad) noexcept {
  return -(vx_mps * std::sin(azimuth_rad) + vy_mps * std::cos(azimuth_rad));
}

}  // namespace fmcwtrack
