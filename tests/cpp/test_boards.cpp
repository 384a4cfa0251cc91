// Antenna geometry and board presets: the virtual array of each preset, the error for a 3-TX
// config without a board, azimuth and elevation on a 3-TX board for any slot order, no
// allocation in process() with elevation, the two-row elevation against a dense search, and
// compRangeBiasAndRxChanPhase parsing.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/config/antenna_geometry.hpp"
#include "fmcwtrack/config/board_presets.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"
#include "fmcwtrack/core/units_and_frames.hpp"
#include "fmcwtrack/detect/detector.hpp"
#include "fmcwtrack/detect/elevation.hpp"

namespace fmcwtrack {
namespace {

using cd = std::complex<double>;

RadarConfig board_radar(const char* name, std::array<int, 4> order, int slots) {
  RadarConfig cfg;
  cfg.loops_per_frame = 64;
  EXPECT_TRUE(board_geometry(name, &cfg.antenna).is_ok());
  cfg.num_tx = slots;
  cfg.tx_order = order;
  return cfg;
}

// Independent model: element phase pi (a sin(az) cos(el) + e sin(el)) from the preset's own
// TX and RX positions, chirp m sent at m * Tc by the TX of slot m mod T.
std::vector<cfloat> synthesize(const RadarConfig& cfg, double range, double vel, double az_deg,
                               double el_deg, double noise, unsigned seed) {
  const int N = cfg.samples_per_chirp, M = cfg.chirps_per_frame(), R = cfg.num_rx;
  const double az = az_deg * kPi / 180.0, el = el_deg * kPi / 180.0;
  const double beat = cfg.slope_hz_per_s * 2.0 * range / kSpeedOfLight / cfg.sample_rate_hz;
  std::vector<cfloat> out(static_cast<std::size_t>(M) * R * N);
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal(0.0, noise / std::sqrt(2.0));
  for (int m = 0; m < M; ++m) {
    const int tx = cfg.tx_order[static_cast<std::size_t>(m % cfg.num_tx)];
    const double slow =
        4.0 * kPi * cfg.start_freq_hz * (range + vel * m * cfg.chirp_period_s()) / kSpeedOfLight;
    for (int r = 0; r < R; ++r) {
      const double a = cfg.antenna.tx_az[static_cast<std::size_t>(tx)] +
                       cfg.antenna.rx_az[static_cast<std::size_t>(r)];
      const double e = cfg.antenna.tx_el[static_cast<std::size_t>(tx)] +
                       cfg.antenna.rx_el[static_cast<std::size_t>(r)];
      const double sp = kPi * (a * std::sin(az) * std::cos(el) + e * std::sin(el));
      for (int s = 0; s < N; ++s) {
        const cd v = std::polar(1.0, slow + sp + 2.0 * kPi * beat * s);
        out[(static_cast<std::size_t>(m) * R + static_cast<std::size_t>(r)) * N +
            static_cast<std::size_t>(s)] = cfloat(static_cast<float>(v.real() + normal(gen)),
                                                  static_cast<float>(v.imag() + normal(gen)));
      }
    }
  }
  return out;
}

TEST(Boards, PresetVirtualArrays) {
  for (int i = 0; i < kNumBoards; ++i) {
    AntennaGeometry g;
    ASSERT_TRUE(board_geometry(board_names()[i], &g).is_ok());
    EXPECT_STREQ(g.name.data(), board_names()[i]);
  }
  AntennaGeometry g;
  EXPECT_FALSE(board_geometry("awr9999", &g).is_ok());
  const RadarConfig c = board_radar("awr1843boost", {0, 2, 1, 0}, 3);
  VirtualArray va;
  ASSERT_TRUE(virtual_array(c, &va).is_ok());
  EXPECT_EQ(va.count, 12);
  EXPECT_EQ(va.az_count, 8);
  EXPECT_TRUE(va.has_elevation());
  EXPECT_TRUE(va.az_uniform);
  for (int j = 0; j < 8; ++j)
    EXPECT_DOUBLE_EQ(
        va.element[static_cast<std::size_t>(va.az_index[static_cast<std::size_t>(j)])].az, j);
  EXPECT_EQ(va.element[8].tx, 1);
  EXPECT_EQ(va.element[8].slot, 2);
  EXPECT_DOUBLE_EQ(va.element[8].el, 1.0);
}

TEST(Boards, ThreeTxWithoutBoardIsAnError) {
  RadarConfig c;
  c.num_tx = 3;
  c.tx_order = {0, 2, 1, 0};
  VirtualArray va;
  const Status s = virtual_array(c, &va);
  ASSERT_FALSE(s.is_ok());
  EXPECT_STREQ(s.field(), "board");
  EXPECT_NE(std::string(s.message()).find("--board"), std::string::npos);
  Detector det;
  EXPECT_FALSE(det.configure(c, DetectorParams{}, DetectorCapacity{}).is_ok());
  c.num_tx = 2;
  c.tx_order = {1, 1, 0, 0};  // two slots on one TX
  EXPECT_FALSE(virtual_array(c, &va).is_ok());
  // A board without the TX the config uses.
  RadarConfig d = board_radar("awr1642boost", {0, 2, 1, 0}, 3);
  EXPECT_STREQ(virtual_array(d, &va).field(), "tx_order");
}

TEST(Boards, AzimuthAndElevationForAnySlotOrder) {
  for (std::array<int, 4> order :
       {std::array<int, 4>{0, 2, 1, 0}, std::array<int, 4>{1, 0, 2, 0}}) {
    for (AngleMethod m : {AngleMethod::kFft, AngleMethod::kCapon}) {
      const RadarConfig c = board_radar("awr1843boost", order, 3);
      DetectorParams p;
      p.angle.angle_method = m;
      p.pooling.pool_range = 3;  // one detection per point reflector
      Detector det;
      ASSERT_TRUE(det.configure(c, p, DetectorCapacity{}).is_ok());
      DetectionFrame f;
      det.make_frame(&f);
      const auto cube = synthesize(c, 7.0, 3.5, 30.0, 15.0, 0.5, 3);
      ASSERT_TRUE(det.process(cube.data(), cube.size(), &f).is_ok());
      ASSERT_EQ(f.detections.size(), 1u);
      const Detection& d = f.detections[0];
      EXPECT_NEAR(d.azimuth_rad * 180.0 / kPi, 30.0, 0.5);
      EXPECT_NEAR(d.elevation_rad * 180.0 / kPi, 15.0, 2.0);
      EXPECT_NEAR(d.z_m, d.range_m * std::sin(d.elevation_rad), 1e-4);
    }
  }
}

TEST(Boards, NoAllocationInProcessWithElevation) {
  const RadarConfig c = board_radar("iwr6843aop", {0, 2, 1, 0}, 3);
  const auto cube = synthesize(c, 5.0, -1.0, -20.0, 10.0, 1.0, 4);
  for (AngleMethod m : {AngleMethod::kFft, AngleMethod::kCapon}) {
    DetectorParams p;
    p.angle.angle_method = m;
    Detector det;
    ASSERT_TRUE(det.configure(c, p, DetectorCapacity{}).is_ok());
    DetectionFrame f;
    det.make_frame(&f);
    ASSERT_TRUE(det.process(cube.data(), cube.size(), &f).is_ok());
    test::AllocationScope scope;
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(det.process(cube.data(), cube.size(), &f).is_ok());
    EXPECT_EQ(scope.allocations(), 0u);
    ASSERT_GE(f.detections.size(), 1u);
    EXPECT_NEAR(f.detections[0].elevation_rad * 180.0 / kPi, 10.0, 2.0);
  }
}

// Two rows (AWR1843BOOST: 8 + 4 elements): the closed-form elevation is the maximum of the
// Bartlett spectrum over w of the used elements steered to (u, w), found here by a dense scan.
TEST(Boards, TwoRowElevationIsTheSpectrumMaximum) {
  const RadarConfig cfg = board_radar("awr1843boost", {0, 2, 1, 0}, 3);
  VirtualArray va;
  ASSERT_TRUE(virtual_array(cfg, &va).is_ok());
  ASSERT_EQ(va.rows, 2);
  ElevationEstimator est;
  ASSERT_TRUE(est.configure(va).is_ok());
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> unif(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 0.3);
  for (int trial = 0; trial < 200; ++trial) {
    const double u = 0.8 * unif(gen), w = 0.9 * unif(gen);
    std::vector<cfloat> z(static_cast<std::size_t>(va.count));
    for (int n = 0; n < va.count; ++n) {
      const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
      const cd v = std::polar(1.0, kPi * (e.az * u + e.el * w) + 1.3);
      z[static_cast<std::size_t>(n)] = cfloat(static_cast<float>(v.real() + normal(gen)),
                                              static_cast<float>(v.imag() + normal(gen)));
    }
    const float got = est.estimate_sin(z.data(), static_cast<float>(u));
    // |sum over used elements of z_n exp(-j pi (a_n u + e_n w))|^2, scanned coarsely over
    // [-1, 1], then finely around the coarse maximum.
    const double uf = static_cast<float>(u);
    auto power = [&](double ww) {
      cd sum(0.0, 0.0);
      for (int n = 0; n < va.count; ++n) {
        const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
        if (!e.used) continue;
        const cd zn(z[static_cast<std::size_t>(n)].real(), z[static_cast<std::size_t>(n)].imag());
        sum += zn * std::polar(1.0, -kPi * (e.az * uf + (e.el - va.row_el[0]) * ww));
      }
      return std::norm(sum);
    };
    double best = -1.0, best_w = 0.0;
    for (int i = 0; i <= 4000; ++i) {
      const double ww = -1.0 + 2.0 * i / 4000.0;
      if (power(ww) > best) {
        best = power(ww);
        best_w = ww;
      }
    }
    const double c = best_w;
    for (int i = -1000; i <= 1000; ++i) {
      const double ww = c + 1e-3 * i / 1000.0;
      if (ww >= -1.0 && ww <= 1.0 && power(ww) > best) {
        best = power(ww);
        best_w = ww;
      }
    }
    EXPECT_NEAR(got, best_w, 2e-5) << "trial " << trial;
  }
}

TEST(Boards, CompRangeBiasAndRxChanPhaseParses) {
  const char* text =
      "channelCfg 15 5 0\nadcCfg 2 1\nprofileCfg 0 77 429 7 57.14 0 0 70 1 256 5209 0 0 30\n"
      "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 4\nframeCfg 0 1 16 0 100 1 0\n"
      "compRangeBiasAndRxChanPhase 0.07 1 0 0 1 1 0 1 0 1 0 1 0 1 0 1 0 -1 0 1 0 1 0 1 0\n";
  RadarConfig c;
  TiCfgLines lines;
  ASSERT_TRUE(parse_ti_cfg(text, std::strlen(text), &c, &lines).is_ok());
  EXPECT_DOUBLE_EQ(c.calibration.range_bias_m, 0.07);
  EXPECT_EQ(c.calibration.num_tx, 3);
  EXPECT_EQ(c.calibration.gain[1], std::complex<float>(0.0f, 1.0f));
  EXPECT_EQ(c.calibration.gain[8], std::complex<float>(-1.0f, 0.0f));
  EXPECT_EQ(lines.comp, 7);
  EXPECT_EQ(lines.slots[1], 5);
  EXPECT_EQ(c.tx_order[1], 2);
  const char* bad = "compRangeBiasAndRxChanPhase 0.0 1 0 1\n";
  const Status s = parse_ti_cfg(bad, std::strlen(bad), &c);
  ASSERT_FALSE(s.is_ok());
  EXPECT_EQ(s.line(), 1);
}

}  // namespace
}  // namespace fmcwtrack
