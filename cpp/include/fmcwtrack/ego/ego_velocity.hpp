// Ego velocity from the radar itself: a robust fit of the static-scenery Doppler model
//
//   V_r,i = -(vx sin az_i + vy cos az_i) + noise          (eq. (11) in our signs)
//
// over one frame's plots. Static returns usually dominate a frame, so:
//  1. RANSAC: `ransac_iterations` minimal samples of two plots, each solved exactly (2x2 system
//     with determinant sin(az_i - az_j); pairs with |det| < ransac_min_pair_sine are skipped but
//     still count as an iteration). Hypotheses are scored MSAC-style, sum(min(r^2, t^2)) with
//     t = ransac_inlier_threshold_mps, lowest wins (ties keep the earlier one). An optional hint
//     (e.g. the previous frame's estimate) is scored first as one more hypothesis.
//  2. Least squares on the inliers (|r| < t), then the inliers are recomputed with that solution
//     and the least squares is solved once more.
// Deterministic: the PRNG (splitmix64) is re-seeded with `ransac_seed` on every call, so a frame's
// estimate depends only on that frame's plots (and the hint), and the iteration count is fixed.
//
// The fit is `unreliable` (reason bits below) when: fewer than 2 usable plots; fewer than
// `min_inliers` inliers; an inlier fraction below `min_inlier_fraction`; or an ill-conditioned
// normal matrix sum [s^2 sc; sc c^2] over the inliers (condition number above `max_condition`),
// which is what too narrow an azimuth spread gives (vx is unobservable near boresight alone);
// or inliers from fewer than `min_directions` distinct directions (azimuths more than
// `direction_gap_rad` apart): two objects alone (a post and a pedestrian) are fitted exactly by a
// wrong (vx, vy), two equations for two unknowns, with no residual to show it.
// The covariance of (vx, vy) is sigma^2 (J^T J)^-1 with sigma = max(residual RMS,
// covariance_sigma_floor_mps), for a filter downstream.
//
// Yaw rate is not observable from one radar's Doppler (a rotation about the radar's own origin
// does not change ranges), so the estimate has none.
//
// Non-finite plots and plots at the origin are skipped and counted. Plots beyond the capacity
// `Config::max_plots` are ignored (the first max_plots usable plots are used) and flagged.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion_state.hpp"

namespace fmcwtrack {

enum EgoFitFlags : std::uint32_t {
  kEgoFitTooFewPlots = 1u << 0,        // fewer than 2 usable plots (no fit at all)
  kEgoFitTooFewInliers = 1u << 1,      // inliers < min_inliers
  kEgoFitLowInlierFraction = 1u << 2,  // inliers / usable < min_inlier_fraction
  kEgoFitIllConditioned = 1u << 3,     // poor azimuth spread
  kEgoFitFewDirections = 1u << 4,      // inliers from fewer than min_directions azimuths
};

struct EgoVelocityFit {
  float vx_mps = 0.0f;
  float vy_mps = 0.0f;
  float cov_xx = 0.0f;  // covariance of (vx, vy), (m/s)^2
  float cov_xy = 0.0f;
  float cov_yy = 0.0f;
  float residual_rms_mps = 0.0f;  // RMS of the inliers' residuals
  float condition = 0.0f;         // condition number of the inliers' normal matrix
  std::int32_t inliers = 0;
  std::int32_t used = 0;     // usable plots considered
  std::int32_t skipped = 0;  // non-finite or at the origin
  bool truncated = false;    // more usable plots than Config::max_plots
  std::uint32_t flags = 0;   // EgoFitFlags; unreliable when non-zero
  bool unreliable() const noexcept { return flags != 0; }
};

class EgoVelocityEstimator {
 public:
  struct Config {
    std::size_t max_plots = 4096;  // plots per frame the fit can hold
  };
  struct Params {
    std::int32_t ransac_iterations = 100;       // fixed number of minimal samples
    float ransac_inlier_threshold_mps = 0.25f;  // t: inlier when |residual| < t
    float ransac_min_pair_sine = 0.05f;         // skip pairs closer than ~3 deg in azimuth
    std::uint64_t ransac_seed = 0x5eed5eedULL;  // PRNG seed (re-seeded every call)
    std::int32_t min_inliers = 6;               // fewer: unreliable
    float min_inlier_fraction = 0.3f;           // lower: unreliable
    float max_condition = 100.0f;               // larger: unreliable (poor azimuth spread)
    float covariance_sigma_floor_mps = 0.03f;   // lower bound of sigma in the covariance
    std::int32_t min_directions = 3;            // distinct inlier directions needed
    float direction_gap_rad = 0.05f;            // azimuths further apart are distinct
  };

  [[nodiscard]] Status configure(const Config& config, const Params& params);
  const Params& params() const noexcept { return params_; }
  const Config& config() const noexcept { return config_; }

  // Fits (vx, vy) to plots[0..n). `hint` (may be nullptr) is scored as an extra hypothesis.
  // Returns not-configured or invalid("plots") for a null buffer; otherwise ok, with the fit's
  // quality in `out->flags`.
  [[nodiscard]] Status estimate(const Plot* plots, std::size_t n, const EgoMotion* hint,
                                EgoVelocityFit* out) noexcept;

 private:
  Config config_{};
  Params params_{};
  bool configured_ = false;
  BoundedVector<float> s_;   // sin az
  BoundedVector<float> c_;   // cos az
  BoundedVector<float> v_;   // radial velocity
  BoundedVector<float> az_;  // scratch: inlier azimuths
};

}  // namespace fmcwtrack
