#include "fmcwtrack/ego/ego_motion.hpp"

#include <cmath>

namespace fmcwtrack {

Status EgoMotionStage::configure(const Config& config, const Params& params) {
  FMCWTRACK_RETURN_IF_ERROR(separator_.configure(params.separation));
  EgoVelocityEstimator::Config ec;
  ec.max_plots = config.max_plots;
  FMCWTRACK_RETURN_IF_ERROR(estimator_.configure(ec, params.estimation));
  FMCWTRACK_RETURN_IF_ERROR(filter_.configure(params.filter));
  params_ = params;
  configured_ = true;
  reset();
  return Status::ok();
}

void EgoMotionStage::reset() noexcept {
  has_last_time_ = false;
  last_time_s_ = 0.0;
  has_hint_ = false;
  hint_ = EgoMotion{};
  filter_.reset();
  poses_.reset();
}

Status EgoMotionStage::process(double time_s, const EgoMotion* given, Plot* plots, std::size_t n,
                               std::uint8_t* moving_mask, EgoFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "EgoMotionStage", "not configured");
  if (!std::isfinite(time_s)) return Status::invalid("time_s", "non-finite time");
  if (has_last_time_ && time_s < last_time_s_)
    return Status::invalid("time_s", "time went backwards");
  if (given != nullptr && !is_finite(*given))
    return Status::invalid("ego", "non-finite ego velocity");
  if (n > 0 && plots == nullptr) return Status::invalid("plots", "null buffer");

  EgoFrame f;
  if (given != nullptr) {
    f.ego = *given;
    f.ego_valid = true;
  } else if (params_.estimate_from_radar) {
    f.ego_estimated = true;
    FMCWTRACK_RETURN_IF_ERROR(estimator_.estimate(plots, n, has_hint_ ? &hint_ : nullptr, &f.fit));
    if (params_.smooth) {
      FMCWTRACK_RETURN_IF_ERROR(filter_.update(time_s, f.fit, &f.filtered));
      if (f.filtered.valid) {
        f.ego.vx_mps = f.filtered.vx_mps;
        f.ego.vy_mps = f.filtered.vy_mps;
        f.ego_covariance = EgoCovariance{f.filtered.cov_xx, f.filtered.cov_xy, f.filtered.cov_yy};
        f.ego_valid = true;
      }
    } else if (!f.fit.unreliable()) {
      f.ego.vx_mps = f.fit.vx_mps;
      f.ego.vy_mps = f.fit.vy_mps;
      f.ego_covariance = EgoCovariance{f.fit.cov_xx, f.fit.cov_xy, f.fit.cov_yy};
      f.ego_valid = true;
    }
    if (f.ego_valid) {
      hint_ = f.ego;
      has_hint_ = true;
    }
  }
  FMCWTRACK_RETURN_IF_ERROR(poses_.step(time_s, f.ego, &f.pose));
  FMCWTRACK_RETURN_IF_ERROR(separator_.process(f.ego, f.ego_estimated ? &f.ego_covariance : nullptr,
                                               plots, n, moving_mask, &f.separation));
  has_last_time_ = true;
  last_time_s_ = time_s;
  if (out != nullptr) *out = f;
  return Status::ok();
}

}  // namespace fmcwtrack
