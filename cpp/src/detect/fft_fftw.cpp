// FFTW backend of BatchFft: one guru plan per batch, made with FFTW_ESTIMATE so that the plan
// (and hence every output bit) is the same on every run.
#include <fftw3.h>

#include <mutex>

#include "fmcwtrack/detect/fft.hpp"

namespace fmcwtrack {

namespace {
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

struct BatchFft::Impl {
  fftwf_plan plan = nullptr;
  ~Impl() {
    if (plan != nullptr) {
      std::lock_guard<std::mutex> lock(planner_mutex());
      fftwf_destroy_plan(plan);
    }
  }
};

BatchFft::BatchFft() = default;
BatchFft::~BatchFft() = default;

const char* BatchFft::backend_name() noexcept { return "fftw"; }

Status BatchFft::configure(const FftBatch& b, cfloat* in, cfloat* out) {
  impl_.reset();
  if (b.length < 1 || b.count0 < 1 || b.count1 < 1)
    return Status::invalid("fft", "FFT length and batch counts must be positive");
  fftwf_iodim dim;
  dim.n = b.length;
  dim.is = static_cast<int>(b.in_stride);
  dim.os = static_cast<int>(b.out_stride);
  fftwf_iodim loops[2];
  loops[0].n = b.count0;
  loops[0].is = static_cast<int>(b.in_dist0);
  loops[0].os = static_cast<int>(b.out_dist0);
  loops[1].n = b.count1;
  loops[1].is = static_cast<int>(b.in_dist1);
  loops[1].os = static_cast<int>(b.out_dist1);
  auto impl = std::make_unique<Impl>();
  {
    std::lock_guard<std::mutex> lock(planner_mutex());
    // FFTW_NO_BUFFERING (fftw3.h, beyond-guru flag): buffered solvers malloc their scratch
    // inside fftwf_execute, which would break the no-allocation rule of process(). Strided
    // layouts then use unbuffered algorithms; plan only falls back if none exists, and the
    // allocation-counting test would show it.
    impl->plan = fftwf_plan_guru_dft(1, &dim, 2, loops, reinterpret_cast<fftwf_complex*>(in),
                                     reinterpret_cast<fftwf_complex*>(out), FFTW_FORWARD,
                                     FFTW_ESTIMATE | FFTW_NO_BUFFERING);
    if (impl->plan == nullptr) {
      impl->plan =
          fftwf_plan_guru_dft(1, &dim, 2, loops, reinterpret_cast<fftwf_complex*>(in),
                              reinterpret_cast<fftwf_complex*>(out), FFTW_FORWARD, FFTW_ESTIMATE);
    }
  }
  if (impl->plan == nullptr) return Status::invalid("fft", "FFTW could not plan this layout");
  impl_ = std::move(impl);
  return Status::ok();
}

void BatchFft::execute() noexcept {
  if (impl_ != nullptr) fftwf_execute(impl_->plan);
}

void BatchFft::execute(const cfloat* in, cfloat* out) noexcept {
  // New-array execute: FFTW's out-of-place complex transforms preserve their input (the default
  // FFTW_PRESERVE_INPUT for c2c), so casting away const does not let it write there.
  if (impl_ != nullptr)
    fftwf_execute_dft(impl_->plan,
                      reinterpret_cast<fftwf_complex*>(const_cast<cfloat*>(in)),  // NOLINT
                      reinterpret_cast<fftwf_complex*>(out));
}

}  // namespace fmcwtrack
