// Regression tests for the fuzz findings in the detection, clustering and tracking stages
// (tests/fuzz/fuzz_{detector,cluster,tracker}.cpp), each replaying the input that found it.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fmcwtrack/detect/detector.hpp"

namespace {

// fuzz_detector, crash-368a78259e4c834ca544c88bb46c21b85d47366c: three finite samples, one of
// magnitude 3.7e19, repeated over a 16 x 16 x 4 cube. The cell power (|FFT|^2 with the gain of
// both FFTs) overflowed float to Inf; the detections then carried amplitude NaN and SNR Inf.
// Fixed: such detections are dropped and counted in stats.nonfinite_cells.
TEST(DetectorFuzzRegression, HugeFiniteSamplesGiveNoNonFiniteDetections) {
  const std::uint8_t bytes[] = {0xae, 0xff, 0x3e, 0xef, 0xa8, 0xa8, 0xa8, 0xf1, 0xa8,
                                0xa8, 0xa8, 0x00, 0x10, 0x01, 0x00, 0x60, 0x40, 0x00,
                                0x01, 0x50, 0x75, 0x61, 0x00, 0x00, 0xa8, 0xa8, 0xa8,
                                0xa8, 0xa8, 0x32, 0xb7, 0x03, 0xa8, 0xec};
  // The harness's decoding of the 8 config bytes.
  fmcwtrack::RadarConfig radar;
  radar.samples_per_chirp = 16;
  radar.loops_per_frame = 16;
  radar.num_tx = 1;
  radar.num_rx = 4;
  fmcwtrack::DetectorParams p;
  p.cfar.cfar_type = fmcwtrack::CfarType::kOs;
  p.cfar.cfar_mode = fmcwtrack::CfarMode::kTwoD;
  p.cfar.cfar_threshold = fmcwtrack::CfarThreshold::kOffsetDb;
  p.angle.angle_method = fmcwtrack::AngleMethod::kFft;
  p.angle.angle_bins = 16;
  p.pooling.pool_range = p.pooling.pool_doppler = 3;
  p.range_doppler.static_clutter_removal = true;
  p.tdm_compensation = false;
  // Plain pooling: with the sidelobe selection an overflowed (infinite) cell explains every
  // weaker one, and this regression is about the finite cells reported beside it.
  p.peak.peak_selection = fmcwtrack::PeakSelectionMode::kPooling;
  p.peak.range_edge_near_bins = p.peak.range_edge_far_bins = 0;
  p.cfar.cfar_window_range = 1;
  p.cfar.cfar_window_doppler = 3;
  p.cfar.cfar_guard_range = 0;
  p.cfar.cfar_guard_doppler = 2;
  fmcwtrack::DetectorCapacity cap;
  cap.max_peaks = 41;
  cap.max_detections = 50;
  fmcwtrack::Detector det;
  ASSERT_TRUE(det.configure(radar, p, cap).is_ok());
  const std::size_t n = det.cube_size();
  ASSERT_EQ(n, 16u * 16u * 4u);
  const std::size_t given = (sizeof(bytes) - 8) / 8;
  std::vector<std::complex<float>> cube(n);
  for (std::size_t i = 0; i < n; ++i) {
    float re = 0.0f, im = 0.0f;
    std::memcpy(&re, bytes + 8 + 8 * (i % given), 4);
    std::memcpy(&im, bytes + 12 + 8 * (i % given), 4);
    cube[i] = {re, im};
  }
  fmcwtrack::DetectionFrame frame;
  det.make_frame(&frame);
  ASSERT_TRUE(det.process(cube.data(), n, &frame).is_ok());
  EXPECT_EQ(frame.stats.nonfinite_samples, 0u);  // every sample is finite
  EXPECT_GT(frame.stats.nonfinite_cells, 0u);    // but some cells overflowed
  EXPECT_GT(frame.detections.size(), 0u);        // and the others are still reported
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    const fmcwtrack::Detection& d = frame.detections[i];
    EXPECT_TRUE(std::isfinite(d.range_m) && std::isfinite(d.x_m) && std::isfinite(d.y_m) &&
                std::isfinite(d.velocity_mps) && std::isfinite(d.amplitude_db) &&
                std::isfinite(d.snr_db))
        << "detection " << i << ": amplitude " << d.amplitude_db << " snr " << d.snr_db;
  }
}

}  // namespace
