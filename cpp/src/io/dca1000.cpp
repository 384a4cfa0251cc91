#include "fmcwtrack/io/dca1000.hpp"

#include <cmath>
#include <limits>

namespace fmcwtrack {

namespace {

Status check_shape(CubeShape shape, std::size_t raw_count, std::size_t cube_count) {
  if (shape.chirps <= 0 || shape.rx <= 0 || shape.samples <= 0)
    return Status::invalid("shape", "chirps, rx and samples must be positive");
  if (shape.samples % 2 != 0)
    return Status::invalid("samples_per_chirp", "must be even for the 2-lane LVDS layout");
  // shape.size() and 2 * shape.size() must not wrap around (a wrapped size would pass the
  // buffer checks below with a shape that is not the frame).
  const std::size_t max_count = std::numeric_limits<std::size_t>::max() / 2;
  if (static_cast<std::size_t>(shape.chirps) >
      max_count / static_cast<std::size_t>(shape.rx) / static_cast<std::size_t>(shape.samples))
    return Status::invalid("shape", "chirps * rx * samples overflows the address space");
  if (raw_count < shape.size() * 2)
    return Status(StatusCode::kIoError, "raw", "raw buffer shorter than one frame");
  if (cube_count < shape.size())
    return Status(StatusCode::kIoError, "cube", "cube buffer smaller than the frame shape");
  return Status::ok();
}

std::int16_t saturate(float v) {
  if (!(v == v)) return 0;  // NaN
  const float r = std::nearbyint(v);
  if (r > 32767.0f) return 32767;
  if (r < -32768.0f) return -32768;
  return static_cast<std::int16_t>(r);
}

}  // namespace

Status decode_dca1000_frame(const std::int16_t* raw, std::size_t raw_count, CubeShape shape,
                            bool iq_swap, std::complex<float>* cube,
                            std::size_t cube_count) noexcept {
  FMCWTRACK_RETURN_IF_ERROR(check_shape(shape, raw_count, cube_count));
  const std::size_t n = shape.size();
  const int i_off = iq_swap ? 2 : 0;
  const int q_off = iq_swap ? 0 : 2;
  for (std::size_t k = 0; k < n; k += 2) {
    const std::int16_t* g = raw + 2 * k;
    cube[k] = std::complex<float>(g[i_off], g[q_off]);
    cube[k + 1] = std::complex<float>(g[i_off + 1], g[q_off + 1]);
  }
  return Status::ok();
}

Status encode_dca1000_frame(const std::complex<float>* cube, std::size_t cube_count,
                            CubeShape shape, bool iq_swap, std::int16_t* raw,
                            std::size_t raw_count) noexcept {
  FMCWTRACK_RETURN_IF_ERROR(check_shape(shape, raw_count, cube_count));
  const std::size_t n = shape.size();
  const int i_off = iq_swap ? 2 : 0;
  const int q_off = iq_swap ? 0 : 2;
  for (std::size_t k = 0; k < n; k += 2) {
    std::int16_t* g = raw + 2 * k;
    g[i_off] = saturate(cube[k].real());
    g[i_off + 1] = saturate(cube[k + 1].real());
    g[q_off] = saturate(cube[k].imag());
    g[q_off + 1] = saturate(cube[k + 1].imag());
  }
  return Status::ok();
}

}  // namespace fmcwtrack
