#include "fmcwtrack/detect/range_doppler.hpp"

#include <cmath>
#include <cstring>

namespace fmcwtrack {

void power_to_db(const float* power, std::size_t n, float* db) noexcept {
  // 10*log10(p) = (10/log2(10)) * (e + log2(m)), with p = m * 2^e, m in [sqrt(1/2), sqrt(2)),
  // and ln(m) = 2*atanh(y), y = (m-1)/(m+1), |y| < 0.172: four odd terms reach float precision.
  constexpr float kDbPerLn = 4.3429448190325175f;  // 10 / ln(10)
  constexpr float kLn2 = 0.69314718055994531f;
  for (std::size_t i = 0; i < n; ++i) {
    float p = power[i];
    p = p > 1e-30f ? p : 1e-30f;
    std::uint32_t bits;
    std::memcpy(&bits, &p, sizeof bits);
    // Exponent relative to sqrt(1/2): shift the mantissa by 0x3f3504f3 (sqrt(1/2)).
    const std::uint32_t off = bits - 0x3f3504f3u;
    const auto e = static_cast<float>(static_cast<std::int32_t>(off) >> 23);
    const std::uint32_t mbits = (off & 0x007fffffu) + 0x3f3504f3u;
    float m;
    std::memcpy(&m, &mbits, sizeof m);
    const float y = (m - 1.0f) / (m + 1.0f);
    const float y2 = y * y;
    const float ln_m = 2.0f * y * (1.0f + y2 * (1.0f / 3.0f + y2 * (0.2f + y2 * (1.0f / 7.0f))));
    const float v = kDbPerLn * (e * kLn2 + ln_m);
    db[i] = power[i] > 0.0f ? v : kFloorDb;
  }
}

Status RangeDoppler::configure(const RadarConfig& radar, const RangeDopplerParams& params) {
  configured_ = false;
  FMCWTRACK_RETURN_IF_ERROR(radar.validate());
  shape_.samples = radar.samples_per_chirp;
  shape_.loops = radar.loops_per_frame;
  shape_.num_tx = radar.num_tx;
  shape_.num_rx = radar.num_rx;
  shape_.elements = radar.num_tx * radar.num_rx;
  if (shape_.loops < 4) return Status::invalid("loops_per_frame", "needs at least 4 loops");
  if (shape_.samples < 4) return Status::invalid("samples_per_chirp", "needs at least 4 samples");
  params_ = params;
  const int N = shape_.samples, L = shape_.loops, V = shape_.elements;
  FMCWTRACK_RETURN_IF_ERROR(dc_.configure(N, L, V, params.range_dc));
  range_window_.assign(static_cast<std::size_t>(N), 0.0f);
  doppler_window_.assign(static_cast<std::size_t>(L), 0.0f);
  make_window(params.range_window, N, range_window_.data());
  range_window2_.assign(2 * static_cast<std::size_t>(N), 0.0f);
  for (int i = 0; i < N; ++i) range_window2_[2 * i] = range_window2_[2 * i + 1] = range_window_[i];
  make_window(params.doppler_window, L, doppler_window_.data());
  // Loops of range_fft_out_ are pitch_ apart, padded by 16 samples (128 bytes, alignment kept):
  // the Doppler FFT reads along loops, and an unpadded power-of-two stride (16 KiB here) puts
  // every read of a transform into the same L1 cache set (measured ~5 % on the whole transform).
  pitch_ = static_cast<std::size_t>(V) * static_cast<std::size_t>(N) + kLoopPad;
  range_fft_out_.assign(pitch_ * static_cast<std::size_t>(L), cfloat(0.0f, 0.0f));
  spectrum_.assign(shape_.cube_size(), cfloat(0.0f, 0.0f));
  row_scratch_.assign(static_cast<std::size_t>(V) * static_cast<std::size_t>(N),
                      cfloat(0.0f, 0.0f));
  mean_.assign(static_cast<std::size_t>(V) * static_cast<std::size_t>(N), cfloat(0.0f, 0.0f));
  power_.assign(shape_.map_size(), 0.0f);
  power_db_.assign(shape_.map_size(), kFloorDb);

  // Range FFT: the V contiguous sample rows of one loop, out of place into that loop's rows of
  // range_fft_out_ (loop, element, range bin); planned on row_scratch_ and executed per loop
  // (new-array execute) from the scratch or, with clutter removal, from the staged windowed
  // cube in spectrum_. Out of place, FFTW_ESTIMATE picks the direct SIMD codelets (n2fv/t3fv
  // for 256 points); the earlier in-place batch went through an indirect, transposing solver,
  // ~3x slower, with the same output bits. Windowing one loop at a time into an L1-resident
  // scratch also saves writing and re-reading the whole windowed cube.
  // Doppler FFT: reads along loops (stride pitch_) and writes the contiguous Doppler rows of
  // (k, n, d) into spectrum_. Writing the transpose from the range FFT instead is ~5x slower
  // (scattered stores).
  FftBatch range;
  range.length = N;
  range.count0 = V;
  range.in_dist0 = N;
  range.out_dist0 = N;
  FMCWTRACK_RETURN_IF_ERROR(
      range_fft_.configure(range, row_scratch_.data(), range_fft_out_.data()));
  FftBatch doppler;
  doppler.length = L;
  doppler.in_stride = static_cast<std::ptrdiff_t>(pitch_);
  doppler.out_stride = 1;
  doppler.count0 = V;
  doppler.in_dist0 = N;
  doppler.out_dist0 = L;
  doppler.count1 = N;
  doppler.in_dist1 = 1;
  doppler.out_dist1 = static_cast<std::ptrdiff_t>(V) * L;
  FMCWTRACK_RETURN_IF_ERROR(
      doppler_fft_.configure(doppler, range_fft_out_.data(), spectrum_.data()));
  configured_ = true;
  return Status::ok();
}

Status RangeDoppler::transform(const cfloat* cube, std::size_t count,
                               std::size_t* nonfinite) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "detector", "not configured");
  db_ready_ = false;
  if (cube == nullptr || count != shape_.cube_size())
    return Status::invalid("cube", "size does not match chirps x rx x samples of the config");
  const int N = shape_.samples, L = shape_.loops, V = shape_.elements;
  const float* wd = doppler_window_.data();
  const float* wr2 = range_window2_.data();
  const bool clutter = params_.static_clutter_removal;
  const std::size_t plane = static_cast<std::size_t>(V) * static_cast<std::size_t>(N);
  std::size_t bad = 0;
  // Windowed copy of one loop's V rows (range window, and the Doppler window unless the
  // clutter mean must be removed first) into dst. The finiteness test is an integer OR over
  // the exponent bits so the loop vectorises; a row holding NaN/Inf is redone sample by sample,
  // zeroing those samples.
  auto window_loop = [&](int l, float* dst_loop) noexcept {
    const float w_l = clutter ? 1.0f : wd[l];
    for (int n = 0; n < V; ++n) {
      const std::size_t off = static_cast<std::size_t>(n) * static_cast<std::size_t>(N);
      const float* src =
          reinterpret_cast<const float*>(cube + static_cast<std::size_t>(l) * plane + off);
      float* dst = dst_loop + 2 * off;
      std::uint32_t special = 0;
      for (int i = 0; i < 2 * N; ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, src + i, sizeof bits);
        special |= static_cast<std::uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
        dst[i] = src[i] * (wr2[i] * w_l);
      }
      if (special != 0) {
        for (int i = 0; i < N; ++i) {
          const bool ok = std::isfinite(src[2 * i]) && std::isfinite(src[2 * i + 1]);
          if (!ok) {
            ++bad;
            dst[2 * i] = 0.0f;
            dst[2 * i + 1] = 0.0f;
          }
        }
      }
    }
  };
  if (!clutter) {
    float* scratch = reinterpret_cast<float*>(row_scratch_.data());
    for (int l = 0; l < L; ++l) {
      window_loop(l, scratch);
      range_fft_.execute(row_scratch_.data(),
                         range_fft_out_.data() + static_cast<std::size_t>(l) * pitch_);
    }
    dc_.apply(range_fft_out_.data(), pitch_, wd);
  } else {
    for (int l = 0; l < L; ++l)
      window_loop(l,
                  reinterpret_cast<float*>(spectrum_.data() + static_cast<std::size_t>(l) * plane));
    // Mean over loops per (element, sample) commutes with the range FFT, so subtracting it here
    // equals subtracting the mean over chirps per range bin and element.
    std::fill(mean_.begin(), mean_.end(), cfloat(0.0f, 0.0f));
    for (int l = 0; l < L; ++l) {
      const cfloat* src = spectrum_.data() + static_cast<std::size_t>(l) * plane;
      for (std::size_t i = 0; i < plane; ++i) mean_[i] += src[i];
    }
    const float inv = 1.0f / static_cast<float>(L);
    for (auto& m : mean_) m *= inv;
    for (int l = 0; l < L; ++l) {
      cfloat* dst = spectrum_.data() + static_cast<std::size_t>(l) * plane;
      const float w = wd[l];
      for (std::size_t i = 0; i < plane; ++i) dst[i] = (dst[i] - mean_[i]) * w;
      range_fft_.execute(dst, range_fft_out_.data() + static_cast<std::size_t>(l) * pitch_);
    }
  }
  doppler_fft_.execute();
  if (nonfinite != nullptr) *nonfinite = bad;
  return Status::ok();
}

Status RangeDoppler::process(const cfloat* cube, std::size_t count,
                             std::size_t* nonfinite) noexcept {
  FMCWTRACK_RETURN_IF_ERROR(transform(cube, count, nonfinite));
  const int N = shape_.samples, L = shape_.loops, V = shape_.elements;
  // Non-coherent integration (the compiler vectorises the row loop with shuffles; a blocked
  // register-accumulating version measured no faster: this pass is bound by reading the 2 MiB
  // spectrum).
  for (int k = 0; k < N; ++k) {
    float* p = power_.data() + static_cast<std::size_t>(k) * L;
    const cfloat* base = spectrum_.data() + static_cast<std::size_t>(k) * V * L;
    for (int d = 0; d < L; ++d) p[d] = 0.0f;
    for (int n = 0; n < V; ++n) {
      const float* row = reinterpret_cast<const float*>(base + static_cast<std::size_t>(n) * L);
      for (int d = 0; d < L; ++d) p[d] += row[2 * d] * row[2 * d] + row[2 * d + 1] * row[2 * d + 1];
    }
  }
  db_ready_ = false;
  return Status::ok();
}

const float* RangeDoppler::power_db() noexcept {
  if (!db_ready_) {
    power_to_db(power_.data(), power_.size(), power_db_.data());
    db_ready_ = true;
  }
  return power_db_.data();
}

}  // namespace fmcwtrack
