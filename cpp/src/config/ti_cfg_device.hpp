// What a TI device can run: checks of a parsed .cfg beyond its syntax (private to the parser).
//
// parse_ti_cfg collects the facts below while it reads the file; check_ti_cfg_device then
// rejects combinations no xWR device runs, each naming the field and the line:
// - a chirpCfg whose profileId no profileCfg defines;
// - a frameCfg whose framePeriodicity is shorter than its chirps (numLoops x the chirps'
//   idleTime + rampEndTime);
// - a chirp that sweeps beyond the RF band: startFreq + freqSlopeConst x rampEndTime must stay
//   within 76-81 GHz for 77 GHz devices, 60-64 GHz for 60 GHz devices (the start frequency
//   picks the band);
// - adcbufCfg with real ADC output (adcOutputFmt 1) or interleaved channels (ChanInterleave 0):
//   the DCA1000 layout read here is complex and non-interleaved.
#pragma once

#include <array>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {
namespace ti_cfg_detail {

constexpr int kMaxProfiles = 4;
constexpr int kMaxChirps = 64;

struct ProfileFacts {
  long id = 0;
  double start_ghz = 0.0, idle_us = 0.0, ramp_end_us = 0.0, slope_mhz_per_us = 0.0;
  int line = 0;
};

struct ChirpFacts {
  long start = 0, end = 0, profile_id = 0;
  int line = 0;
};

struct DeviceFacts {
  std::array<ProfileFacts, kMaxProfiles> profiles{};
  int num_profiles = 0;
  std::array<ChirpFacts, kMaxChirps> chirps{};
  int num_chirps = 0;
  long frame_start = 0, frame_end = 0, loops = 0;
  double period_ms = 0.0;
  int frame_line = 0;
  long adcbuf_format = -1, adcbuf_interleave = -1;  // -1: not given
  int adcbuf_line = 0;
};

Status check_ti_cfg_device(const DeviceFacts& facts);

}  // namespace ti_cfg_detail
}  // namespace fmcwtrack
