// Step 8: azimuth from the virtual-array snapshot of one range-Doppler cell (already TDM phase
// compensated). The virtual elements n = t*num_rx + r form a uniform linear array at lambda/2,
// so element n of a plane wave from azimuth az carries exp(j*pi*n*sin(az)).
//
// Angle grid: `angle_bins` = P points uniform in sin(az): sin_i = 2*(i - P/2)/P, i < P (bin
// P/2 is boresight). The FFT beamformer's power at bin i is exactly the P-point zero-padded FFT
// of the snapshot (evaluated with precomputed steering vectors, which for 8 elements is cheaper
// than an FFT call). Peaks are refined by a parabola through the dB values of the three bins
// around the maximum.
// Capon/MVDR: P(s) = 1 / (a(s)^H R^-1 a(s)) with R the element covariance of the range bin
// (see capon_doppler_span).
// Equal-Doppler targets at one range are coherent, so R is spatially smoothed (subarrays of
// `capon_subarray` elements) and forward-backward averaged before diagonal loading.
// Multi-object beamforming: every local maximum within `multi_peak_db` of the strongest one
// (at most `max_angles_per_cell`) whose azimuth lies within +-fov_deg is reported.
// One element (elements == 1): no angle can be measured; both estimators report exactly one
// peak per cell, at sin_az = 0 with bin kNoAngleBin (Capon only if the covariance is valid).
#pragma once

#include <complex>
#include <vector>

#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/detect/fft.hpp"

namespace fmcwtrack {

enum class AngleMethod { kFft, kCapon };
Status parse_angle_method(const char* name, AngleMethod* out);  // "fft", "capon"
const char* angle_method_name(AngleMethod m);

inline constexpr int kMaxElements = 16;  // virtual elements (kMaxTx * kMaxRx)
// AnglePeak::bin (and Detection::angle_bin) of a cell whose azimuth was not measured: with a
// single virtual element there is no angle information, and the cell is reported at boresight
// (sin_az = 0, so x = 0 and y = range).
inline constexpr int kNoAngleBin = -1;

struct AngleParams {
  AngleMethod angle_method = AngleMethod::kFft;  // "fft" (beamforming) or "capon" (MVDR)
  int angle_bins = 64;          // zero-padded FFT length / angle grid size (even, >= elements)
  double fov_deg = 70.0;        // azimuth field of view, +- [deg]
  int max_angles_per_cell = 2;  // peaks reported per range-Doppler cell (>= 1)
  double multi_peak_db = 6.0;   // a further peak is reported if within this of the strongest [dB]
  double capon_loading = 0.01;  // diagonal loading, fraction of the mean element power
  int capon_subarray = 0;       // spatial smoothing subarray size; 0 = elements - 2 (min 2)
  bool capon_forward_backward = true;  // forward-backward averaging of the covariance
  // Capon snapshots: the Doppler bins within +-span of the detection (the chirps of the range
  // bin band-passed around the detection's velocity, so that targets at the same range but
  // other velocities do not show up as extra angles); 0 = all Doppler bins, i.e. every chirp
  // of the range bin (by Parseval). [bins]
  int capon_doppler_span = 4;
};

struct AnglePeak {
  float sin_az = 0.0f;  // interpolated sin(azimuth), array frame (before azimuth_sign)
  float rel_db = 0.0f;  // spectrum level relative to the strongest peak [dB, <= 0]
  int bin = 0;          // grid bin of the peak; kNoAngleBin with a single element
};

class AngleEstimator {
 public:
  Status configure(int elements, const AngleParams& params);
  // Elements at `positions` [half wavelengths along the azimuth axis, relative to the first]
  // instead of 0, 1, ..., elements - 1. Capon needs them consecutive (a lambda/2 ULA).
  Status configure(int elements, const double* positions, const AngleParams& params);

  // FFT beamforming of snapshot y[0..elements). Returns the number of peaks written (<= max).
  int estimate_fft(const cfloat* y, AnglePeak* out, int max_out) noexcept;
  // Capon from the elements x elements row-major Hermitian covariance R.
  int estimate_capon(const cfloat* R, AnglePeak* out, int max_out) noexcept;

  // Spectra on the grid, in dB (for plots and tests): power of the FFT beam, and Capon's
  // 1/(a^H R^-1 a). Return false if Capon's covariance is not positive definite.
  void fft_spectrum(const cfloat* y, float* db) noexcept;
  bool capon_spectrum(const cfloat* R, float* db) noexcept;

  int bins() const noexcept { return params_.angle_bins; }
  int elements() const noexcept { return V_; }
  int subarray() const noexcept { return Ms_; }
  float grid_sin(int i) const noexcept;
  const AngleParams& params() const noexcept { return params_; }

 private:
  using cdouble = std::complex<double>;
  int find_peaks(const float* lin, AnglePeak* out, int max_out) noexcept;
  static int single_element_peak(AnglePeak* out, int max_out) noexcept;
  void fft_power(const cfloat* y, float* lin) noexcept;
  bool capon_power(const cfloat* R, float* lin) noexcept;
  bool prepare_capon(const cfloat* R) noexcept;  // fills lag_re_/lag_im_
  double capon_at(double s) const noexcept;

  int V_ = 0, Ms_ = 0;
  AngleParams params_;
  float sin_limit_ = 1.0f;
  float multi_floor_ = 1.0f;     // 10^(-multi_peak_db / 10): further peaks' floor, linear
  std::vector<float> steer_re_;  // [n][i] Re conj(a_i[n]), n < V (element-major)
  std::vector<float> steer_im_;  // [n][i] Im conj(a_i[n])
  std::vector<float> beam_re_;   // [i] FFT-beam scratch
  std::vector<float> beam_im_;
  std::vector<cdouble> steer_sub_;    // [i][n] a_i[n], n < Ms
  std::vector<float> spec_;           // grid spectrum scratch
  double lag_re_[kMaxElements] = {};  // superdiagonal sums of R^-1 (see prepare_capon)
  double lag_im_[kMaxElements] = {};
};

}  // namespace fmcwtrack
