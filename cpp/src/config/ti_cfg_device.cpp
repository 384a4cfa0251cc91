#include "ti_cfg_device.hpp"

namespace fmcwtrack {
namespace ti_cfg_detail {

namespace {

Status err(const char* field, const char* message, int line) {
  return Status(StatusCode::kParseError, field, message, line);
}

const ProfileFacts* find_profile(const DeviceFacts& f, long id) {
  for (int i = 0; i < f.num_profiles; ++i) {
    if (f.profiles[static_cast<std::size_t>(i)].id == id)
      return &f.profiles[static_cast<std::size_t>(i)];
  }
  return nullptr;
}

// The last chirpCfg that defines chirp index `idx` (later commands override earlier ones).
const ChirpFacts* find_chirp(const DeviceFacts& f, long idx) {
  const ChirpFacts* found = nullptr;
  for (int i = 0; i < f.num_chirps; ++i) {
    const ChirpFacts& c = f.chirps[static_cast<std::size_t>(i)];
    if (c.start <= idx && idx <= c.end) found = &c;
  }
  return found;
}

Status check_band(const ProfileFacts& p) {
  const double end_ghz = p.start_ghz + p.slope_mhz_per_us * p.ramp_end_us * 1e-3;
  if (p.start_ghz >= 76.0 && p.start_ghz <= 81.0) {
    if (end_ghz > 81.0 + 1e-9)
      return err("profileCfg.freqSlopeConst",
                 "the chirp sweeps beyond 81 GHz, the top of the 76-81 GHz band of 77 GHz devices "
                 "(startFreq + freqSlopeConst x rampEndTime)",
                 p.line);
    return Status::ok();
  }
  if (p.start_ghz >= 60.0 && p.start_ghz <= 64.0) {
    if (end_ghz > 64.0 + 1e-9)
      return err("profileCfg.freqSlopeConst",
                 "the chirp sweeps beyond 64 GHz, the top of the 60-64 GHz band of 60 GHz devices "
                 "(startFreq + freqSlopeConst x rampEndTime)",
                 p.line);
    return Status::ok();
  }
  return err("profileCfg.startFreq",
             "must be within 76-81 GHz (77 GHz devices) or 60-64 GHz (60 GHz devices)", p.line);
}

}  // namespace

Status check_ti_cfg_device(const DeviceFacts& f) {
  if (f.adcbuf_format == 1)
    return err("adcbufCfg.adcOutputFmt",
               "real ADC output (1) is not supported: the DCA1000 data read here is complex (0)",
               f.adcbuf_line);
  if (f.adcbuf_format > 1)
    return err("adcbufCfg.adcOutputFmt", "must be 0 (complex)", f.adcbuf_line);
  if (f.adcbuf_interleave == 0)
    return err("adcbufCfg.ChanInterleave",
               "interleaved channels (0) are not supported: the DCA1000 layout read here is "
               "non-interleaved (1)",
               f.adcbuf_line);
  if (f.adcbuf_interleave > 1)
    return err("adcbufCfg.ChanInterleave", "must be 1 (non-interleaved)", f.adcbuf_line);

  for (int i = 0; i < f.num_profiles; ++i) {
    FMCWTRACK_RETURN_IF_ERROR(check_band(f.profiles[static_cast<std::size_t>(i)]));
  }
  for (int i = 0; i < f.num_chirps; ++i) {
    const ChirpFacts& c = f.chirps[static_cast<std::size_t>(i)];
    if (find_profile(f, c.profile_id) == nullptr)
      return err("chirpCfg.profileId", "refers to a profile no profileCfg defines", c.line);
  }

  // One frame: numLoops x the chirps chirpStartIdx..chirpEndIdx, each idleTime + rampEndTime.
  double loop_us = 0.0;
  for (long idx = f.frame_start; idx <= f.frame_end; ++idx) {
    const ChirpFacts* c = find_chirp(f, idx);
    if (c == nullptr) continue;  // the parser names a chirp index no chirpCfg defines
    const ProfileFacts* p = find_profile(f, c->profile_id);
    if (p != nullptr) loop_us += p->idle_us + p->ramp_end_us;
  }
  const double active_ms = loop_us * static_cast<double>(f.loops) * 1e-3;
  if (f.period_ms < active_ms * (1.0 - 1e-9))
    return err("frameCfg.framePeriodicity",
               "shorter than the frame's chirps (numLoops x chirps x (idleTime + rampEndTime))",
               f.frame_line);
  return Status::ok();
}

}  // namespace ti_cfg_detail
}  // namespace fmcwtrack
