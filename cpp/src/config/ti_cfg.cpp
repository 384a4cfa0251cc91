#include "fmcwtrack/config/ti_cfg.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "ti_cfg_device.hpp"

namespace fmcwtrack {

namespace {

constexpr int kMaxTokens = 24;
constexpr int kMaxChirpCfg = 64;

struct Line {
  std::array<const char*, kMaxTokens> tok{};
  std::array<std::size_t, kMaxTokens> len{};
  int count = 0;
};

// Splits [begin, end) at whitespace; stops at '%' (comment).
void tokenize(const char* begin, const char* end, Line* line) {
  line->count = 0;
  const char* p = begin;
  while (p < end && line->count < kMaxTokens) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    if (p >= end || *p == '%') break;
    const char* start = p;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '%') ++p;
    line->tok[static_cast<std::size_t>(line->count)] = start;
    line->len[static_cast<std::size_t>(line->count)] = static_cast<std::size_t>(p - start);
    ++line->count;
  }
}

bool token_is(const Line& line, int i, const char* word) {
  const std::size_t n = std::strlen(word);
  return line.count > i && line.len[static_cast<std::size_t>(i)] == n &&
         std::strncmp(line.tok[static_cast<std::size_t>(i)], word, n) == 0;
}

// Parses token i as a finite number; false when missing or not numeric.
bool number(const Line& line, int i, double* out) {
  if (i >= line.count) return false;
  char buf[64];
  const std::size_t n = line.len[static_cast<std::size_t>(i)];
  if (n == 0 || n >= sizeof(buf)) return false;
  std::memcpy(buf, line.tok[static_cast<std::size_t>(i)], n);
  buf[n] = '\0';
  char* endp = nullptr;
  const double v = std::strtod(buf, &endp);
  if (endp != buf + n || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool integer(const Line& line, int i, long* out) {
  double v = 0.0;
  if (!number(line, i, &v) || v != std::floor(v) || std::fabs(v) > 2147483647.0) return false;
  *out = static_cast<long>(v);
  return true;
}

int popcount(long v) {
  int c = 0;
  for (; v != 0; v &= v - 1) ++c;
  return c;
}

struct ChirpCfg {
  long start = 0, end = 0, tx_mask = 0;
};

Status err(const char* field, const char* message, int line) {
  return Status(StatusCode::kParseError, field, message, line);
}

}  // namespace

Status parse_ti_cfg(const char* text, std::size_t length, RadarConfig* out) {
  RadarConfig cfg;
  bool have_channel = false, have_adc = false, have_profile = false, have_frame = false;
  int profile_line = 0, frame_line = 0, channel_line = 0;
  long rx_mask = 0, tx_mask = 0, frame_chirp_start = 0, frame_chirp_end = 0, frame_loops = 0;
  std::array<ChirpCfg, kMaxChirpCfg> chirps{};
  std::array<int, kMaxChirpCfg> chirp_lines{};
  int num_chirps = 0;
  ti_cfg_detail::DeviceFacts facts;  // for check_ti_cfg_device, after the syntax

  const char* p = text;
  const char* end = text + length;
  int line_no = 0;
  Line line;
  while (p < end) {
    const char* eol =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (eol == nullptr) eol = end;
    ++line_no;
    tokenize(p, eol, &line);
    p = eol < end ? eol + 1 : end;  // never form a pointer past one-past-the-end
    if (line.count == 0) continue;

    if (token_is(line, 0, "channelCfg")) {
      long cascade = 0;
      if (!integer(line, 1, &rx_mask))
        return err("channelCfg.rxChannelEn", "missing or not an integer", line_no);
      if (!integer(line, 2, &tx_mask))
        return err("channelCfg.txChannelEn", "missing or not an integer", line_no);
      if (!integer(line, 3, &cascade)) cascade = 0;
      if (rx_mask <= 0 || rx_mask > 15)
        return err("channelCfg.rxChannelEn", "must be a mask in [1, 15]", line_no);
      if (tx_mask <= 0 || tx_mask > 15)
        return err("channelCfg.txChannelEn", "must be a mask in [1, 15]", line_no);
      have_channel = true;
      channel_line = line_no;
    } else if (token_is(line, 0, "adcCfg")) {
      long bits = 0, fmt = 0;
      if (!integer(line, 1, &bits))
        return err("adcCfg.numADCBits", "missing or not an integer", line_no);
      if (!integer(line, 2, &fmt))
        return err("adcCfg.adcOutputFmt", "missing or not an integer", line_no);
      if (bits != 2)
        return err("adcCfg.numADCBits", "unsupported ADC width (only 2 = 16 bit)", line_no);
      if (fmt != 1 && fmt != 2)
        return err("adcCfg.adcOutputFmt", "unknown or unsupported format (1 or 2 = complex)",
                   line_no);
      have_adc = true;
    } else if (token_is(line, 0, "adcbufCfg")) {
      long swap = 0;
      if (!integer(line, 3, &swap))
        return err("adcbufCfg.sampleSwap", "missing or not an integer", line_no);
      if (swap != 0 && swap != 1) return err("adcbufCfg.sampleSwap", "must be 0 or 1", line_no);
      cfg.iq_swap = swap == 1;
      if (!integer(line, 2, &facts.adcbuf_format)) facts.adcbuf_format = -1;
      if (!integer(line, 4, &facts.adcbuf_interleave)) facts.adcbuf_interleave = -1;
      facts.adcbuf_line = line_no;
    } else if (token_is(line, 0, "profileCfg")) {
      double v[15];
      static const char* const kFields[15] = {"",
                                              "profileCfg.profileId",
                                              "profileCfg.startFreq",
                                              "profileCfg.idleTime",
                                              "profileCfg.adcStartTime",
                                              "profileCfg.rampEndTime",
                                              "profileCfg.txOutPower",
                                              "profileCfg.txPhaseShifter",
                                              "profileCfg.freqSlopeConst",
                                              "profileCfg.txStartTime",
                                              "profileCfg.numAdcSamples",
                                              "profileCfg.digOutSampleRate",
                                              "profileCfg.hpfCornerFreq1",
                                              "profileCfg.hpfCornerFreq2",
                                              "profileCfg.rxGain"};
      for (int i = 1; i <= 14; ++i) {
        if (!number(line, i, &v[i])) return err(kFields[i], "missing or not a number", line_no);
      }
      cfg.start_freq_hz = v[2] * 1e9;
      cfg.idle_time_s = v[3] * 1e-6;
      cfg.adc_start_time_s = v[4] * 1e-6;
      cfg.ramp_end_time_s = v[5] * 1e-6;
      cfg.slope_hz_per_s = v[8] * 1e12;
      cfg.sample_rate_hz = v[11] * 1e3;
      if (v[2] <= 0) return err(kFields[2], "must be positive", line_no);
      if (v[3] < 0) return err(kFields[3], "must be >= 0", line_no);
      if (v[4] < 0) return err(kFields[4], "must be >= 0", line_no);
      if (v[5] <= 0) return err(kFields[5], "must be positive", line_no);
      if (v[8] <= 0)
        return err(kFields[8], "must be positive (down-chirps are not supported)", line_no);
      if (v[10] < 2 || v[10] != std::floor(v[10]) || v[10] > 8192)
        return err(kFields[10], "must be an integer in [2, 8192]", line_no);
      cfg.samples_per_chirp = static_cast<int>(v[10]);  // only once in range: no UB on 1e300
      if (v[11] <= 0) return err(kFields[11], "must be positive", line_no);
      if (facts.num_profiles >= ti_cfg_detail::kMaxProfiles)
        return err("profileCfg", "too many profileCfg commands (at most 4)", line_no);
      if (v[1] != std::floor(v[1]) || std::fabs(v[1]) > 2147483647.0)
        return err(kFields[1], "must be an integer", line_no);
      facts.profiles[static_cast<std::size_t>(facts.num_profiles++)] = {
          static_cast<long>(v[1]), v[2], v[3], v[5], v[8], line_no};
      have_profile = true;
      profile_line = line_no;
    } else if (token_is(line, 0, "chirpCfg")) {
      if (num_chirps >= kMaxChirpCfg) return err("chirpCfg", "too many chirpCfg commands", line_no);
      ChirpCfg c;
      if (!integer(line, 1, &c.start))
        return err("chirpCfg.startIdx", "missing or not an integer", line_no);
      if (!integer(line, 2, &c.end))
        return err("chirpCfg.endIdx", "missing or not an integer", line_no);
      long profile_id = 0;
      if (!integer(line, 3, &profile_id))
        return err("chirpCfg.profileId", "missing or not an integer", line_no);
      if (!integer(line, 8, &c.tx_mask))
        return err("chirpCfg.txEnable", "missing or not an integer", line_no);
      if (c.start < 0 || c.end < c.start || c.end >= 512)
        return err("chirpCfg.endIdx", "need 0 <= startIdx <= endIdx < 512", line_no);
      if (c.tx_mask <= 0 || c.tx_mask > 15 || popcount(c.tx_mask) != 1)
        return err("chirpCfg.txEnable", "must enable exactly one TX (TDM)", line_no);
      facts.chirps[static_cast<std::size_t>(num_chirps)] = {c.start, c.end, profile_id, line_no};
      facts.num_chirps = num_chirps + 1;
      chirp_lines[static_cast<std::size_t>(num_chirps)] = line_no;
      chirps[static_cast<std::size_t>(num_chirps++)] = c;
    } else if (token_is(line, 0, "frameCfg")) {
      double period_ms = 0.0;
      if (!integer(line, 1, &frame_chirp_start))
        return err("frameCfg.chirpStartIdx", "missing or not an integer", line_no);
      if (!integer(line, 2, &frame_chirp_end))
        return err("frameCfg.chirpEndIdx", "missing or not an integer", line_no);
      if (!integer(line, 3, &frame_loops))
        return err("frameCfg.numLoops", "missing or not an integer", line_no);
      if (!number(line, 5, &period_ms))
        return err("frameCfg.framePeriodicity", "missing or not a number", line_no);
      if (frame_chirp_end < frame_chirp_start || frame_chirp_start < 0)
        return err("frameCfg.chirpEndIdx", "need 0 <= chirpStartIdx <= chirpEndIdx", line_no);
      if (frame_loops <= 0) return err("frameCfg.numLoops", "must be positive", line_no);
      if (period_ms <= 0) return err("frameCfg.framePeriodicity", "must be positive", line_no);
      cfg.loops_per_frame = static_cast<int>(frame_loops);
      cfg.frame_period_s = period_ms * 1e-3;
      have_frame = true;
      frame_line = line_no;
    }
  }

  if (!have_channel) return err("channelCfg", "mandatory command missing", 0);
  if (!have_adc) return err("adcCfg", "mandatory command missing", 0);
  if (!have_profile) return err("profileCfg", "mandatory command missing", 0);
  if (num_chirps == 0) return err("chirpCfg", "mandatory command missing", 0);
  if (!have_frame) return err("frameCfg", "mandatory command missing", 0);

  cfg.num_rx = popcount(rx_mask);
  // TX order: the chirps of one loop, chirpStartIdx..chirpEndIdx, in transmission order.
  // end - start cannot overflow (0 <= start <= end), but + 1 could where long is 32 bits.
  if (frame_chirp_end - frame_chirp_start >= kMaxTx)
    return err("frameCfg.chirpEndIdx", "more than 4 chirps per loop", frame_line);
  const long n_slots = frame_chirp_end - frame_chirp_start + 1;
  cfg.num_tx = static_cast<int>(n_slots);
  for (long idx = frame_chirp_start; idx <= frame_chirp_end; ++idx) {
    int found = -1;
    for (int c = 0; c < num_chirps; ++c) {
      if (chirps[static_cast<std::size_t>(c)].start <= idx &&
          idx <= chirps[static_cast<std::size_t>(c)].end)
        found = c;
    }
    if (found < 0)
      return err("frameCfg.chirpStartIdx", "refers to a chirp no chirpCfg defines", frame_line);
    const long mask = chirps[static_cast<std::size_t>(found)].tx_mask;
    if ((mask & tx_mask) == 0)
      return err("chirpCfg.txEnable", "TX not enabled in channelCfg",
                 chirp_lines[static_cast<std::size_t>(found)]);
    int tx = 0;
    while (((mask >> tx) & 1) == 0) ++tx;
    cfg.tx_order[static_cast<std::size_t>(idx - frame_chirp_start)] = tx;
  }
  (void)channel_line;

  facts.frame_start = frame_chirp_start;
  facts.frame_end = frame_chirp_end;
  facts.loops = frame_loops;
  facts.period_ms = cfg.frame_period_s * 1e3;
  facts.frame_line = frame_line;
  FMCWTRACK_RETURN_IF_ERROR(ti_cfg_detail::check_ti_cfg_device(facts));

  const Status valid = cfg.validate();
  if (!valid.is_ok())
    return Status(StatusCode::kParseError, valid.field(), valid.message(), profile_line);
  *out = cfg;
  return Status::ok();
}

}  // namespace fmcwtrack
