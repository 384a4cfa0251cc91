// DCA1000EVM raw capture layout for xWR16xx/xWR18xx (16-bit complex, 2 LVDS lanes).
//
// A frame is chirps in transmission order; within a chirp, each RX in turn; within an RX, the
// samples in groups of four int16 (little endian): [I(n), I(n+1), Q(n), Q(n+1)], or
// [Q(n), Q(n+1), I(n), I(n+1)] when `iq_swap` (adcbufCfg SampleSwap = 1). The decoded cube is
// laid out (chirp, rx, sample), row-major complex<float>.
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

struct CubeShape {
  int chirps = 0;
  int rx = 0;
  int samples = 0;
  std::size_t size() const {
    return static_cast<std::size_t>(chirps) * static_cast<std::size_t>(rx) *
           static_cast<std::size_t>(samples);
  }
};

inline CubeShape cube_shape(const RadarConfig& cfg) {
  return CubeShape{cfg.chirps_per_frame(), cfg.num_rx, cfg.samples_per_chirp};
}

// Decodes one frame: `raw` holds shape.size() * 2 int16 values; `cube` holds shape.size().
// The sample count per RX must be even (two samples per lane group).
Status decode_dca1000_frame(const std::int16_t* raw, std::size_t raw_count, CubeShape shape,
                            bool iq_swap, std::complex<float>* cube,
                            std::size_t cube_count) noexcept;

// The inverse of decode_dca1000_frame. Values are rounded to nearest and saturated to int16.
Status encode_dca1000_frame(const std::complex<float>* cube, std::size_t cube_count,
                            CubeShape shape, bool iq_swap, std::int16_t* raw,
                            std::size_t raw_count) noexcept;

}  // namespace fmcwtrack
