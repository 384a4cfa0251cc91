// Eigen (kissfft) backend of BatchFft. kissfft transforms contiguous arrays, so each transform
// is gathered into a scratch row, transformed out of place and scattered. The plan for the
// length is built at configure time (a warm-up transform), so execute() does not allocate.
#include "fmcwtrack/detect/fft.hpp"

#include <unsupported/Eigen/FFT>
#include <vector>

namespace fmcwtrack {

struct BatchFft::Impl {
  FftBatch batch;
  cfloat* in = nullptr;
  cfloat* out = nullptr;
  Eigen::FFT<float> fft;
  std::vector<cfloat> src;
  std::vector<cfloat> dst;
};

BatchFft::BatchFft() = default;
BatchFft::~BatchFft() = default;

const char* BatchFft::backend_name() noexcept { return "eigen"; }

Status BatchFft::configure(const FftBatch& b, cfloat* in, cfloat* out) {
  impl_.reset();
  if (b.length < 1 || b.count0 < 1 || b.count1 < 1)
    return Status::invalid("fft", "FFT length and batch counts must be positive");
  auto impl = std::make_unique<Impl>();
  impl->batch = b;
  impl->in = in;
  impl->out = out;
  const auto n = static_cast<std::size_t>(b.length);
  impl->src.assign(n, cfloat(0.0f, 0.0f));
  impl->dst.assign(n, cfloat(0.0f, 0.0f));
  impl->fft.fwd(impl->dst.data(), impl->src.data(), static_cast<Eigen::Index>(n));  // plan now
  impl_ = std::move(impl);
  return Status::ok();
}

void BatchFft::execute() noexcept {
  if (impl_ != nullptr) execute(impl_->in, impl_->out);
}

void BatchFft::execute(const cfloat* in_base, cfloat* out_base) noexcept {
  if (impl_ == nullptr) return;
  Impl& p = *impl_;
  const FftBatch& b = p.batch;
  cfloat* src = p.src.data();
  cfloat* dst = p.dst.data();
  for (int a = 0; a < b.count0; ++a) {
    for (int c = 0; c < b.count1; ++c) {
      const cfloat* in = in_base + a * b.in_dist0 + c * b.in_dist1;
      cfloat* out = out_base + a * b.out_dist0 + c * b.out_dist1;
      for (int j = 0; j < b.length; ++j) src[j] = in[j * b.in_stride];
      p.fft.fwd(dst, src, static_cast<Eigen::Index>(b.length));
      for (int j = 0; j < b.length; ++j) out[j * b.out_stride] = dst[j];
    }
  }
}

}  // namespace fmcwtrack
