// A small Kalman filter on the ego velocity (vx, vy) over frames, fed by EgoVelocityFit.
//
// Model: (vx, vy) is a random walk; between frames dt apart it changes by a white step of
// standard deviation filter_accel_sigma_mps2 * dt on each axis (Q = (accel_sigma * dt)^2 I), which
// is a vehicle's acceleration of that size. The measurement is the fit's (vx, vy) with the fit's
// covariance (R). A fit that is `unreliable`, or whose innovation fails the chi-square gate
// y^T S^-1 y > filter_gate (2 degrees of freedom), is not used: the filter only predicts. After
// `filter_max_rejects` consecutive gated-out reliable fits the filter re-initialises on the next
// reliable fit, so a wrong lock cannot last; the gated fits must come in consecutive frames (a
// frame without a reliable fit resets the count) and agree with each other (each within the gate
// of the previous one, covariances summed), since sparse scenery gives wrong fits that jump. The
// update uses the Joseph form and re-symmetrises P.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_velocity.hpp"

namespace fmcwtrack {

struct EgoVelocityEstimate {
  float vx_mps = 0.0f;
  float vy_mps = 0.0f;
  float std_vx_mps = 0.0f;  // sqrt of the filter's variances
  float std_vy_mps = 0.0f;
  float cov_xx = 0.0f;  // the filter's covariance of (vx, vy), (m/s)^2
  float cov_xy = 0.0f;
  float cov_yy = 0.0f;
  bool valid = false;    // false until the first reliable fit
  bool updated = false;  // this frame's fit was used
  bool gated = false;    // this frame's reliable fit was rejected by the gate
};

class EgoVelocityFilter {
 public:
  struct Params {
    float filter_accel_sigma_mps2 = 0.5f;  // 1-sigma change of velocity per second
    float filter_gate = 16.0f;             // chi-square (2 dof) gate on the innovation
    std::int32_t filter_max_rejects = 5;   // consecutive gated fits before re-initialising
  };

  [[nodiscard]] Status configure(const Params& params);
  void reset() noexcept;

  // One frame at time_s (seconds, non-decreasing; a time going backwards is invalid("time_s")).
  [[nodiscard]] Status update(double time_s, const EgoVelocityFit& fit,
                              EgoVelocityEstimate* out) noexcept;

 private:
  Params params_{};
  bool configured_ = false;
  bool initialised_ = false;
  double last_time_s_ = 0.0;
  std::int32_t rejects_ = 0;
  Eigen::Vector2f last_reject_z_ = Eigen::Vector2f::Zero();  // the last gated fit
  Eigen::Matrix2f last_reject_r_ = Eigen::Matrix2f::Zero();
  Eigen::Vector2f x_ = Eigen::Vector2f::Zero();
  Eigen::Matrix2f p_ = Eigen::Matrix2f::Zero();
};

}  // namespace fmcwtrack
