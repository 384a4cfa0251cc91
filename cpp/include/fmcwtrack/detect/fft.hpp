// One small FFT interface over two backends: FFTW single precision (plans made once, at
// configure time) and Eigen's kissfft (no extra library). Only one is compiled, chosen by the
// CMake option FMCWTRACK_FFT (fftw | eigen).
#pragma once

#include <complex>
#include <cstddef>
#include <memory>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

using cfloat = std::complex<float>;

// A batch of forward, unscaled complex FFTs of length `length` (FFTW's guru layout): element j
// of transform (a, b) is read at in[a*in_dist0 + b*in_dist1 + j*in_stride] and written at
// out[a*out_dist0 + b*out_dist1 + j*out_stride], for a < count0 and b < count1.
struct FftBatch {
  int length = 1;
  std::ptrdiff_t in_stride = 1;
  std::ptrdiff_t out_stride = 1;
  int count0 = 1;
  std::ptrdiff_t in_dist0 = 0;
  std::ptrdiff_t out_dist0 = 0;
  int count1 = 1;
  std::ptrdiff_t in_dist1 = 0;
  std::ptrdiff_t out_dist1 = 0;
};

// A planned batch on fixed buffers. Plans are deterministic (FFTW_ESTIMATE: no timing-based
// choice), and planning is guarded by a mutex because FFTW's planner is not thread-safe.
class BatchFft {
 public:
  BatchFft();
  ~BatchFft();
  BatchFft(const BatchFft&) = delete;
  BatchFft& operator=(const BatchFft&) = delete;

  // Plans the batch on `in` and `out` (which may be equal only for in-place layouts with equal
  // strides). May allocate.
  Status configure(const FftBatch& batch, cfloat* in, cfloat* out);
  // Runs the planned batch on the configured buffers. No allocation.
  void execute() noexcept;
  // Runs the planned batch on other buffers with the same layout, and the same alignment as the
  // planned ones modulo kBufferAlignment (aligned_buffer.hpp); out-of-place plans only (`in` is
  // not modified). No allocation.
  void execute(const cfloat* in, cfloat* out) noexcept;
  bool configured() const noexcept { return impl_ != nullptr; }

  // "fftw" or "eigen".
  static const char* backend_name() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fmcwtrack
