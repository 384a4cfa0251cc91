#include "fmcwtrack/config/radar_config.hpp"

#include <cmath>

namespace fmcwtrack {

namespace {
bool positive(double v) { return std::isfinite(v) && v > 0.0; }
}  // namespace

Status RadarConfig::validate() const {
  if (!positive(start_freq_hz)) return Status::invalid("start_freq_hz", "must be positive");
  if (!positive(slope_hz_per_s)) return Status::invalid("slope_hz_per_s", "must be positive");
  if (!(std::isfinite(idle_time_s) && idle_time_s >= 0.0))
    return Status::invalid("idle_time_s", "must be >= 0");
  if (!(std::isfinite(adc_start_time_s) && adc_start_time_s >= 0.0))
    return Status::invalid("adc_start_time_s", "must be >= 0");
  if (!positive(ramp_end_time_s)) return Status::invalid("ramp_end_time_s", "must be positive");
  if (samples_per_chirp < 2 || samples_per_chirp > 8192)
    return Status::invalid("samples_per_chirp", "must be in [2, 8192]");
  if (!positive(sample_rate_hz)) return Status::invalid("sample_rate_hz", "must be positive");
  if (loops_per_frame < 1 || loops_per_frame > 4096)
    return Status::invalid("loops_per_frame", "must be in [1, 4096]");
  if (num_tx < 1 || num_tx > kMaxTx) return Status::invalid("num_tx", "must be in [1, 4]");
  for (int t = 0; t < num_tx; ++t) {
    if (tx_order[static_cast<std::size_t>(t)] < 0 ||
        tx_order[static_cast<std::size_t>(t)] >= kMaxTx)
      return Status::invalid("tx_order", "TX index must be in [0, 3]");
  }
  if (num_rx < 1 || num_rx > kMaxRx) return Status::invalid("num_rx", "must be in [1, 4]");
  for (int r = 0; r < num_rx; ++r) {
    const int c = rx_channels[static_cast<std::size_t>(r)];
    if (c < 0 || c >= kMaxRx) return Status::invalid("rx_channels", "RX index must be in [0, 3]");
    for (int q = 0; q < r; ++q)
      if (rx_channels[static_cast<std::size_t>(q)] == c)
        return Status::invalid("rx_channels", "an RX appears twice");
  }
  FMCWTRACK_RETURN_IF_ERROR(validate_geometry(antenna));
  if (!std::isfinite(calibration.range_bias_m) || std::fabs(calibration.range_bias_m) > 100.0)
    return Status::invalid("range_bias_m", "must be finite, within +-100 m");
  if (calibration.num_tx < 0 || calibration.num_tx > kMaxTx)
    return Status::invalid("calibration", "needs 0 to 4 TX rows of gains");
  for (int i = 0; i < calibration.num_tx * kMaxRx; ++i) {
    const auto g = calibration.gain[static_cast<std::size_t>(i)];
    if (!std::isfinite(g.real()) || !std::isfinite(g.imag()))
      return Status::invalid("calibration", "gains must be finite");
  }
  if (!positive(frame_period_s)) return Status::invalid("frame_period_s", "must be positive");
  if (azimuth_sign != 1 && azimuth_sign != -1)
    return Status::invalid("azimuth_sign", "must be +1 or -1");
  // The samples must fit inside the ramp, after the ADC start.
  if (adc_start_time_s + samples_per_chirp / sample_rate_hz > ramp_end_time_s * (1.0 + 1e-9))
    return Status::invalid("ramp_end_time_s",
                           "ADC start + samples / sample rate exceeds the ramp end time");
  return Status::ok();
}

}  // namespace fmcwtrack
