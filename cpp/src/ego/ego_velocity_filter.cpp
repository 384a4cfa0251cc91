#include "fmcwtrack/ego/ego_velocity_filter.hpp"

#include <cmath>

namespace fmcwtrack {

Status EgoVelocityFilter::configure(const Params& params) {
  if (!(std::isfinite(params.filter_accel_sigma_mps2) && params.filter_accel_sigma_mps2 >= 0.0f))
    return Status::invalid("filter_accel_sigma_mps2", "must be finite and >= 0");
  if (!(std::isfinite(params.filter_gate) && params.filter_gate > 0.0f))
    return Status::invalid("filter_gate", "must be finite and > 0");
  if (params.filter_max_rejects < 1) return Status::invalid("filter_max_rejects", "must be >= 1");
  params_ = params;
  configured_ = true;
  reset();
  return Status::ok();
}

void EgoVelocityFilter::reset() noexcept {
  initialised_ = false;
  rejects_ = 0;
  last_time_s_ = 0.0;
  x_.setZero();
  p_.setZero();
}

Status EgoVelocityFilter::update(double time_s, const EgoVelocityFit& fit,
                                 EgoVelocityEstimate* out) noexcept {
  if (!configured_)
    return Status(StatusCode::kNotConfigured, "EgoVelocityFilter", "not configured");
  if (out == nullptr) return Status::invalid("out", "null result");
  if (!std::isfinite(time_s)) return Status::invalid("time_s", "non-finite time");
  if (initialised_ && time_s < last_time_s_)
    return Status::invalid("time_s", "time went backwards");
  EgoVelocityEstimate est;
  Eigen::Vector2f z(fit.vx_mps, fit.vy_mps);
  Eigen::Matrix2f r;
  r << fit.cov_xx, fit.cov_xy, fit.cov_xy, fit.cov_yy;
  const bool usable = !fit.unreliable() && z.allFinite() && r.allFinite();

  if (initialised_) {
    const float dt = static_cast<float>(time_s - last_time_s_);
    const float q = params_.filter_accel_sigma_mps2 * dt;
    p_ += Eigen::Matrix2f::Identity() * (q * q);
    last_time_s_ = time_s;
    // Re-initialisation needs max_rejects gated fits in consecutive frames: a frame without a
    // reliable fit breaks the run (a genuine change of the ego motion gives reliable fits every
    // frame; sparse scenery gives wrong but "reliable" fits now and then, e.g. at the end of a
    // drive past the scenery, which must not re-initialise the filter).
    if (!usable) rejects_ = 0;
    if (usable) {
      const Eigen::Matrix2f s = p_ + r;
      const Eigen::Vector2f y = z - x_;
      const float det = s(0, 0) * s(1, 1) - s(0, 1) * s(1, 0);
      bool done = false;
      if (det > 0.0f && std::isfinite(det)) {
        Eigen::Matrix2f s_inv;
        s_inv << s(1, 1), -s(0, 1), -s(1, 0), s(0, 0);
        s_inv /= det;
        const float d2 = y.dot(s_inv * y);
        if (d2 <= params_.filter_gate) {
          const Eigen::Matrix2f k = p_ * s_inv;
          const Eigen::Vector2f x_new = x_ + k * y;
          const Eigen::Matrix2f ikh = Eigen::Matrix2f::Identity() - k;
          Eigen::Matrix2f p_new = ikh * p_ * ikh.transpose() + k * r * k.transpose();
          p_new = 0.5f * (p_new + p_new.transpose()).eval();
          if (x_new.allFinite() && p_new.allFinite()) {
            x_ = x_new;
            p_ = p_new;
            est.updated = true;
            rejects_ = 0;
          }
          done = true;
        }
      }
      if (!done) {
        est.gated = true;
        // The run of gated fits must also agree with itself (each within the gate of the one
        // before, with both covariances): a genuine change of motion gives consistent fits,
        // sparse scenery (a few static plots and movers) wrong fits that jump around.
        bool agrees = rejects_ == 0;
        if (!agrees) {
          const Eigen::Matrix2f sr = r + last_reject_r_;
          const Eigen::Vector2f dz = z - last_reject_z_;
          const float dr = sr(0, 0) * sr(1, 1) - sr(0, 1) * sr(1, 0);
          if (dr > 0.0f && std::isfinite(dr)) {
            Eigen::Matrix2f sr_inv;
            sr_inv << sr(1, 1), -sr(0, 1), -sr(1, 0), sr(0, 0);
            sr_inv /= dr;
            agrees = dz.dot(sr_inv * dz) <= params_.filter_gate;
          }
        }
        if (!agrees) rejects_ = 0;
        last_reject_z_ = z;
        last_reject_r_ = r;
        if (++rejects_ >= params_.filter_max_rejects) {
          // Re-initialise on this fit: the lock was wrong or the motion changed abruptly.
          x_ = z;
          p_ = r;
          rejects_ = 0;
          est.updated = true;
        }
      }
    }
  } else if (usable) {
    x_ = z;
    p_ = r;
    last_time_s_ = time_s;
    initialised_ = true;
    est.updated = true;
  }
  est.valid = initialised_;
  est.vx_mps = x_(0);
  est.vy_mps = x_(1);
  est.std_vx_mps = std::sqrt(std::fmax(p_(0, 0), 0.0f));
  est.std_vy_mps = std::sqrt(std::fmax(p_(1, 1), 0.0f));
  est.cov_xx = p_(0, 0);
  est.cov_xy = p_(0, 1);
  est.cov_yy = p_(1, 1);
  *out = est;
  return Status::ok();
}

}  // namespace fmcwtrack
