#include "fmcwtrack/detect/elevation.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

namespace {
constexpr double kRefineStepU = 0.01, kRefineStepW = 0.02;
}  // namespace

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
  integer_ = true;
  max_a_ = max_e_ = 0;
  for (int n = 0; n < va.count; ++n) {
    if (row_of_[static_cast<std::size_t>(n)] < 0) continue;
    const double a = az_[static_cast<std::size_t>(n)], e = el_[static_cast<std::size_t>(n)];
    if (std::fabs(a - std::round(a)) > 1e-9 || std::fabs(e - std::round(e)) > 1e-9 || a > 64.0 ||
        e > 64.0)
      integer_ = false;
    ai_[static_cast<std::size_t>(n)] = static_cast<int>(std::lround(a));
    ei_[static_cast<std::size_t>(n)] = static_cast<int>(std::lround(e));
    max_a_ = std::max(max_a_, ai_[static_cast<std::size_t>(n)]);
    max_e_ = std::max(max_e_, ei_[static_cast<std::size_t>(n)]);
    qu_re_[static_cast<std::size_t>(n)] = std::cos(-kPi * a * kRefineStepU);
    qu_im_[static_cast<std::size_t>(n)] = std::sin(-kPi * a * kRefineStepU);
    qw_re_[static_cast<std::size_t>(n)] = std::cos(-kPi * e * kRefineStepW);
    qw_im_[static_cast<std::size_t>(n)] = std::sin(-kPi * e * kRefineStepW);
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
  double pr[kGeometryMaxElements], pim[kGeometryMaxElements];
  phasors(u, 0.0, pr, pim);
  for (int n = 0; n < count_; ++n) {
    const int r = row_of_[static_cast<std::size_t>(n)];
    if (r < 0) continue;
    const double c = pr[n], s = pim[n];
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

void ElevationEstimator::phasors(double u, double w, double* pr, double* pi) const noexcept {
  if (!integer_) {
    for (int n = 0; n < count_; ++n) {
      const double ph =
          -kPi * (az_[static_cast<std::size_t>(n)] * u + el_[static_cast<std::size_t>(n)] * w);
      pr[n] = std::cos(ph);
      pi[n] = std::sin(ph);
    }
    return;
  }
  double ur[65], ui[65], wr[65], wi[65];
  const double eur = std::cos(-kPi * u), eui = std::sin(-kPi * u);
  const double ewr = std::cos(-kPi * w), ewi = std::sin(-kPi * w);
  ur[0] = wr[0] = 1.0;
  ui[0] = wi[0] = 0.0;
  for (int k = 1; k <= max_a_; ++k) {
    ur[k] = ur[k - 1] * eur - ui[k - 1] * eui;
    ui[k] = ur[k - 1] * eui + ui[k - 1] * eur;
  }
  for (int k = 1; k <= max_e_; ++k) {
    wr[k] = wr[k - 1] * ewr - wi[k - 1] * ewi;
    wi[k] = wr[k - 1] * ewi + wi[k - 1] * ewr;
  }
  for (int n = 0; n < count_; ++n) {
    const int a = ai_[static_cast<std::size_t>(n)], e = ei_[static_cast<std::size_t>(n)];
    pr[n] = ur[a] * wr[e] - ui[a] * wi[e];
    pi[n] = ur[a] * wi[e] + ui[a] * wr[e];
  }
}

void ElevationEstimator::refine(const cfloat* z, float* u, float* w) const noexcept {
  double cu = *u, cw = *w;
  double pr[kGeometryMaxElements], pim[kGeometryMaxElements];
  // |sum z_n p_n q_n^s|^2 for s = -1, 0, +1 (q = the neighbour offset of one axis).
  auto three = [&](const std::array<double, kGeometryMaxElements>& qr,
                   const std::array<double, kGeometryMaxElements>& qi, double* m, double* c0,
                   double* p) {
    double r0 = 0, i0 = 0, rm = 0, im = 0, rp = 0, ip = 0;
    for (int n = 0; n < count_; ++n) {
      if (row_of_[static_cast<std::size_t>(n)] < 0) continue;
      const double zr = z[n].real(), zi = z[n].imag();
      const double xr = zr * pr[n] - zi * pim[n], xi = zr * pim[n] + zi * pr[n];
      const double a = qr[static_cast<std::size_t>(n)], b = qi[static_cast<std::size_t>(n)];
      r0 += xr;
      i0 += xi;
      rp += xr * a - xi * b;
      ip += xr * b + xi * a;
      rm += xr * a + xi * b;
      im += xi * a - xr * b;
    }
    *m = rm * rm + im * im;
    *c0 = r0 * r0 + i0 * i0;
    *p = rp * rp + ip * ip;
  };
  for (int it = 0; it < 3; ++it) {
    double a = 0, b = 0, c = 0;
    phasors(cu, cw, pr, pim);
    three(qu_re_, qu_im_, &a, &b, &c);
    double den = a - 2.0 * b + c;
    if (den < 0.0) cu += kRefineStepU * std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
    phasors(cu, cw, pr, pim);
    three(qw_re_, qw_im_, &a, &b, &c);
    den = a - 2.0 * b + c;
    if (den < 0.0) cw += kRefineStepW * std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
  }
  *u = static_cast<float>(std::clamp(cu, -1.0, 1.0));
  *w = static_cast<float>(std::clamp(cw, -1.0, 1.0));
}

}  // namespace fmcwtrack
