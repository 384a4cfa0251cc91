// RadarConfig: the chirp and array parameters of one FMCW TDM-MIMO radar, and what follows
// from them. Defaults are the AWR1642-like radar of the paper (see README, "Radar configuration").
#pragma once

#include <array>
#include <cstdint>

#include "fmcwtrack/config/antenna_geometry.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

inline constexpr int kMaxTx = 4;
inline constexpr int kMaxRx = 4;

struct RadarConfig {
  double start_freq_hz = 77e9;                     // f0, chirp start frequency
  double slope_hz_per_s = 30e12;                   // S, 30 MHz/us
  double idle_time_s = 7e-6;                       // idle time before each chirp
  double adc_start_time_s = 6e-6;                  // ADC start after ramp start
  double ramp_end_time_s = 48e-6;                  // ramp duration
  int samples_per_chirp = 256;                     // N, complex ADC samples per chirp
  double sample_rate_hz = 6.25e6;                  // fs, complex ADC sample rate
  int loops_per_frame = 128;                       // chirp loops per frame (Doppler FFT length)
  int num_tx = 2;                                  // TX slots per loop (TDM)
  std::array<int, kMaxTx> tx_order{{0, 1, 0, 0}};  // physical TX of slot t, first num_tx used
  int num_rx = 4;                                  // receive channels
  double frame_period_s = 0.05;                    // frame period
  int azimuth_sign = 1;                            // +1, or -1 for boards whose array is mirrored
  bool iq_swap = false;  // DCA1000 sample order: Q before I (adcbufCfg SampleSwap = 1)
  std::array<int, kMaxRx> rx_channels{{0, 1, 2, 3}};  // physical RX of cube channel r
  // Antenna geometry of the board (none: the default 2-TX line, see antenna_geometry.hpp) and
  // the compRangeBiasAndRxChanPhase calibration.
  AntennaGeometry antenna;
  ChannelCalibration calibration;

  // Derived quantities.
  double wavelength_m() const { return kSpeedOfLight / start_freq_hz; }
  double chirp_period_s() const { return idle_time_s + ramp_end_time_s; }  // Tc
  double loop_period_s() const { return num_tx * chirp_period_s(); }       // TDM loop
  double range_resolution_m() const {
    return kSpeedOfLight * sample_rate_hz / (2.0 * slope_hz_per_s * samples_per_chirp);
  }
  // Complex sampling: the IF band is [0, fs), so the last bin is (N-1) * range resolution.
  double max_range_m() const { return range_resolution_m() * samples_per_chirp; }
  double velocity_resolution_m_per_s() const {
    return wavelength_m() / (2.0 * loops_per_frame * loop_period_s());
  }
  double max_velocity_m_per_s() const { return wavelength_m() / (4.0 * loop_period_s()); }
  int virtual_elements() const { return num_tx * num_rx; }
  int chirps_per_frame() const { return num_tx * loops_per_frame; }
  // Bytes of one frame of 16-bit complex DCA1000 data.
  std::int64_t frame_bytes() const {
    return static_cast<std::int64_t>(chirps_per_frame()) * num_rx * samples_per_chirp * 4;
  }

  // Checks every field; the returned status names the field at fault.
  Status validate() const;
};

}  // namespace fmcwtrack
