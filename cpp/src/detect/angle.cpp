#include "fmcwtrack/detect/angle.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

Status parse_angle_method(const char* name, AngleMethod* out) {
  if (std::strcmp(name, "fft") == 0) {
    *out = AngleMethod::kFft;
  } else if (std::strcmp(name, "capon") == 0) {
    *out = AngleMethod::kCapon;
  } else {
    return Status::invalid("angle_method", "must be fft or capon");
  }
  return Status::ok();
}

const char* angle_method_name(AngleMethod m) { return m == AngleMethod::kFft ? "fft" : "capon"; }

Status AngleEstimator::configure(int elements, const AngleParams& p) {
  double pos[kMaxElements];
  for (int n = 0; n < kMaxElements; ++n) pos[n] = static_cast<double>(n);
  return configure(elements, pos, p);
}

Status AngleEstimator::configure(int elements, const double* positions, const AngleParams& p) {
  if (elements < 1 || elements > kMaxElements)
    return Status::invalid("elements", "the virtual array needs 1 to 16 elements");
  if (p.angle_bins < elements || p.angle_bins % 2 != 0 || p.angle_bins > 4096)
    return Status::invalid("angle_bins", "must be even, >= the virtual elements and <= 4096");
  if (!(p.fov_deg > 0.0 && p.fov_deg <= 90.0))
    return Status::invalid("fov_deg", "must be in (0, 90]");
  if (p.max_angles_per_cell < 1 || p.max_angles_per_cell > 16)
    return Status::invalid("max_angles_per_cell", "must be in [1, 16]");
  if (!(p.multi_peak_db >= 0.0) || !std::isfinite(p.multi_peak_db))
    return Status::invalid("multi_peak_db", "must be >= 0");
  if (!(p.capon_loading >= 0.0) || !std::isfinite(p.capon_loading))
    return Status::invalid("capon_loading", "must be >= 0");
  // One element (a single-antenna capture) has no angle to measure: the estimators then report
  // one peak per cell at boresight with bin kNoAngleBin (see angle.hpp); Capon's "subarray" is
  // the element itself.
  int ms = p.capon_subarray == 0 ? std::max(2, elements - 2) : p.capon_subarray;
  if (elements == 1) {
    if (p.capon_subarray > 1)
      return Status::invalid("capon_subarray", "must be 0 (auto) or 1 for a single element");
    ms = 1;
  } else if (ms < 2 || ms > elements) {
    return Status::invalid("capon_subarray", "must be 0 (auto) or in [2, elements]");
  }
  if (p.angle_method == AngleMethod::kCapon) {
    for (int n = 1; n < elements; ++n)
      if (std::fabs(positions[n] - positions[n - 1] - 1.0) > 1e-9)
        return Status::invalid("angle_method",
                               "capon needs a uniform azimuth row (consecutive lambda/2 "
                               "positions); use fft for this antenna geometry");
  }
  V_ = elements;
  Ms_ = ms;
  params_ = p;
  sin_limit_ = static_cast<float>(std::sin(p.fov_deg * kPi / 180.0)) + 1e-6f;
  multi_floor_ = static_cast<float>(std::pow(10.0, -p.multi_peak_db / 10.0));
  const int P = p.angle_bins;
  steer_re_.assign(static_cast<std::size_t>(P) * V_, 0.0f);
  steer_im_.assign(static_cast<std::size_t>(P) * V_, 0.0f);
  beam_re_.assign(static_cast<std::size_t>(P), 0.0f);
  beam_im_.assign(static_cast<std::size_t>(P), 0.0f);
  steer_sub_.assign(static_cast<std::size_t>(P) * Ms_, cdouble());
  for (int i = 0; i < P; ++i) {
    const double s = 2.0 * (i - P / 2) / P;
    for (int n = 0; n < V_; ++n) {
      const double ph = kPi * positions[n] * s;
      // conj(a_i[n]) = exp(-j*pi*n*s_i), element-major
      steer_re_[static_cast<std::size_t>(n) * P + i] = static_cast<float>(std::cos(ph));
      steer_im_[static_cast<std::size_t>(n) * P + i] = static_cast<float>(-std::sin(ph));
      if (n < Ms_) steer_sub_[static_cast<std::size_t>(i) * Ms_ + n] = std::polar(1.0, ph);
    }
  }
  spec_.assign(static_cast<std::size_t>(P), 0.0f);
  return Status::ok();
}

float AngleEstimator::grid_sin(int i) const noexcept {
  const int P = params_.angle_bins;
  return static_cast<float>(2.0 * (i - P / 2) / P);
}

void AngleEstimator::fft_spectrum(const cfloat* y, float* db) noexcept {
  fft_power(y, db);
  const int P = params_.angle_bins;
  for (int i = 0; i < P; ++i) db[i] = db[i] > 1e-30f ? 10.0f * std::log10(db[i]) : -300.0f;
}

void AngleEstimator::fft_power(const cfloat* y, float* lin) noexcept {
  // Beam i accumulates over the elements n in order, exactly as a per-beam dot product would;
  // the steering table is stored element-major ([n][i], real and imaginary planes) so that the
  // loop over beams is contiguous and vectorises.
  const auto P = static_cast<std::size_t>(params_.angle_bins);
  float* re = beam_re_.data();
  float* im = beam_im_.data();
  for (std::size_t i = 0; i < P; ++i) re[i] = im[i] = 0.0f;
  for (int n = 0; n < V_; ++n) {
    const float* ar = steer_re_.data() + static_cast<std::size_t>(n) * P;
    const float* ai = steer_im_.data() + static_cast<std::size_t>(n) * P;
    const float yr = y[n].real(), yi = y[n].imag();
    for (std::size_t i = 0; i < P; ++i) {
      re[i] += ar[i] * yr - ai[i] * yi;
      im[i] += ar[i] * yi + ai[i] * yr;
    }
  }
  for (std::size_t i = 0; i < P; ++i) lin[i] = re[i] * re[i] + im[i] * im[i];
}

static float lin_db(float p) noexcept { return p > 1e-30f ? 10.0f * std::log10(p) : -300.0f; }

int AngleEstimator::find_peaks(const float* lin, AnglePeak* out, int max_out) noexcept {
  const int P = params_.angle_bins;
  float best = 0.0f;
  for (int i = 0; i < P; ++i) best = std::max(best, lin[i]);
  if (!(best > 0.0f)) return 0;
  const float floor_lin = best * multi_floor_;
  const float best_db = lin_db(best);
  // Local maxima (ties toward the lower bin) above the floor; the strongest 16, sorted.
  AnglePeak cand[16];
  int ncand = 0;
  for (int i = 0; i < P; ++i) {
    const float b = lin[i];
    if (b < floor_lin) continue;
    const float a = lin[(i + P - 1) % P], c = lin[(i + 1) % P];
    if (!(b > a && b >= c)) continue;
    const float la = lin_db(a), lb = lin_db(b), lc = lin_db(c);
    const float den = la - 2.0f * lb + lc;
    float delta = den < 0.0f ? 0.5f * (la - lc) / den : 0.0f;
    delta = std::clamp(delta, -0.5f, 0.5f);
    float sn = 2.0f * (static_cast<float>(i - P / 2) + delta) / static_cast<float>(P);
    if (sn >= 1.0f) sn -= 2.0f;
    if (sn < -1.0f) sn += 2.0f;
    AnglePeak pk;
    pk.sin_az = sn;
    pk.rel_db = lb - best_db;
    pk.bin = i;
    if (ncand == 16 && cand[15].rel_db >= pk.rel_db) continue;
    int pos = ncand < 16 ? ncand++ : 15;
    while (pos > 0 && cand[pos - 1].rel_db < pk.rel_db) {
      cand[pos] = cand[pos - 1];
      --pos;
    }
    cand[pos] = pk;
  }
  int count = 0;
  for (int j = 0; j < ncand && count < max_out && count < params_.max_angles_per_cell; ++j) {
    if (std::fabs(cand[j].sin_az) > sin_limit_) continue;
    out[count++] = cand[j];
  }
  return count;
}

int AngleEstimator::single_element_peak(AnglePeak* out, int max_out) noexcept {
  if (max_out < 1) return 0;
  out[0] = AnglePeak{};  // sin_az 0, rel_db 0
  out[0].bin = kNoAngleBin;
  return 1;
}

int AngleEstimator::estimate_fft(const cfloat* y, AnglePeak* out, int max_out) noexcept {
  if (V_ == 1) return single_element_peak(out, max_out);
  fft_power(y, spec_.data());
  return find_peaks(spec_.data(), out, max_out);
}

namespace {
// Plain complex double arithmetic (std::complex's operators check for NaN/Inf and call
// __muldc3/__divdc3, which dominates tiny matrix work).
struct Cx {
  double re = 0.0, im = 0.0;
};
inline Cx mul(Cx a, Cx b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
inline Cx mul_conj(Cx a, Cx b) { return {a.re * b.re + a.im * b.im, a.im * b.re - a.re * b.im}; }
}  // namespace

bool AngleEstimator::prepare_capon(const cfloat* R) noexcept {
  const int M = Ms_, Q = V_ - Ms_ + 1;
  Cx A[kMaxElements][kMaxElements];
  // Spatial smoothing over the Q subarrays, then forward-backward averaging.
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j) {
      Cx acc;
      for (int q = 0; q < Q; ++q) {
        const cfloat v = R[(q + i) * V_ + (q + j)];
        acc.re += v.real();
        acc.im += v.imag();
      }
      A[i][j] = {acc.re / Q, acc.im / Q};
    }
  if (params_.capon_forward_backward) {
    Cx B[kMaxElements][kMaxElements];
    for (int i = 0; i < M; ++i)
      for (int j = 0; j < M; ++j) {
        const Cx& f = A[i][j];
        const Cx& b = A[M - 1 - i][M - 1 - j];
        B[i][j] = {0.5 * (f.re + b.re), 0.5 * (f.im - b.im)};
      }
    std::memcpy(A, B, sizeof A);
  }
  double tr = 0.0;
  for (int i = 0; i < M; ++i) tr += A[i][i].re;
  if (!(tr > 0.0) || !std::isfinite(tr)) return false;
  const double load = (params_.capon_loading + 1e-12) * tr / M;
  for (int i = 0; i < M; ++i) A[i][i].re += load;
  // Cholesky A = L L^H (real positive diagonal), then L^-1, then R^-1 = L^-H L^-1.
  Cx Lm[kMaxElements][kMaxElements] = {};
  for (int j = 0; j < M; ++j) {
    double d = A[j][j].re;
    for (int k = 0; k < j; ++k) d -= Lm[j][k].re * Lm[j][k].re + Lm[j][k].im * Lm[j][k].im;
    if (!(d > 0.0)) return false;
    const double ljj = std::sqrt(d);
    Lm[j][j] = {ljj, 0.0};
    for (int i = j + 1; i < M; ++i) {
      Cx sum = A[i][j];
      for (int k = 0; k < j; ++k) {
        const Cx t = mul_conj(Lm[i][k], Lm[j][k]);
        sum.re -= t.re;
        sum.im -= t.im;
      }
      Lm[i][j] = {sum.re / ljj, sum.im / ljj};
    }
  }
  Cx Li[kMaxElements][kMaxElements] = {};
  for (int j = 0; j < M; ++j) {
    Li[j][j] = {1.0 / Lm[j][j].re, 0.0};
    for (int i = j + 1; i < M; ++i) {
      Cx sum;
      for (int k = j; k < i; ++k) {
        const Cx t = mul(Lm[i][k], Li[k][j]);
        sum.re += t.re;
        sum.im += t.im;
      }
      Li[i][j] = {-sum.re / Lm[i][i].re, -sum.im / Lm[i][i].re};
    }
  }
  // For a ULA, a^H R^-1 a = c_0 + 2 Re sum_{m>0} c_m exp(j pi s m), with c_m the sum of the m-th
  // superdiagonal of R^-1: O(M) per angle instead of O(M^2).
  for (int m = 0; m < M; ++m) {
    Cx c;
    for (int a = 0; a + m < M; ++a) {
      const int b = a + m;
      for (int k = b; k < M; ++k) {  // (R^-1)_ab = sum_k conj(Li[k][a]) Li[k][b]
        const Cx t = mul_conj(Li[k][b], Li[k][a]);
        c.re += t.re;
        c.im += t.im;
      }
    }
    lag_re_[m] = c.re;
    lag_im_[m] = c.im;
  }
  return true;
}

double AngleEstimator::capon_at(double s) const noexcept {
  const int M = Ms_;
  const double c1 = std::cos(kPi * s), s1 = std::sin(kPi * s);
  double q = lag_re_[0], cr = 1.0, ci = 0.0;
  for (int m = 1; m < M; ++m) {
    const double nr = cr * c1 - ci * s1;
    ci = cr * s1 + ci * c1;
    cr = nr;
    q += 2.0 * (lag_re_[m] * cr - lag_im_[m] * ci);
  }
  return q > 0.0 ? 1.0 / q : 0.0;
}

bool AngleEstimator::capon_spectrum(const cfloat* R, float* db) noexcept {
  const bool ok = capon_power(R, db);
  const int P = params_.angle_bins;
  for (int i = 0; i < P; ++i) db[i] = lin_db(db[i]);
  return ok;
}

bool AngleEstimator::capon_power(const cfloat* R, float* lin) noexcept {
  const int P = params_.angle_bins, M = Ms_;
  if (!prepare_capon(R)) {
    for (int i = 0; i < P; ++i) lin[i] = 0.0f;
    return false;
  }
  for (int i = 0; i < P; ++i) {
    const cdouble* a = steer_sub_.data() + static_cast<std::size_t>(i) * M;
    double q = lag_re_[0];
    for (int m = 1; m < M; ++m) q += 2.0 * (lag_re_[m] * a[m].real() - lag_im_[m] * a[m].imag());
    lin[i] = q > 0.0 ? static_cast<float>(1.0 / q) : 0.0f;
  }
  return true;
}

int AngleEstimator::estimate_capon(const cfloat* R, AnglePeak* out, int max_out) noexcept {
  if (!capon_power(R, spec_.data())) return 0;
  if (V_ == 1) return single_element_peak(out, max_out);
  const int n = find_peaks(spec_.data(), out, max_out);
  // Capon peaks are sharp: refine each with a parabola on a grid a quarter bin wide.
  const double h = 0.5 / params_.angle_bins;
  for (int j = 0; j < n; ++j) {
    const double s0 = out[j].sin_az;
    const double a = 10.0 * std::log10(std::max(capon_at(s0 - h), 1e-300));
    const double b = 10.0 * std::log10(std::max(capon_at(s0), 1e-300));
    const double c = 10.0 * std::log10(std::max(capon_at(s0 + h), 1e-300));
    const double den = a - 2.0 * b + c;
    if (den < 0.0) {
      const double delta = std::clamp(0.5 * (a - c) / den, -1.0, 1.0);
      double s = s0 + delta * h;
      if (s >= 1.0) s -= 2.0;
      if (s < -1.0) s += 2.0;
      out[j].sin_az = static_cast<float>(s);
    }
  }
  return n;
}

}  // namespace fmcwtrack
