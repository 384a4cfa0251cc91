#include "fmcwtrack/detect/elevation.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

namespace {
constexpr double kRefineStepU = 0.01, kRefineStepW = 0.02;

// e <- e * exp(-j pi d) for a refinement step |d| <= 0.02 (|pi d| <= 0.063): Taylor series to
// the 9th order, below 1e-16 there, instead of a sincos per step.
void rotate(double* e, double d) noexcept {
  const double x = kPi * d, x2 = x * x;
  const double c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
  const double s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0))));
  const double r = e[0] * c + e[1] * s, i = e[1] * c - e[0] * s;  // (e0 + j e1)(c - j s)
  e[0] = r;
  e[1] = i;
}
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
  row1_el_ = va.row_el[1] - va.row_el[0];
  // The grid (steering table and beam scratch) only for more than two rows.
  const std::size_t grid = rows_ > 2 ? static_cast<std::size_t>(bins_) : 0;
  steer_re_.assign(static_cast<std::size_t>(rows_) * grid, 0.0);
  steer_im_.assign(static_cast<std::size_t>(rows_) * grid, 0.0);
  beam_re_.assign(grid, 0.0);
  beam_im_.assign(grid, 0.0);
  beam_p_.assign(grid, 0.0);
  for (int r = 0; r < rows_ && grid > 0; ++r) {
    const double e = va.row_el[static_cast<std::size_t>(r)] - va.row_el[0];
    for (int i = 0; i < bins_; ++i) {
      const double w = 2.0 * (i - bins_ / 2) / bins_;
      const double ph = -kPi * e * w;
      // Single-precision steering values, held as doubles for the double-precision beams.
      steer_re_[static_cast<std::size_t>(r) * bins_ + i] =
          static_cast<double>(static_cast<float>(std::cos(ph)));
      steer_im_[static_cast<std::size_t>(r) * bins_ + i] =
          static_cast<double>(static_cast<float>(std::sin(ph)));
    }
  }
  return Status::ok();
}

float ElevationEstimator::estimate_sin(const cfloat* z, float u) noexcept {
  double br[kGeometryMaxElements] = {}, bi[kGeometryMaxElements] = {};
  double pr[kGeometryMaxElements], pim[kGeometryMaxElements];
  // w = 0: exp(-j pi 0) = (1, -0) exactly.
  if (integer_) {
    const double ph = -kPi * static_cast<double>(u);
    integer_phasors(std::cos(ph), std::sin(ph), 1.0, -0.0, pr, pim);
  } else {
    phasors(u, 0.0, pr, pim);
  }
  for (int n = 0; n < count_; ++n) {
    const int r = row_of_[static_cast<std::size_t>(n)];
    if (r < 0) continue;
    const double c = pr[n], s = pim[n];
    const double zr = z[n].real(), zi = z[n].imag();
    br[r] += zr * c - zi * s;
    bi[r] += zr * s + zi * c;
  }
  if (rows_ == 2) return two_row_sin(br[0], bi[0], br[1], bi[1]);
  // The row beams' Bartlett power at every grid point (each point accumulates its rows in
  // order, as a per-point sum would; contiguous in the grid, so it vectorises).
  const auto B = static_cast<std::size_t>(bins_);
  double* __restrict pw = beam_p_.data();
  {
    double* __restrict re = beam_re_.data();
    double* __restrict im = beam_im_.data();
    for (std::size_t i = 0; i < B; ++i) re[i] = im[i] = 0.0;
    for (int r = 0; r < rows_; ++r) {
      const double* __restrict sr = steer_re_.data() + static_cast<std::size_t>(r) * B;
      const double* __restrict si = steer_im_.data() + static_cast<std::size_t>(r) * B;
      const double a = br[r], b = bi[r];
      for (std::size_t i = 0; i < B; ++i) {
        re[i] += a * sr[i] - b * si[i];
        im[i] += a * si[i] + b * sr[i];
      }
    }
    for (std::size_t i = 0; i < B; ++i) pw[i] = re[i] * re[i] + im[i] * im[i];
  }
  // First maximum (NaN never wins, as in a scan with p > best): the largest value by a
  // vectorisable pass, then its first index.
  double lane[4] = {-1.0, -1.0, -1.0, -1.0};
  std::size_t i0 = 0;
  for (; i0 + 4 <= B; i0 += 4)
    for (std::size_t j = 0; j < 4; ++j) lane[j] = pw[i0 + j] > lane[j] ? pw[i0 + j] : lane[j];
  for (; i0 < B; ++i0) lane[0] = pw[i0] > lane[0] ? pw[i0] : lane[0];
  double best_p = -1.0;
  for (const double v : lane) best_p = v > best_p ? v : best_p;
  int best = 0;
  for (int i = 0; i < bins_; ++i) {
    if (pw[i] == best_p) {
      best = i;
      break;
    }
  }
  const double a = pw[(best + bins_ - 1) % bins_], c = pw[(best + 1) % bins_];
  const double den = a - 2.0 * best_p + c;
  const double delta = den < 0.0 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
  double w = 2.0 * (best - bins_ / 2 + delta) / bins_;
  return static_cast<float>(std::clamp(w, -1.0, 1.0));
}

float ElevationEstimator::two_row_sin(double b0r, double b0i, double b1r,
                                      double b1i) const noexcept {
  // |b0 + b1 exp(-j pi e w)|^2 = |b0|^2 + |b1|^2 + 2 Re(conj(b0) b1 exp(-j pi e w)) is a
  // sinusoid in w whose maxima are pi e w = arg(conj(b0) b1) + 2 pi m: the one nearest
  // w = 0 (elevation aliases of a row spacing above half a wavelength are equally strong;
  // the broadside one is the physically likely), clamped into [-1, 1].
  const double cr = b0r * b1r + b0i * b1i, ci = b0r * b1i - b0i * b1r;
  const double phi = (cr == 0.0 && ci == 0.0) ? 0.0 : std::atan2(ci, cr);
  const double period = 2.0 / row1_el_;  // spacing of the maxima in w
  double w = phi / (kPi * row1_el_);
  w -= period * std::nearbyint(w / period);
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
  integer_phasors(std::cos(-kPi * u), std::sin(-kPi * u), std::cos(-kPi * w), std::sin(-kPi * w),
                  pr, pi);
}

void ElevationEstimator::integer_phasors(double eur, double eui, double ewr, double ewi, double* pr,
                                         double* pi) const noexcept {
  double ur[65], ui[65], wr[65], wi[65];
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
  // exp(-j pi u) and exp(-j pi w), recomputed only when their coordinate moves.
  double eu[2] = {std::cos(-kPi * cu), std::sin(-kPi * cu)};
  double ew[2] = {std::cos(-kPi * cw), std::sin(-kPi * cw)};
  auto fill = [&]() {
    if (integer_) {
      integer_phasors(eu[0], eu[1], ew[0], ew[1], pr, pim);
    } else {
      phasors(cu, cw, pr, pim);
    }
  };
  // The phasors are refilled only after a move; the steps stop once neither coordinate moves
  // by more than kRefineTol (sin-space, ~6e-4 deg), where a further step changes nothing the
  // float outputs hold.
  constexpr double kRefineTol = 1e-5;
  fill();
  for (int it = 0; it < 3; ++it) {
    double a = 0, b = 0, c = 0;
    double du = 0.0, dw = 0.0;
    three(qu_re_, qu_im_, &a, &b, &c);
    double den = a - 2.0 * b + c;
    if (den < 0.0) {
      du = kRefineStepU * std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
      cu += du;
      rotate(eu, du);
      fill();
    }
    three(qw_re_, qw_im_, &a, &b, &c);
    den = a - 2.0 * b + c;
    if (den < 0.0) {
      dw = kRefineStepW * std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
      cw += dw;
      rotate(ew, dw);
      fill();
    }
    if (std::fabs(du) <= kRefineTol && std::fabs(dw) <= kRefineTol) break;
  }
  *u = static_cast<float>(std::clamp(cu, -1.0, 1.0));
  *w = static_cast<float>(std::clamp(cw, -1.0, 1.0));
}

}  // namespace fmcwtrack
