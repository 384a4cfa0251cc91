// Static/moving separation of plots seen from a moving radar: eqs. (11)-(12).
//
// A static reflector at azimuth az = atan2(x, y) shows V_static = -(vx sin az + vy cos az)
// (core/units_and_frames.hpp, positive = receding). Compensation replaces each plot's radial
// velocity by V_r - V_static, which is ~0 for static scenery, so that the clustering's V_thres
// and the tracker's S_vel compare velocities over the ground. A plot is moving when
// |V_r - V_static| > delta_v (eq. 12), with the threshold rule
//
//   delta_v(az) = delta_v0_mps + delta_v_per_speed * |v_ego| + delta_v_per_tangential * |v_t(az)|
//
// where |v_ego| = hypot(vx, vy) and v_t(az) = vx cos az - vy sin az is the ego velocity across the
// line of sight. Why: an azimuth error s_az moves V_static by |v_t(az)| * s_az, so the tangential
// term covers the azimuth noise (k ~ 2.5 s_az), and the speed term covers the error of the ego
// velocity itself, which grows with speed. For a static radar delta_v = delta_v0_mps and the
// compensated velocity equals the measured one bit for bit.
//
// When the ego velocity is an estimate with covariance P (EgoCovariance, e.g. the ego filter's),
// the error of V_static along the line of sight u = (sin az, cos az) has the standard deviation
// sigma_s = sqrt(u^T P u), and the threshold grows by delta_v_per_sigma * sigma_s: a plot is
// moving only when its compensated velocity is beyond what the uncertainty of the ego motion
// explains (an ego velocity given without covariance, e.g. from ego.csv, adds nothing).
//
// Non-finite plots (x, y or velocity NaN/Inf) are skipped and counted: their velocity is left as it
// is and they are marked static (mask 0). A plot at the origin (azimuth undefined) is handled the
// same way. A non-finite ego motion is rejected with a Status and nothing is written.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion_state.hpp"

namespace fmcwtrack {

// Covariance of an estimated ego velocity (vx, vy), (m/s)^2.
struct EgoCovariance {
  float xx = 0.0f;
  float xy = 0.0f;
  float yy = 0.0f;
};

struct SeparationStats {
  std::size_t plots = 0;    // plots given
  std::size_t moving = 0;   // plots classified moving
  std::size_t skipped = 0;  // non-finite or at the origin: left unchanged, marked static
};

class StaticSeparator {
 public:
  struct Params {
    float delta_v0_mps = 0.25f;            // threshold for a static radar (noise of V_r)
    float delta_v_per_speed = 0.02f;       // growth with |ego speed| (m/s per m/s)
    float delta_v_per_tangential = 0.05f;  // growth with the ego speed across the line of sight
    float delta_v_per_sigma = 3.0f;        // growth with the ego estimate's std along the LOS
  };

  [[nodiscard]] Status configure(const Params& params);
  const Params& params() const noexcept { return params_; }

  // The threshold delta_v for a plot at (x, y) under `ego` (the rule above).
  float threshold_mps(const EgoMotion& ego, float x_m, float y_m) const noexcept;

  // Compensates plots[i].velocity_mps in place (V_r - V_static) and writes moving_mask[i]
  // (1 moving, 0 static) for i < n; moving_mask may be nullptr. `stats` may be nullptr.
  // Returns invalid("ego", ...) for a non-finite ego (nothing written).
  [[nodiscard]] Status process(const EgoMotion& ego, Plot* plots, std::size_t n,
                               std::uint8_t* moving_mask, SeparationStats* stats) const noexcept;
  // The same with the ego velocity's covariance (may be nullptr: none).
  [[nodiscard]] Status process(const EgoMotion& ego, const EgoCovariance* covariance, Plot* plots,
                               std::size_t n, std::uint8_t* moving_mask,
                               SeparationStats* stats) const noexcept;

 private:
  Params params_{};
  bool configured_ = false;
};

// True when every field of `ego` is finite.
bool is_finite(const EgoMotion& ego) noexcept;

}  // namespace fmcwtrack
