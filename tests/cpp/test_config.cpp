#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"

namespace fmcwtrack {
namespace {

const char* kExample =
    "% AWR1642 example\n"
    "sensorStop\n"
    "channelCfg 15 3 0\n"
    "adcCfg 2 1\n"
    "adcbufCfg -1 0 0 1 1\n"
    "profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n"
    "chirpCfg 0 0 0 0 0 0 0 1\n"
    "chirpCfg 1 1 0 0 0 0 0 2\n"
    "frameCfg 0 1 128 0 50 1 0\n"
    "cfarCfg -1 0 2 8 4 3 0 15 1\n"
    "guiMonitor -1 1 1 0 0 0 1\n"
    "sensorStart\n";

Status parse(const std::string& text, RadarConfig* cfg) {
  return parse_ti_cfg(text.data(), text.size(), cfg);
}

TEST(TiCfg, ParsesTheExampleAndDerivesByHand) {
  RadarConfig cfg;
  ASSERT_TRUE(parse(kExample, &cfg).is_ok());
  EXPECT_EQ(cfg.num_rx, 4);
  EXPECT_EQ(cfg.num_tx, 2);
  EXPECT_EQ(cfg.tx_order[0], 0);
  EXPECT_EQ(cfg.tx_order[1], 1);
  EXPECT_EQ(cfg.samples_per_chirp, 256);
  EXPECT_DOUBLE_EQ(cfg.sample_rate_hz, 6.25e6);
  EXPECT_DOUBLE_EQ(cfg.slope_hz_per_s, 30e12);
  EXPECT_EQ(cfg.loops_per_frame, 128);
  EXPECT_DOUBLE_EQ(cfg.frame_period_s, 0.05);
  EXPECT_FALSE(cfg.iq_swap);
  // Hand computation: c*fs/(2*S*N) = 299792458*6.25e6/(2*30e12*256) = 0.121985 m.
  EXPECT_NEAR(cfg.range_resolution_m(), 0.121985, 1e-6);
  EXPECT_NEAR(cfg.max_range_m(), 31.2284, 1e-3);  // c*fs/(2*S)
  // lambda = c/77e9 = 3.8934 mm; Tc = 55 us; loop = 110 us.
  EXPECT_NEAR(cfg.wavelength_m(), 3.893408e-3, 1e-8);
  EXPECT_NEAR(cfg.chirp_period_s(), 55e-6, 1e-12);
  EXPECT_NEAR(cfg.max_velocity_m_per_s(), 8.84866, 1e-4);          // lambda/(4*110us)
  EXPECT_NEAR(cfg.velocity_resolution_m_per_s(), 0.138260, 1e-5);  // lambda/(2*128*110us)
  EXPECT_EQ(cfg.virtual_elements(), 8);
  EXPECT_EQ(cfg.frame_bytes(), 256 * 4 * 256 * 4);
}

TEST(TiCfg, DefaultConfigIsTheExample) {
  RadarConfig parsed;
  ASSERT_TRUE(parse(kExample, &parsed).is_ok());
  const RadarConfig def;
  EXPECT_DOUBLE_EQ(def.range_resolution_m(), parsed.range_resolution_m());
  EXPECT_DOUBLE_EQ(def.max_velocity_m_per_s(), parsed.max_velocity_m_per_s());
  EXPECT_EQ(def.chirps_per_frame(), parsed.chirps_per_frame());
  EXPECT_DOUBLE_EQ(def.adc_start_time_s, parsed.adc_start_time_s);
}

TEST(TiCfg, SampleSwapAndTxOrder) {
  const std::string text =
      "channelCfg 15 5 0\nadcCfg 2 1\nadcbufCfg -1 0 1 1 1\n"
      "profileCfg 0 77 429 7 57.14 0 0 70 1 256 5209 0 0 30\n"
      "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 4\nframeCfg 0 1 16 0 100 1 0\n";
  RadarConfig cfg;
  ASSERT_TRUE(parse(text, &cfg).is_ok());
  EXPECT_TRUE(cfg.iq_swap);
  EXPECT_EQ(cfg.tx_order[1], 2);
  EXPECT_NEAR(cfg.range_resolution_m(), 0.0436, 1e-4);
}

struct BadCase {
  const char* name;
  std::string text;
  const char* field;
  int line;
};

TEST(TiCfg, BadConfigsNameLineAndField) {
  const std::string channel = "channelCfg 15 3 0\n";
  const std::string adc = "adcCfg 2 1\n";
  const std::string profile = "profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n";
  const std::string chirps = "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\n";
  const std::string frame = "frameCfg 0 1 128 0 50 1 0\n";
  const BadCase cases[] = {
      {"missing frameCfg", channel + adc + profile + chirps, "frameCfg", 0},
      {"missing profileCfg", channel + adc + chirps + frame, "profileCfg", 0},
      {"zero slope",
       channel + adc + "profileCfg 0 77 7 6 48 0 0 0 1 256 6250 0 0 30\n" + chirps + frame,
       "profileCfg.freqSlopeConst", 3},
      {"negative loops", channel + adc + profile + chirps + "frameCfg 0 1 -4 0 50 1 0\n",
       "frameCfg.numLoops", 6},
      {"unknown adc format", channel + "adcCfg 2 7\n" + profile + chirps + frame,
       "adcCfg.adcOutputFmt", 2},
      {"non-numeric samples",
       channel + adc + "profileCfg 0 77 7 6 48 0 0 30 1 abc 6250 0 0 30\n" + chirps + frame,
       "profileCfg.numAdcSamples", 3},
      {"zero sample rate",
       channel + adc + "profileCfg 0 77 7 6 48 0 0 30 1 256 0 0 0 30\n" + chirps + frame,
       "profileCfg.digOutSampleRate", 3},
      {"two TX in one chirp", channel + adc + profile + "chirpCfg 0 0 0 0 0 0 0 3\n" + frame,
       "chirpCfg.txEnable", 4},
  };
  for (const BadCase& c : cases) {
    RadarConfig cfg;
    const Status s = parse(c.text, &cfg);
    EXPECT_FALSE(s.is_ok()) << c.name;
    EXPECT_STREQ(s.field(), c.field) << c.name;
    EXPECT_EQ(s.line(), c.line) << c.name;
  }
}

TEST(TiCfg, ConfigsNoDeviceRunsNameLineAndField) {
  const std::string channel = "channelCfg 15 3 0\n";
  const std::string adc = "adcCfg 2 1\n";
  const std::string adcbuf = "adcbufCfg -1 0 0 1 1\n";
  const std::string profile = "profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n";
  const std::string chirps = "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\n";
  const std::string frame = "frameCfg 0 1 128 0 50 1 0\n";
  RadarConfig ok;
  ASSERT_TRUE(parse(channel + adc + adcbuf + profile + chirps + frame, &ok).is_ok());
  const BadCase cases[] = {
      {"chirp of a missing profile",
       channel + adc + adcbuf + profile + "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 2 0 0 0 0 2\n" +
           frame,
       "chirpCfg.profileId", 6},
      // 2 chirps x 128 loops x (7 + 48) us = 14.08 ms > 10 ms.
      {"frame shorter than its chirps",
       channel + adc + adcbuf + profile + chirps + "frameCfg 0 1 128 0 10 1 0\n",
       "frameCfg.framePeriodicity", 7},
      // 77 GHz + 100 MHz/us x 48 us = 81.8 GHz.
      {"chirp beyond the 77 GHz band",
       channel + adc + adcbuf + "profileCfg 0 77 7 6 48 0 0 100 1 256 6250 0 0 30\n" + chirps +
           frame,
       "profileCfg.freqSlopeConst", 4},
      // 61 GHz + 100 MHz/us x 48 us = 65.8 GHz.
      {"chirp beyond the 60 GHz band",
       channel + adc + adcbuf + "profileCfg 0 61 7 6 48 0 0 100 1 256 6250 0 0 30\n" + chirps +
           frame,
       "profileCfg.freqSlopeConst", 4},
      {"start outside every band",
       channel + adc + adcbuf + "profileCfg 0 70 7 6 48 0 0 30 1 256 6250 0 0 30\n" + chirps +
           frame,
       "profileCfg.startFreq", 4},
      {"real ADC output", channel + adc + "adcbufCfg -1 1 0 1 1\n" + profile + chirps + frame,
       "adcbufCfg.adcOutputFmt", 3},
      {"interleaved channels", channel + adc + "adcbufCfg -1 0 0 0 1\n" + profile + chirps + frame,
       "adcbufCfg.ChanInterleave", 3},
  };
  for (const BadCase& c : cases) {
    RadarConfig cfg;
    const Status s = parse(c.text, &cfg);
    EXPECT_FALSE(s.is_ok()) << c.name;
    EXPECT_STREQ(s.field(), c.field) << c.name;
    EXPECT_EQ(s.line(), c.line) << c.name;
  }
  // A 60 GHz device within its band, and a frame period equal to its chirps, are accepted.
  RadarConfig cfg;
  EXPECT_TRUE(parse(channel + adc + adcbuf + "profileCfg 0 60 7 6 48 0 0 80 1 256 6250 0 0 30\n" +
                        chirps + frame,
                    &cfg)
                  .is_ok());
  EXPECT_TRUE(
      parse(channel + adc + adcbuf + profile + chirps + "frameCfg 0 1 128 0 14.08 1 0\n", &cfg)
          .is_ok());
}

TEST(RadarConfig, ValidateNamesTheField) {
  RadarConfig cfg;
  EXPECT_TRUE(cfg.validate().is_ok());
  cfg.num_rx = 0;
  EXPECT_STREQ(cfg.validate().field(), "num_rx");
  cfg = RadarConfig();
  cfg.frame_period_s = -1;
  EXPECT_STREQ(cfg.validate().field(), "frame_period_s");
}

// Regression tests for inputs found by tools/fuzz (tests/fuzz/fuzz_ti_cfg.cpp).
TEST(TiCfgFuzzRegression, HugeSampleCountIsAParseErrorNotUndefinedBehaviour) {
  // Was: static_cast<int>(1e300) before the range check (UBSan float-cast-overflow).
  const std::string text = "profileCfg 0 77 7 6 48 0 0 30 1 1e300 6250 0 0 30\n";
  RadarConfig cfg;
  const Status s = parse(text, &cfg);
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_STREQ(s.field(), "profileCfg.numAdcSamples");
  EXPECT_EQ(s.line(), 1);
  const std::string negative = "profileCfg 0 77 7 6 48 0 0 30 1 -3e9 6250 0 0 30\n";
  EXPECT_STREQ(parse(negative, &cfg).field(), "profileCfg.numAdcSamples");
}

TEST(TiCfgFuzzRegression, WidestChirpSpanIsRejectedWithoutOverflow) {
  // chirpEndIdx - chirpStartIdx + 1 overflowed a 32-bit long (arm-none-eabi) for INT32_MAX.
  std::string text(kExample);
  text.replace(text.find("frameCfg 0 1 128"), 16, "frameCfg 0 2147483647 128");
  RadarConfig cfg;
  const Status s = parse(text, &cfg);
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_STREQ(s.field(), "frameCfg.chirpEndIdx");
  EXPECT_EQ(s.line(), 9);
}

TEST(TiCfgFuzzRegression, LastLineWithoutNewlineIsParsed) {
  // The cursor used to step one past the end after the last line.
  std::string text(kExample);
  text.resize(text.find("cfarCfg"));
  text.pop_back();  // ends "frameCfg 0 1 128 0 50 1 0" with no newline
  RadarConfig cfg;
  ASSERT_TRUE(parse(text, &cfg).is_ok());
  EXPECT_EQ(cfg.loops_per_frame, 128);
  EXPECT_DOUBLE_EQ(cfg.frame_period_s, 0.05);
}

}  // namespace
}  // namespace fmcwtrack
