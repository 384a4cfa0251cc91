// Plot: one detected point as clustering and tracking see it, p = (x, y, A, V) of Algorithm 1.
#pragma once

namespace fmcwtrack {

struct Plot {
  float x_m = 0.0f;  // radar frame (core/units_and_frames.hpp)
  float y_m = 0.0f;
  float amplitude_db = 0.0f;  // A
  float velocity_mps = 0.0f;  // V, radial, positive receding (ego-compensated when moving)
};

}  // namespace fmcwtrack
