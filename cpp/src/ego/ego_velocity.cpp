#include "fmcwtrack/ego/ego_velocity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fmcwtrack {

namespace {

// splitmix64: small, fast, and its whole state is one integer (deterministic by construction).
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() noexcept {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) by multiply-shift (bias < n / 2^32, irrelevant here).
  std::size_t below(std::size_t n) noexcept {
    const std::uint64_t r = next() >> 32;
    return static_cast<std::size_t>((r * static_cast<std::uint64_t>(n)) >> 32);
  }
};

struct Normal {
  double a = 0, b = 0, d = 0;  // [a b; b d] = sum [s^2 sc; sc c^2]
  double ex = 0, ey = 0;       // sum [s; c] * (-v)
  int count = 0;
};

// Least squares of the model over the plots with |residual(hyp)| < t.
Normal accumulate(const float* s, const float* c, const float* v, std::size_t n, double vx,
                  double vy, double t) {
  Normal nm;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = static_cast<double>(v[i]) + (vx * s[i] + vy * c[i]);
    if (std::fabs(r) < t) {
      nm.a += static_cast<double>(s[i]) * s[i];
      nm.b += static_cast<double>(s[i]) * c[i];
      nm.d += static_cast<double>(c[i]) * c[i];
      nm.ex -= static_cast<double>(s[i]) * v[i];
      nm.ey -= static_cast<double>(c[i]) * v[i];
      ++nm.count;
    }
  }
  return nm;
}

double condition_of(const Normal& nm) {
  const double tr = nm.a + nm.d;
  const double det = nm.a * nm.d - nm.b * nm.b;
  const double disc = std::sqrt(std::fmax(0.0, 0.25 * tr * tr - det));
  const double lmax = 0.5 * tr + disc;
  const double lmin = 0.5 * tr - disc;
  if (!(lmin > 0.0)) return std::numeric_limits<double>::infinity();
  return lmax / lmin;
}

}  // namespace

Status EgoVelocityEstimator::configure(const Config& config, const Params& params) {
  if (config.max_plots < 2 || config.max_plots > (std::size_t{1} << 24))
    return Status::invalid("max_plots", "must be in [2, 2^24]");
  if (params.ransac_iterations < 1 || params.ransac_iterations > 100000)
    return Status::invalid("ransac_iterations", "must be in [1, 100000]");
  if (!(std::isfinite(params.ransac_inlier_threshold_mps) &&
        params.ransac_inlier_threshold_mps > 0.0f))
    return Status::invalid("ransac_inlier_threshold_mps", "must be finite and > 0");
  if (!(params.ransac_min_pair_sine >= 0.0f && params.ransac_min_pair_sine < 1.0f))
    return Status::invalid("ransac_min_pair_sine", "must be in [0, 1)");
  if (params.min_inliers < 2) return Status::invalid("min_inliers", "must be >= 2");
  if (!(params.min_inlier_fraction >= 0.0f && params.min_inlier_fraction <= 1.0f))
    return Status::invalid("min_inlier_fraction", "must be in [0, 1]");
  if (!(params.max_condition >= 1.0f)) return Status::invalid("max_condition", "must be >= 1");
  if (!(std::isfinite(params.covariance_sigma_floor_mps) &&
        params.covariance_sigma_floor_mps >= 0.0f))
    return Status::invalid("covariance_sigma_floor_mps", "must be finite and >= 0");
  if (params.min_directions < 1) return Status::invalid("min_directions", "must be >= 1");
  if (!(std::isfinite(params.direction_gap_rad) && params.direction_gap_rad >= 0.0f))
    return Status::invalid("direction_gap_rad", "must be finite and >= 0");
  config_ = config;
  params_ = params;
  s_.reset_capacity(config.max_plots);
  c_.reset_capacity(config.max_plots);
  v_.reset_capacity(config.max_plots);
  az_.reset_capacity(config.max_plots);
  configured_ = true;
  return Status::ok();
}

Status EgoVelocityEstimator::estimate(const Plot* plots, std::size_t n, const EgoMotion* hint,
                                      EgoVelocityFit* out) noexcept {
  if (!configured_)
    return Status(StatusCode::kNotConfigured, "EgoVelocityEstimator", "not configured");
  if (out == nullptr) return Status::invalid("out", "null result");
  if (n > 0 && plots == nullptr) return Status::invalid("plots", "null buffer");
  EgoVelocityFit fit;
  s_.clear();
  c_.clear();
  v_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Plot& p = plots[i];
    if (!(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.velocity_mps))) {
      ++fit.skipped;
      continue;
    }
    const float r = std::hypot(p.x_m, p.y_m);
    if (!(r > 0.0f)) {
      ++fit.skipped;
      continue;
    }
    if (s_.full()) {
      fit.truncated = true;
      continue;
    }
    s_.push_back(p.x_m / r);
    c_.push_back(p.y_m / r);
    v_.push_back(p.velocity_mps);
  }
  const std::size_t m = s_.size();
  fit.used = static_cast<std::int32_t>(m);
  if (m < 2) {
    fit.flags = kEgoFitTooFewPlots;
    *out = fit;
    return Status::ok();
  }
  const float* s = s_.data();
  const float* c = c_.data();
  const float* v = v_.data();
  const double t = params_.ransac_inlier_threshold_mps;
  const double t2 = t * t;

  auto score = [&](double vx, double vy) {
    double sum = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      const double r = static_cast<double>(v[i]) + (vx * s[i] + vy * c[i]);
      sum += std::fmin(r * r, t2);
    }
    return sum;
  };

  double best_vx = 0.0;
  double best_vy = 0.0;
  double best_score = std::numeric_limits<double>::infinity();
  if (hint != nullptr && std::isfinite(hint->vx_mps) && std::isfinite(hint->vy_mps)) {
    best_vx = hint->vx_mps;
    best_vy = hint->vy_mps;
    best_score = score(best_vx, best_vy);
  }
  SplitMix64 rng{params_.ransac_seed};
  const double min_det = params_.ransac_min_pair_sine;
  for (std::int32_t it = 0; it < params_.ransac_iterations; ++it) {
    const std::size_t i = rng.below(m);
    std::size_t j = rng.below(m - 1);
    if (j >= i) ++j;
    // s_i vx + c_i vy = -v_i ; s_j vx + c_j vy = -v_j (Cramer's rule).
    const double det = static_cast<double>(s[i]) * c[j] - static_cast<double>(s[j]) * c[i];
    if (std::fabs(det) < min_det) continue;
    const double bi = -static_cast<double>(v[i]);
    const double bj = -static_cast<double>(v[j]);
    const double vx = (bi * c[j] - bj * c[i]) / det;
    const double vy = (s[i] * bj - s[j] * bi) / det;
    const double sc = score(vx, vy);
    if (sc < best_score) {
      best_score = sc;
      best_vx = vx;
      best_vy = vy;
    }
  }

  // Two rounds of least squares on the inliers of the current solution.
  double vx = best_vx;
  double vy = best_vy;
  Normal nm;
  bool solved = false;
  for (int round = 0; round < 2; ++round) {
    const Normal cand = accumulate(s, c, v, m, vx, vy, t);
    const double det = cand.a * cand.d - cand.b * cand.b;
    if (cand.count < 2 || !(det > 1e-12 * (cand.a + cand.d) * (cand.a + cand.d))) {
      if (round == 0) nm = cand;
      break;
    }
    nm = cand;
    vx = (cand.d * cand.ex - cand.b * cand.ey) / det;
    vy = (cand.a * cand.ey - cand.b * cand.ex) / det;
    solved = true;
  }
  if (solved) nm = accumulate(s, c, v, m, vx, vy, t);

  double ss = 0.0;
  int inl = 0;
  az_.clear();
  for (std::size_t i = 0; i < m; ++i) {
    const double r = static_cast<double>(v[i]) + (vx * s[i] + vy * c[i]);
    if (std::fabs(r) < t) {
      ss += r * r;
      ++inl;
      az_.push_back(std::atan2(s[i], c[i]));
    }
  }
  std::sort(az_.begin(), az_.end());
  int directions = az_.empty() ? 0 : 1;
  for (std::size_t i = 1; i < az_.size(); ++i)
    if (az_[i] - az_[i - 1] > params_.direction_gap_rad) ++directions;
  const double rms = inl > 0 ? std::sqrt(ss / inl) : 0.0;
  const double cond = condition_of(nm);
  fit.vx_mps = static_cast<float>(vx);
  fit.vy_mps = static_cast<float>(vy);
  fit.inliers = inl;
  fit.residual_rms_mps = static_cast<float>(rms);
  fit.condition = static_cast<float>(std::fmin(cond, 3.0e38));
  const double det = nm.a * nm.d - nm.b * nm.b;
  if (det > 0.0) {
    const double sigma = std::fmax(rms, static_cast<double>(params_.covariance_sigma_floor_mps));
    const double k = sigma * sigma / det;
    fit.cov_xx = static_cast<float>(k * nm.d);
    fit.cov_xy = static_cast<float>(-k * nm.b);
    fit.cov_yy = static_cast<float>(k * nm.a);
  } else {
    fit.cov_xx = fit.cov_yy = std::numeric_limits<float>::infinity();
    fit.cov_xy = 0.0f;
  }
  if (inl < params_.min_inliers) fit.flags |= kEgoFitTooFewInliers;
  if (static_cast<double>(inl) <
      static_cast<double>(params_.min_inlier_fraction) * static_cast<double>(m))
    fit.flags |= kEgoFitLowInlierFraction;
  if (!(cond <= params_.max_condition)) fit.flags |= kEgoFitIllConditioned;
  if (directions < params_.min_directions) fit.flags |= kEgoFitFewDirections;
  *out = fit;
  return Status::ok();
}

}  // namespace fmcwtrack
