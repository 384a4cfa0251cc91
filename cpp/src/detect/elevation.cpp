#include "fmcwtrack/detect/elevation.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

Status ElevationEstimator::configure(const VirtualArray& va, int bins) {
  if (!va.has_elevation()) return Status::invalid("elevation", "the array has one row only");
  if (bins < 8 || bins % 2 != 0) return Status::invalid("elevation_bins", "must be even, >= 8");
  rows_ = va.rows;
  bins_ = bins;
  count_ = va.count;
  double az0 = 0.0;
  bool first = true;
  for (int n = 0; n < va.count; ++n) {
    const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
    if (e.used && (first || e.az < az0)) {
      az0 = e.az;
      first = false;
    }
  }
  for (int n = 0; n < va.count; ++n) {
    const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
    row_of_[static_cast<std::size_t>(n)] = -1;
    az_[static_cast<std::size_t>(n)] = e.az - az0;
    el_[static_cast<std::size_t>(n)] = e.el - va.row_el[0];
    if (!e.used) continue;
    for (int r = 0; r < va.rows; ++r)
      if (std::fabs(va.row_el[static_cast<std::size_t>(r)] - e.el) < 1e-9)
        row_of_[static_cast<std::size_t>(n)] = r;
  }
  steer_re_.assign(static_cast<std::size_t>(rows_) * bins_, 0.0f);
  steer_im_.assign(static_cast<std::size_t>(rows_) * bins_, 0.0f);
  for (int r = 0; r < rows_; ++r) {
    const double e = va.row_el[static_cast<std::size_t>(r)] - va.row_el[0];
    for (int i = 0; i < bins_; ++i) {
      const double w = 2.0 * (i - bins_ / 2) / bins_;
      const double ph = -kPi * e * w;
      steer_re_[static_cast<std::size_t>(r) * bins_ + i] = static_cast<float>(std::cos(ph));
      steer_im_[static_cast<std::size_t>(r) * bins_ + i] = static_cast<float>(std::sin(ph));
    }
  }
  return Status::ok();
}

float ElevationEstimator::estimate_sin(const cfloat* z, float u) const noexcept {
  double br[kGeometryMaxElements] = {}, bi[kGeometryMaxElements] = {};
  for (int n = 0; n < count_; ++n) {
    const int r = row_of_[static_cast<std::size_t>(n)];
    if (r < 0) continue;
    const double ph = -kPi * az_[static_cast<std::size_t>(n)] * u;
    const double c = std::cos(ph), s = std::sin(ph);
    const double zr = z[n].real(), zi = z[n].imag();
    br[r] += zr * c - zi * s;
    bi[r] += zr * s + zi * c;
  }
  auto power = [&](int i) {
    double re = 0.0, im = 0.0;
    for (int r = 0; r < rows_; ++r) {
      const double sr = steer_re_[static_cast<std::size_t>(r) * bins_ + i];
      const double si = steer_im_[static_cast<std::size_t>(r) * bins_ + i];
      re += br[r] * sr - bi[r] * si;
      im += br[r] * si + bi[r] * sr;
    }
    return re * re + im * im;
  };
  int best = 0;
  double best_p = -1.0;
  for (int i = 0; i < bins_; ++i) {
    const double p = power(i);
    if (p > best_p) {
      best_p = p;
      best = i;
    }
  }
  const double a = power((best + bins_ - 1) % bins_), c = power((best + 1) % bins_);
  const double den = a - 2.0 * best_p + c;
  const double delta = den < 0.0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
  double w = 2.0 * (best - bins_ / 2 + delta) / bins_;
  return static_cast<float>(std::clamp(w, -1.0, 1.0));
}

double ElevationEstimator::beam(const cfloat* z, double u, double w) const noexcept {
  double re = 0.0, im = 0.0;
  for (int n = 0; n < count_; ++n) {
    if (row_of_[static_cast<std::size_t>(n)] < 0) continue;
    const double ph =
        -kPi * (az_[static_cast<std::size_t>(n)] * u + el_[static_cast<std::size_t>(n)] * w);
    const double c = std::cos(ph), s = std::sin(ph);
    const double zr = z[n].real(), zi = z[n].imag();
    re += zr * c - zi * s;
    im += zr * s + zi * c;
  }
  return re * re + im * im;
}

void ElevationEstimator::refine(const cfloat* z, float* u, float* w) const noexcept {
  double cu = *u, cw = *w;
  const double hu = 0.01, hw = 0.02;
  for (int it = 0; it < 3; ++it) {
    const double b = beam(z, cu, cw);
    double a = beam(z, cu - hu, cw), c = beam(z, cu + hu, cw);
    double den = a - 2.0 * b + c;
    if (den < 0.0) cu += hu * std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
    const double b2 = beam(z, cu, cw);
    a = beam(z, cu, cw - hw);
    c = beam(z, cu, cw + hw);
    den = a - 2.0 * b2 + c;
    if (den < 0.0) cw += hw * std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
  }
  *u = static_cast<float>(std::clamp(cu, -1.0, 1.0));
  *w = static_cast<float>(std::clamp(cw, -1.0, 1.0));
}

}  // namespace fmcwtrack
