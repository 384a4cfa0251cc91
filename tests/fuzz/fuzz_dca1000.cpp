// The DCA1000 codec fed arbitrary bytes and arbitrary shapes and buffer sizes. Input layout:
//   int32 chirps, int32 rx, int32 samples (any values, negative and huge included),
//   uint8 flags (bit 0: iq_swap), uint32 cube_count (the caller's claimed cube capacity,
//   clamped to what the harness can allocate), then the raw int16 samples (any length).
// Contract: never touches memory outside the raw/cube buffers it was given; OK only when both
// buffers really hold the frame; encode(decode(raw)) reproduces raw exactly.
#include <complex>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fmcwtrack/io/dca1000.hpp"
#include "fuzz_support.hpp"

namespace {

std::string header(std::int32_t chirps, std::int32_t rx, std::int32_t samples, std::uint8_t flags,
                   std::uint32_t cube_count) {
  std::string h(17, '\0');
  std::memcpy(&h[0], &chirps, 4);
  std::memcpy(&h[4], &rx, 4);
  std::memcpy(&h[8], &samples, 4);
  std::memcpy(&h[12], &flags, 1);
  std::memcpy(&h[13], &cube_count, 4);
  return h;
}

std::string ramp(std::size_t count) {
  std::string s(count * 2, '\0');
  for (std::size_t i = 0; i < count; ++i) {
    const auto v = static_cast<std::int16_t>(static_cast<int>(i * 977) - 16000);
    std::memcpy(&s[2 * i], &v, 2);
  }
  return s;
}

constexpr std::size_t kMaxCube = 1u << 12;  // harness allocation limit (complex samples)

}  // namespace

void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out) {
  out.add("2x2x4", header(2, 2, 4, 0, 16) + ramp(32));
  out.add("1x4x8-swap", header(1, 4, 8, 1, 32) + ramp(64));
  out.add("short-raw", header(2, 2, 4, 0, 16) + ramp(31));
  out.add("odd-samples", header(1, 1, 3, 0, 3) + ramp(6));
  out.add("huge-shape", header(1 << 30, 1 << 30, 1 << 30, 0, 64) + ramp(128));
  out.add("negative", header(-2, 2, 4, 0, 16) + ramp(32));
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fmcwtrack::fuzz::Reader in(data, size);
  fmcwtrack::CubeShape shape;
  shape.chirps = in.take<std::int32_t>();
  shape.rx = in.take<std::int32_t>();
  shape.samples = in.take<std::int32_t>();
  const bool iq_swap = (in.take<std::uint8_t>() & 1) != 0;
  std::size_t cube_count = in.take<std::uint32_t>();
  if (cube_count > kMaxCube) cube_count = kMaxCube;

  // Exact-size copies so that ASan sees any overrun.
  const std::size_t raw_count = in.rest_size() / 2;
  std::vector<std::int16_t> raw(raw_count);
  if (raw_count > 0) std::memcpy(raw.data(), in.rest(), raw_count * 2);
  std::vector<std::complex<float>> cube(cube_count);

  const fmcwtrack::Status st = fmcwtrack::decode_dca1000_frame(raw.data(), raw.size(), shape,
                                                               iq_swap, cube.data(), cube.size());
  if (!st.is_ok()) return 0;

  // OK means the true (unwrapped) frame size fits both buffers.
  const unsigned __int128 n =
      static_cast<unsigned __int128>(static_cast<std::uint32_t>(shape.chirps)) *
      static_cast<std::uint32_t>(shape.rx) * static_cast<std::uint32_t>(shape.samples);
  FUZZ_CHECK(shape.chirps > 0 && shape.rx > 0 && shape.samples > 0 && shape.samples % 2 == 0);
  FUZZ_CHECK(n <= cube.size());
  FUZZ_CHECK(2 * n <= raw.size());
  FUZZ_CHECK(n == shape.size());

  std::vector<std::int16_t> back(2 * shape.size());
  FUZZ_CHECK(fmcwtrack::encode_dca1000_frame(cube.data(), cube.size(), shape, iq_swap, back.data(),
                                             back.size())
                 .is_ok());
  FUZZ_CHECK(std::memcmp(back.data(), raw.data(), back.size() * 2) == 0);
  return 0;
}
