// The detector (Detector::process) fed arbitrary cubes with a small, fuzzed configuration.
// Input layout: 8 config bytes
//   [0] samples = 4 << (b % 4)     [1] loops = 2 << (b % 4)     [2] num_tx 1-2, num_rx 1-4
//   [3] CFAR type (b % 4), mode (bit 2), threshold kind (bit 3), Capon (bit 4), pooling 3 (bit 5),
//       static clutter removal (bit 6), no TDM compensation (bit 7)
//   [4] CFAR half windows (range 1-4, Doppler 1-4)   [5] guards (< windows)
//   [6] max_peaks 1-64     [7] max_detections 1-64
// then the cube as raw float32 (re, im) pairs, any bit pattern (NaN, Inf, huge, denormal),
// repeated cyclically to the cube size (a zero cube if none is given).
// Contract: OK for a cube of the right size; at most max_detections detections, all finite,
// bins inside the maps; non-finite samples counted; the same cube twice gives the same
// detections bit for bit; a wrong size is an error that leaves the frame empty.
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fmcwtrack/detect/detector.hpp"
#include "fuzz_support.hpp"

namespace {

std::string config_bytes(std::uint8_t s, std::uint8_t l, std::uint8_t trx, std::uint8_t flags) {
  const std::uint8_t c[8] = {s, l, trx, flags, 0x11, 0x00, 32, 16};
  return std::string(reinterpret_cast<const char*>(c), 8);
}

std::string tone(std::size_t count, float step) {
  std::string s;
  for (std::size_t i = 0; i < count; ++i) {
    const float re = std::cos(step * static_cast<float>(i)),
                im = std::sin(step * static_cast<float>(i));
    char b[8];
    std::memcpy(b, &re, 4);
    std::memcpy(b + 4, &im, 4);
    s.append(b, 8);
  }
  return s;
}

}  // namespace

void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out) {
  out.add("tone-16x8", config_bytes(2, 2, 0x13, 0) + tone(16 * 16 * 4, 0.7f));
  out.add("capon", config_bytes(3, 3, 0x13, 0x10) + tone(32 * 32 * 4, 1.3f));
  out.add("os-2d-pool", config_bytes(1, 1, 0x03, 0x23) + tone(64, 2.1f));
  const float v[8] = {std::numeric_limits<float>::quiet_NaN(),
                      1.0f,
                      std::numeric_limits<float>::infinity(),
                      -3e38f,
                      3e38f,
                      1e-42f,
                      0.0f,
                      -0.0f};
  out.add("nonfinite", config_bytes(2, 2, 0x11, 0x48) +
                           std::string(reinterpret_cast<const char*>(v), sizeof(v)));
  out.add("zeros", config_bytes(0, 0, 0x00, 0x80));
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fmcwtrack::fuzz::Reader in(data, size);
  std::uint8_t c[8];
  for (auto& b : c) b = in.take<std::uint8_t>();
  fmcwtrack::RadarConfig radar;
  radar.samples_per_chirp = 4 << (c[0] % 4);
  radar.loops_per_frame = 2 << (c[1] % 4);
  radar.num_tx = 1 + (c[2] & 1);
  radar.num_rx = 1 + ((c[2] >> 1) & 3);
  fmcwtrack::DetectorParams p;
  p.cfar.cfar_type = static_cast<fmcwtrack::CfarType>(c[3] % 4);
  p.cfar.cfar_mode = (c[3] & 4) ? fmcwtrack::CfarMode::kTwoD : fmcwtrack::CfarMode::kCross;
  p.cfar.cfar_threshold =
      (c[3] & 8) ? fmcwtrack::CfarThreshold::kOffsetDb : fmcwtrack::CfarThreshold::kPfa;
  p.angle.angle_method =
      (c[3] & 16) ? fmcwtrack::AngleMethod::kCapon : fmcwtrack::AngleMethod::kFft;
  p.angle.angle_bins = 16;
  p.pooling.pool_range = p.pooling.pool_doppler = (c[3] & 32) ? 3 : 1;
  p.range_doppler.static_clutter_removal = (c[3] & 64) != 0;
  p.tdm_compensation = (c[3] & 128) == 0;
  p.cfar.cfar_window_range = 1 + (c[4] & 3);
  p.cfar.cfar_window_doppler = 1 + ((c[4] >> 4) & 3);
  p.cfar.cfar_guard_range = (c[5] & 3) % p.cfar.cfar_window_range;
  p.cfar.cfar_guard_doppler = ((c[5] >> 4) & 3) % p.cfar.cfar_window_doppler;
  fmcwtrack::DetectorCapacity cap;
  cap.max_peaks = 1 + c[6] % 64;
  cap.max_detections = 1 + c[7] % 64;

  fmcwtrack::Detector det;
  if (!det.configure(radar, p, cap).is_ok()) return 0;
  const std::size_t n = det.cube_size();
  std::vector<std::complex<float>> cube(n, {0.0f, 0.0f});
  const std::size_t given = in.rest_size() / 8;
  std::size_t nonfinite = 0;
  for (std::size_t i = 0; i < n && given > 0; ++i) {
    float re, im;
    std::memcpy(&re, in.rest() + 8 * (i % given), 4);
    std::memcpy(&im, in.rest() + 8 * (i % given) + 4, 4);
    cube[i] = {re, im};
    if (!std::isfinite(re) || !std::isfinite(im)) ++nonfinite;
  }
  fmcwtrack::DetectionFrame a, b;
  det.make_frame(&a);
  det.make_frame(&b);
  FUZZ_CHECK(!det.process(cube.data(), n - 1, &a).is_ok());
  FUZZ_CHECK(a.detections.size() == 0);
  FUZZ_CHECK(det.process(cube.data(), n, &a).is_ok());
  FUZZ_CHECK(det.process(cube.data(), n, &b).is_ok());
  FUZZ_CHECK(a.detections.size() == b.detections.size());
  FUZZ_CHECK(a.detections.size() == 0 ||
             std::memcmp(a.detections.data(), b.detections.data(),
                         a.detections.size() * sizeof(a.detections[0])) == 0);
  FUZZ_CHECK(a.stats.nonfinite_samples == nonfinite);
  FUZZ_CHECK(a.detections.size() <= cap.max_detections);
  const int half = radar.loops_per_frame / 2;
  for (std::size_t i = 0; i < a.detections.size(); ++i) {
    const fmcwtrack::Detection& d = a.detections[i];
    FUZZ_CHECK(std::isfinite(d.range_m) && std::isfinite(d.azimuth_rad) && std::isfinite(d.x_m) &&
               std::isfinite(d.y_m) && std::isfinite(d.velocity_mps) &&
               std::isfinite(d.amplitude_db) && std::isfinite(d.snr_db));
    FUZZ_CHECK(d.range_bin >= 0 && d.range_bin < radar.samples_per_chirp);
    FUZZ_CHECK(d.doppler_bin >= -half && d.doppler_bin < half);
    if (radar.virtual_elements() == 1) {  // no angle with one element (docs/detect.md)
      FUZZ_CHECK(d.angle_bin == fmcwtrack::kNoAngleBin && d.azimuth_rad == 0.0f);
    } else {
      FUZZ_CHECK(d.angle_bin >= 0 && d.angle_bin < p.angle.angle_bins);
    }
  }
  return 0;
}
