// Steps 1-4 of the chain: windowed range FFT per chirp and RX, optional static clutter removal,
// windowed Doppler FFT per range bin and virtual element, and non-coherent integration over
// the virtual elements into a range-Doppler power map.
//
// Input cube: (chirp, rx, sample) row-major complex<float>, chirp m = loop l * num_tx + slot t,
// as the DCA1000 reader gives it. Virtual element n = t * num_rx + r.
// Spectrum layout: [range bin k][element n][Doppler bin d], k < samples, d < loops, unshifted:
// Doppler bin d is the signed bin d for d < loops/2 and d - loops otherwise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/detect/aligned_buffer.hpp"
#include "fmcwtrack/detect/fft.hpp"
#include "fmcwtrack/detect/range_dc.hpp"
#include "fmcwtrack/detect/window.hpp"

namespace fmcwtrack {

struct RangeDopplerParams {
  WindowKind range_window = WindowKind::kHann;    // window over a chirp's samples (hann, ...)
  WindowKind doppler_window = WindowKind::kHann;  // window over the loops of a frame
  bool static_clutter_removal = false;  // subtract the mean over loops, per range bin & element
  RangeDcParams range_dc;               // DC / coupling removal on the near and far bins
};

// Sizes fixed at configure time.
struct RangeDopplerShape {
  int samples = 0;  // N: range bins
  int loops = 0;    // L: Doppler bins
  int num_tx = 0;
  int num_rx = 0;
  int elements = 0;  // V = num_tx * num_rx
  std::size_t cube_size() const {
    return static_cast<std::size_t>(samples) * static_cast<std::size_t>(loops) *
           static_cast<std::size_t>(elements);
  }
  std::size_t map_size() const {
    return static_cast<std::size_t>(samples) * static_cast<std::size_t>(loops);
  }
};

// 10*log10(p) for p >= 0 (p = 0 gives kFloorDb), to ~1e-6 dB; branch-free so it vectorises.
inline constexpr float kFloorDb = -300.0f;
void power_to_db(const float* power, std::size_t n, float* db) noexcept;

class RangeDoppler {
 public:
  Status configure(const RadarConfig& radar, const RangeDopplerParams& params);

  // Computes spectrum and power map from `cube` of `count` = cube_size() samples. Non-finite
  // samples are replaced by 0 before any FFT; their number is returned in *nonfinite.
  Status process(const cfloat* cube, std::size_t count, std::size_t* nonfinite) noexcept;

  const RangeDopplerShape& shape() const noexcept { return shape_; }
  const RangeDopplerParams& params() const noexcept { return params_; }
  const cfloat* spectrum() const noexcept { return spectrum_.data(); }  // [k][n][d]
  const float* power() const noexcept { return power_.data(); }         // [k][d], linear
  // [k][d] in dB, computed on first request after each process() (process() itself does not
  // need it), then valid until the next process().
  const float* power_db() noexcept;
  const float* range_window() const noexcept { return range_window_.data(); }
  const float* doppler_window() const noexcept { return doppler_window_.data(); }
  RangeDc& range_dc() noexcept { return dc_; }

  // Only the windowed copy and the two FFTs (the benchmark's "bare FFT" reference and the
  // first half of process()).
  Status transform(const cfloat* cube, std::size_t count, std::size_t* nonfinite) noexcept;

 private:
  RangeDopplerShape shape_;
  RangeDopplerParams params_;
  std::vector<float> range_window_;
  std::vector<float> doppler_window_;
  // Work buffers (64-byte aligned: the FFTW plans are made on them and reused on rows of them).
  // Default path: each loop's V rows are windowed into row_scratch_ (L1-resident) and
  // range-transformed from there into range_fft_out_ (loop, element, range bin; loops pitch_
  // apart), so the windowed cube is never written out whole. With clutter removal the windowed cube
  // is staged in spectrum_ first (the mean needs every loop). The Doppler FFT then writes the final
  // (range, element, Doppler) spectrum into spectrum_.
  AlignedVector<cfloat> spectrum_;
  AlignedVector<cfloat> range_fft_out_;
  AlignedVector<cfloat> row_scratch_;  // (element, sample) of one loop
  std::vector<cfloat> mean_;           // (element, sample): clutter mean over loops
  std::vector<float> power_;
  std::vector<float> power_db_;
  std::vector<float> range_window2_;  // range window, each value twice (re, im)
  bool db_ready_ = false;
  static constexpr std::size_t kLoopPad = 16;  // samples between loops of range_fft_out_
  std::size_t pitch_ = 0;                      // V * N + kLoopPad
  BatchFft range_fft_;                         // the V range FFTs of one loop, executed per loop
  BatchFft doppler_fft_;
  RangeDc dc_;
  bool configured_ = false;
};

// Signed Doppler bin of unshifted index d in [0, loops).
inline int signed_doppler_bin(int d, int loops) noexcept { return d < loops / 2 ? d : d - loops; }

}  // namespace fmcwtrack
