// EgoMotionStage: the per-frame ego-motion step of a moving radar, run before clustering.
//
// Per frame, given the frame's plots (radar frame, radial velocity positive receding):
//  1. The ego motion: the caller's (e.g. from ego.csv) when given; otherwise, when
//     `estimate_from_radar` is set, a RANSAC + least-squares fit of the plots' Doppler
//     (ego_velocity.hpp), optionally smoothed over frames (`smooth`, ego_velocity_filter.hpp);
//     otherwise a static radar (all zeros). An estimate has no yaw rate (not observable).
//     Until the estimate is valid (no reliable fit yet) the stage uses a static radar and says so
//     in EgoFrame::ego_valid.
//  2. Static/moving separation: compensates every plot's radial velocity in place
//     (V_r - V_static) and writes the moving mask, eq. (12) (static_separation.hpp).
//  3. The radar's pose in the world frame, integrated over the frame time stamps (pose.hpp).
// With a static radar (ego all zeros) the plots come out exactly as they went in and the pose
// stays the identity, so a tracker downstream gives exactly its static-radar result.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion_state.hpp"
#include "fmcwtrack/ego/ego_velocity.hpp"
#include "fmcwtrack/ego/ego_velocity_filter.hpp"
#include "fmcwtrack/ego/pose.hpp"
#include "fmcwtrack/ego/static_separation.hpp"

namespace fmcwtrack {

struct EgoFrame {
  EgoMotion ego{};             // the ego motion used for this frame
  bool ego_valid = false;      // false: no ego given and no valid estimate (static radar assumed)
  bool ego_estimated = false;  // ego comes from the radar (fit + filter), not the caller
  EgoVelocityFit fit{};        // this frame's fit (when estimated)
  EgoVelocityEstimate filtered{};  // the filter's output (when estimated and smooth)
  EgoCovariance ego_covariance{};  // of ego (vx, vy) when estimated (filter or fit), else 0
  Pose2 pose{};                    // radar pose in the world frame at this frame
  SeparationStats separation{};
};

class EgoMotionStage {
 public:
  struct Config {
    std::size_t max_plots = 4096;  // plots per frame the ego fit can hold
  };
  struct Params {
    StaticSeparator::Params separation{};
    EgoVelocityEstimator::Params estimation{};
    EgoVelocityFilter::Params filter{};
    bool estimate_from_radar = false;  // estimate the ego motion when the caller gives none
    bool smooth = true;  // filter the estimate over frames (else use each frame's fit)
  };

  [[nodiscard]] Status configure(const Config& config, const Params& params);
  // Back to the first frame: the next frame defines the world frame again.
  void reset() noexcept;

  // One frame. `given` may be nullptr (no ego for this frame). Compensates plots[0..n) in place
  // and writes moving_mask[0..n) (may be nullptr). Errors: not configured; time_s non-finite or
  // going backwards, or a non-finite `given` (invalid, nothing changed).
  [[nodiscard]] Status process(double time_s, const EgoMotion* given, Plot* plots, std::size_t n,
                               std::uint8_t* moving_mask, EgoFrame* out) noexcept;

  const Params& params() const noexcept { return params_; }
  const StaticSeparator& separator() const noexcept { return separator_; }
  const Pose2& pose() const noexcept { return poses_.pose(); }

 private:
  Params params_{};
  bool configured_ = false;
  bool has_last_time_ = false;
  double last_time_s_ = 0.0;
  bool has_hint_ = false;
  EgoMotion hint_{};
  StaticSeparator separator_{};
  EgoVelocityEstimator estimator_{};
  EgoVelocityFilter filter_{};
  DeadReckoner poses_{};
};

}  // namespace fmcwtrack
