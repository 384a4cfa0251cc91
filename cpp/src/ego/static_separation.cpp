#include "fmcwtrack/ego/static_separation.hpp"

#include <cmath>

namespace fmcwtrack {

bool is_finite(const EgoMotion& ego) noexcept {
  return std::isfinite(ego.vx_mps) && std::isfinite(ego.vy_mps) &&
         std::isfinite(ego.yaw_rate_rad_per_s);
}

Status StaticSeparator::configure(const Params& params) {
  if (!(std::isfinite(params.delta_v0_mps) && params.delta_v0_mps >= 0.0f))
    return Status::invalid("delta_v0_mps", "must be finite and >= 0");
  if (!(std::isfinite(params.delta_v_per_speed) && params.delta_v_per_speed >= 0.0f))
    return Status::invalid("delta_v_per_speed", "must be finite and >= 0");
  if (!(std::isfinite(params.delta_v_per_tangential) && params.delta_v_per_tangential >= 0.0f))
    return Status::invalid("delta_v_per_tangential", "must be finite and >= 0");
  if (!(std::isfinite(params.delta_v_per_sigma) && params.delta_v_per_sigma >= 0.0f))
    return Status::invalid("delta_v_per_sigma", "must be finite and >= 0");
  params_ = params;
  configured_ = true;
  return Status::ok();
}

namespace {

// Unit line of sight (sin az, cos az) of a plot; false when undefined.
inline bool line_of_sight(float x, float y, float* s, float* c) noexcept {
  if (!(std::isfinite(x) && std::isfinite(y))) return false;
  const float r = std::hypot(x, y);
  if (!(r > 0.0f)) return false;
  *s = x / r;
  *c = y / r;
  return true;
}

inline float threshold(const StaticSeparator::Params& p, const EgoMotion& ego, float s,
                       float c) noexcept {
  const float speed = std::hypot(ego.vx_mps, ego.vy_mps);
  const float tangential = std::fabs(ego.vx_mps * c - ego.vy_mps * s);
  return p.delta_v0_mps + p.delta_v_per_speed * speed + p.delta_v_per_tangential * tangential;
}

}  // namespace

float StaticSeparator::threshold_mps(const EgoMotion& ego, float x_m, float y_m) const noexcept {
  float s = 0.0f;
  float c = 1.0f;
  line_of_sight(x_m, y_m, &s, &c);
  return threshold(params_, ego, s, c);
}

Status StaticSeparator::process(const EgoMotion& ego, Plot* plots, std::size_t n,
                                std::uint8_t* moving_mask, SeparationStats* stats) const noexcept {
  return process(ego, nullptr, plots, n, moving_mask, stats);
}

Status StaticSeparator::process(const EgoMotion& ego, const EgoCovariance* covariance, Plot* plots,
                                std::size_t n, std::uint8_t* moving_mask,
                                SeparationStats* stats) const noexcept {
  if (covariance != nullptr && !(std::isfinite(covariance->xx) && std::isfinite(covariance->xy) &&
                                 std::isfinite(covariance->yy)))
    return Status::invalid("ego", "non-finite ego covariance");
  if (!configured_) return Status(StatusCode::kNotConfigured, "StaticSeparator", "not configured");
  if (!is_finite(ego)) return Status::invalid("ego", "non-finite ego velocity");
  if (n > 0 && plots == nullptr) return Status::invalid("plots", "null buffer");
  SeparationStats st;
  st.plots = n;
  for (std::size_t i = 0; i < n; ++i) {
    Plot& p = plots[i];
    float s = 0.0f;
    float c = 0.0f;
    std::uint8_t moving = 0;
    if (line_of_sight(p.x_m, p.y_m, &s, &c) && std::isfinite(p.velocity_mps)) {
      // eq. (11) in our signs: V_static = -(vx sin az + vy cos az).
      const float v_static = -(ego.vx_mps * s + ego.vy_mps * c);
      p.velocity_mps = p.velocity_mps - v_static;
      float dv = threshold(params_, ego, s, c);
      if (covariance != nullptr) {
        const float var =
            s * s * covariance->xx + 2.0f * s * c * covariance->xy + c * c * covariance->yy;
        dv += params_.delta_v_per_sigma * std::sqrt(std::fmax(var, 0.0f));
      }
      moving = std::fabs(p.velocity_mps) > dv ? 1 : 0;  // eq. (12)
      st.moving += moving;
    } else {
      ++st.skipped;
    }
    if (moving_mask != nullptr) moving_mask[i] = moving;
  }
  if (stats != nullptr) *stats = st;
  return Status::ok();
}

}  // namespace fmcwtrack
