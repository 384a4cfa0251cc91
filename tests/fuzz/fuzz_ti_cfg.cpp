// The TI .cfg parser on arbitrary text: it must never read outside the input, never hit
// undefined behaviour, and when it says OK, the RadarConfig it wrote must satisfy validate()
// and the parse must be deterministic.
#include <cstring>
#include <string>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"
#include "fuzz_support.hpp"

namespace {

const char kAwr1642[] =
    "% AWR1642 BOOST, 2 TX x 128 loops, 4 RX, 256 samples\n"
    "sensorStop\nflushCfg\ndfeDataOutputMode 1\n"
    "channelCfg 15 3 0\nadcCfg 2 1\nadcbufCfg -1 0 1 1 1\n"
    "profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n"
    "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\n"
    "frameCfg 0 1 128 0 50 1 0\n"
    "cfarCfg -1 0 2 8 4 3 0 15 1\nguiMonitor -1 1 1 0 0 0 1\nsensorStart\n";

const char kThreeTx[] =
    "channelCfg 15 7 0\r\nadcCfg 2 2\r\nadcbufCfg -1 0 0 1 1\r\n"
    "profileCfg 0 60.25 10 6 60 0 0 20 1 128 5000 0 0 40\r\n"
    "chirpCfg 0 0 0 0 0 0 0 1\r\nchirpCfg 1 1 0 0 0 0 0 4\r\nchirpCfg 2 2 0 0 0 0 0 2\r\n"
    "frameCfg 0 2 64 0 100 1 0\r\n";

// Field by field: memcmp would compare padding bytes.
bool same(const fmcwtrack::RadarConfig& a, const fmcwtrack::RadarConfig& b) {
  return a.start_freq_hz == b.start_freq_hz && a.slope_hz_per_s == b.slope_hz_per_s &&
         a.idle_time_s == b.idle_time_s && a.adc_start_time_s == b.adc_start_time_s &&
         a.ramp_end_time_s == b.ramp_end_time_s && a.samples_per_chirp == b.samples_per_chirp &&
         a.sample_rate_hz == b.sample_rate_hz && a.loops_per_frame == b.loops_per_frame &&
         a.num_tx == b.num_tx && a.tx_order == b.tx_order && a.num_rx == b.num_rx &&
         a.frame_period_s == b.frame_period_s && a.azimuth_sign == b.azimuth_sign &&
         a.iq_swap == b.iq_swap;
}

}  // namespace

void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out) {
  out.add("awr1642", kAwr1642, sizeof(kAwr1642) - 1);
  out.add("three-tx-crlf", kThreeTx, sizeof(kThreeTx) - 1);
  out.add("swap-no-newline", std::string("channelCfg 3 1\nadcCfg 2 1\nadcbufCfg 0 0 0 1 1\n"
                                         "profileCfg 0 77 7 6 48 0 0 30 1 64 6250 0 0 30\n"
                                         "chirpCfg 0 3 0 0 0 0 0 1\nframeCfg 2 2 16 0 33.3 1 0"));
  out.add("bad-profile", std::string("profileCfg 0 77 7 6 48 0 0 30 1 1e300 6250 0 0 30\n"));
  out.add("empty", std::string());
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // An exact-size heap copy: ASan then flags any read past the end of the input.
  char* text = new char[size == 0 ? 1 : size];
  if (size > 0) std::memcpy(text, data, size);
  fmcwtrack::RadarConfig out;
  out.samples_per_chirp = -12345;  // sentinel: must be untouched on failure
  const fmcwtrack::Status status = fmcwtrack::parse_ti_cfg(text, size, &out);
  if (status.is_ok()) {
    FUZZ_CHECK(out.validate().is_ok());
    FUZZ_CHECK(out.frame_bytes() > 0);
    fmcwtrack::RadarConfig again;
    FUZZ_CHECK(fmcwtrack::parse_ti_cfg(text, size, &again).is_ok());
    FUZZ_CHECK(same(out, again));
  } else {
    FUZZ_CHECK(out.samples_per_chirp == -12345);
    FUZZ_CHECK(status.field() != nullptr && status.message() != nullptr);
    FUZZ_CHECK(std::strlen(status.message()) > 0);
    FUZZ_CHECK(status.line() >= 0);
  }
  delete[] text;
  return 0;
}
