// Detection front end: accuracy on synthesized cubes, spectrum against a direct DFT (runs under
// both FFT backends), no allocation in process(), capacities, bad input and bad parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/units_and_frames.hpp"
#include "fmcwtrack/detect/cfar.hpp"
#include "fmcwtrack/detect/detector.hpp"
#include "fmcwtrack/detect/fft.hpp"

namespace fmcwtrack {
namespace {

using cd = std::complex<double>;

struct Target {
  double range_m, velocity_mps, azimuth_deg, amplitude;
};

// The reference signal model (docs/sim.md), in double, with seeded complex Gaussian noise.
std::vector<cfloat> synthesize(const RadarConfig& cfg, const std::vector<Target>& targets,
                               double noise_std, unsigned seed) {
  const int N = cfg.samples_per_chirp, M = cfg.chirps_per_frame(), R = cfg.num_rx;
  std::vector<cd> acc(static_cast<std::size_t>(M) * R * N, cd(0.0, 0.0));
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> uni(0.0, 2.0 * kPi);
  for (const Target& t : targets) {
    const cd a = std::polar(t.amplitude, uni(gen));
    const double beat = cfg.slope_hz_per_s * 2.0 * t.range_m / kSpeedOfLight / cfg.sample_rate_hz;
    const double sin_az = std::sin(t.azimuth_deg * kPi / 180.0) * cfg.azimuth_sign;
    std::vector<cd> fast(static_cast<std::size_t>(N));
    for (int s = 0; s < N; ++s)
      fast[static_cast<std::size_t>(s)] = std::polar(1.0, 2.0 * kPi * beat * s);
    for (int m = 0; m < M; ++m) {
      const int slot = m % cfg.num_tx;
      const double slow = 4.0 * kPi * cfg.start_freq_hz *
                          (t.range_m + t.velocity_mps * m * cfg.chirp_period_s()) / kSpeedOfLight;
      for (int r = 0; r < R; ++r) {
        const cd f = a * std::polar(1.0, slow + kPi * (slot * R + r) * sin_az);
        cd* row = acc.data() + (static_cast<std::size_t>(m) * R + static_cast<std::size_t>(r)) * N;
        for (int s = 0; s < N; ++s) row[s] += f * fast[static_cast<std::size_t>(s)];
      }
    }
  }
  std::normal_distribution<double> normal(0.0, noise_std / std::sqrt(2.0));
  std::vector<cfloat> out(acc.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const double nr = noise_std > 0 ? normal(gen) : 0.0, ni = noise_std > 0 ? normal(gen) : 0.0;
    out[i] = cfloat(static_cast<float>(acc[i].real() + nr), static_cast<float>(acc[i].imag() + ni));
  }
  return out;
}

const std::vector<Target> kFour = {{6.0, 0.0, 0.0, 10.0},
                                   {12.3, 1.5, 20.0, 10.0},
                                   {18.7, -2.2, -30.0, 10.0},
                                   {25.1, 0.6, 10.0, 10.0}};

void expect_four(const RadarConfig& cfg, const DetectionFrame& f, double az_tol_deg) {
  ASSERT_EQ(f.detections.size(), 4u);
  for (const Target& t : kFour) {
    int found = 0;
    for (const Detection& d : f.detections) {
      if (std::fabs(d.range_m - t.range_m) > 3 * cfg.range_resolution_m()) continue;
      if (std::fabs(d.velocity_mps - t.velocity_mps) > 3 * cfg.velocity_resolution_m_per_s())
        continue;
      ++found;
      EXPECT_LE(std::fabs(d.range_m - t.range_m), 0.3 * cfg.range_resolution_m());
      EXPECT_LE(std::fabs(d.velocity_mps - t.velocity_mps),
                0.5 * cfg.velocity_resolution_m_per_s());
      EXPECT_LE(std::fabs(d.azimuth_rad * 180.0 / kPi - t.azimuth_deg), az_tol_deg);
    }
    EXPECT_EQ(found, 1) << "target at " << t.range_m << " m";
  }
}

// One detection per point target (the issue-3 contract) holds with 3 x 3 pooling; the default
// pool_range = 1 (for extended targets, docs/detect.md) also reports the main-lobe range cells.
DetectorParams point_params() {
  DetectorParams p;
  p.pooling.pool_range = 3;
  return p;
}

TEST(Detector, FourTargetsFftAndCapon) {
  const RadarConfig cfg;
  const auto cube = synthesize(cfg, kFour, 1.0, 1);
  for (AngleMethod m : {AngleMethod::kFft, AngleMethod::kCapon}) {
    DetectorParams p = point_params();
    p.angle.angle_method = m;
    Detector det;
    ASSERT_TRUE(det.configure(cfg, p, DetectorCapacity{}).is_ok());
    DetectionFrame frame;
    det.make_frame(&frame);
    ASSERT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
    expect_four(cfg, frame, m == AngleMethod::kFft ? 1.5 : 1.0);
    EXPECT_FALSE(frame.stats.overflow);
    EXPECT_EQ(frame.stats.peaks, 4u);
  }
}

// Both backends must give the spectrum of a direct DFT of the windowed cube.
TEST(RangeDoppler, MatchesDirectDftOnBothBackends) {
  RadarConfig cfg;
  cfg.samples_per_chirp = 16;
  cfg.loops_per_frame = 8;
  const auto cube = synthesize(cfg, {{3.0, 1.0, 15.0, 3.0}, {5.0, -2.0, -40.0, 1.0}}, 0.3, 7);
  RangeDoppler rd;
  ASSERT_TRUE(rd.configure(cfg, RangeDopplerParams{}).is_ok());
  std::size_t bad = 1;
  ASSERT_TRUE(rd.process(cube.data(), cube.size(), &bad).is_ok());
  EXPECT_EQ(bad, 0u);
  const int N = 16, L = 8, V = cfg.virtual_elements();
  auto hann = [](int i, int n) { return 0.5 - 0.5 * std::cos(2.0 * kPi * i / (n - 1)); };
  double peak = 0.0, worst = 0.0;
  for (int k = 0; k < N; ++k)
    for (int n = 0; n < V; ++n)
      for (int d = 0; d < L; ++d) {
        cd sum = 0.0;
        for (int l = 0; l < L; ++l)
          for (int s = 0; s < N; ++s) {
            const cfloat x = cube[(static_cast<std::size_t>(l) * V + n) * N + s];
            sum += cd(x.real(), x.imag()) * hann(s, N) * hann(l, L) *
                   std::polar(1.0, -2.0 * kPi * (double(k) * s / N + double(d) * l / L));
          }
        const cfloat got = rd.spectrum()[(static_cast<std::size_t>(k) * V + n) * L + d];
        peak = std::max(peak, std::abs(sum));
        worst = std::max(worst, std::abs(sum - cd(got.real(), got.imag())));
      }
  EXPECT_LE(worst, 1e-4 * peak) << BatchFft::backend_name();
}

// Dumps the detections of the four-target scene so the two backends can be diffed by hand:
//   FMCWTRACK_DETECT_DUMP=/tmp/fftw.txt build/dev/tests/cpp/test_detect
//   FMCWTRACK_DETECT_DUMP=/tmp/eigen.txt build/eigen/tests/cpp/test_detect
TEST(Detector, BackendComparisonDump) {
  const RadarConfig cfg;
  const auto cube = synthesize(cfg, kFour, 1.0, 3);
  const char* path = std::getenv("FMCWTRACK_DETECT_DUMP");
  std::FILE* f = path != nullptr ? std::fopen(path, "w") : nullptr;
  for (AngleMethod m : {AngleMethod::kFft, AngleMethod::kCapon}) {
    DetectorParams p = point_params();
    p.angle.angle_method = m;
    Detector det;
    ASSERT_TRUE(det.configure(cfg, p, DetectorCapacity{}).is_ok());
    DetectionFrame frame;
    det.make_frame(&frame);
    ASSERT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
    EXPECT_EQ(frame.detections.size(), 4u);
    for (const Detection& d : frame.detections) {
      if (f != nullptr)
        std::fprintf(f, "%s %d %d %d %.4f %.3f %.4f %.2f %.2f\n", angle_method_name(m), d.range_bin,
                     d.doppler_bin, d.angle_bin, d.range_m, d.azimuth_rad * 180.0 / kPi,
                     d.velocity_mps, d.amplitude_db, d.snr_db);
    }
  }
  if (f != nullptr) std::fclose(f);
}

// The stages of process() run one by one give the same map, noise and hits as process() itself
// (what the stage profile below relies on). With FMCWTRACK_DETECT_PROFILE=REPS it also prints
// the minimum thread CPU time per stage over REPS frames (the profiling notes of
// docs/detect.md), on the raw complex64 (256, 4, 256) cube in FMCWTRACK_DETECT_PROFILE_CUBE
// (bench_detect's cube: `scene(cfg, 270).tofile(path)`) or else on a synthesized one:
//   FMCWTRACK_DETECT_PROFILE=400 build/dev/tests/cpp/test_detect --gtest_filter='*StageProfile*'
TEST(Detector, StageProfile) {
  const RadarConfig cfg;
  std::vector<cfloat> cube;
  const char* cube_path = std::getenv("FMCWTRACK_DETECT_PROFILE_CUBE");
  if (cube_path != nullptr) {
    cube.resize(static_cast<std::size_t>(cfg.chirps_per_frame()) * cfg.num_rx *
                cfg.samples_per_chirp);
    std::FILE* f = std::fopen(cube_path, "rb");
    ASSERT_NE(f, nullptr) << cube_path;
    ASSERT_EQ(std::fread(cube.data(), sizeof(cfloat), cube.size(), f), cube.size());
    std::fclose(f);
  } else {
    std::vector<Target> many = kFour;
    std::mt19937 gen(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 60; ++i)
      many.push_back({1.0 + 35.0 * u(gen), -8.0 + 16.0 * u(gen), -60.0 + 120.0 * u(gen),
                      std::pow(10.0, -0.5 + 1.5 * u(gen))});
    cube = synthesize(cfg, many, 1.0, 5);
  }
  const DetectorParams p;
  Detector det;
  ASSERT_TRUE(det.configure(cfg, p, DetectorCapacity{}).is_ok());
  DetectionFrame frame;
  det.make_frame(&frame);
  RangeDoppler rd;
  ASSERT_TRUE(rd.configure(cfg, p.range_doppler).is_ok());
  Cfar cfar;
  const RangeDopplerShape& sh = rd.shape();
  ASSERT_TRUE(cfar.configure(sh.samples, sh.loops, sh.elements, p.cfar).is_ok());
  std::vector<std::uint8_t> hit(sh.map_size());
  std::vector<float> noise(sh.map_size());
  ASSERT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
  ASSERT_TRUE(rd.process(cube.data(), cube.size(), nullptr).is_ok());
  const std::size_t hits = cfar.process(rd.power(), hit.data(), noise.data());
  EXPECT_EQ(hits, frame.stats.cfar_hits);
  EXPECT_GT(frame.stats.detections, 4u);
  EXPECT_EQ(0, std::memcmp(rd.power(), det.range_doppler().power(), sh.map_size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(hit.data(), det.cfar_mask(), sh.map_size()));
  EXPECT_EQ(0, std::memcmp(noise.data(), det.noise(), sh.map_size() * sizeof(float)));
  const char* reps_env = std::getenv("FMCWTRACK_DETECT_PROFILE");
  if (reps_env == nullptr) return;
  const int reps = std::max(1, std::atoi(reps_env));
  auto cpu_ms = [] {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
  };
  auto best = [&](auto&& fn) {
    double m = 1e300;
    for (int i = 0; i < reps; ++i) {
      const double t0 = cpu_ms();
      fn();
      m = std::min(m, cpu_ms() - t0);
    }
    return m;
  };
  const double t_process = best([&] { (void)det.process(cube.data(), cube.size(), &frame); });
  const double t_transform = best([&] { (void)rd.transform(cube.data(), cube.size(), nullptr); });
  const double t_rd = best([&] { (void)rd.process(cube.data(), cube.size(), nullptr); });
  const double t_cfar = best([&] { cfar.process(rd.power(), hit.data(), noise.data()); });
  std::printf(
      "stage profile (min thread CPU ms over %d): process %.3f = windows + FFTs %.3f, "
      "integration %.3f, CFAR %.3f, pooling + angles + output %.3f (%u hits, %u peaks, %u "
      "detections)\n",
      reps, t_process, t_transform, t_rd - t_transform, t_cfar, t_process - t_rd - t_cfar,
      frame.stats.cfar_hits, frame.stats.peaks, frame.stats.detections);
}

TEST(Detector, NoAllocationInProcessOver100Frames) {
  const RadarConfig cfg;
  std::vector<std::vector<cfloat>> cubes;
  for (unsigned s = 0; s < 4; ++s) cubes.push_back(synthesize(cfg, kFour, 1.0, 20 + s));
  for (AngleMethod m : {AngleMethod::kFft, AngleMethod::kCapon}) {
    for (bool clutter : {false, true}) {
      DetectorParams p = point_params();
      p.angle.angle_method = m;
      p.range_doppler.static_clutter_removal = clutter;
      Detector det;
      ASSERT_TRUE(det.configure(cfg, p, DetectorCapacity{}).is_ok());
      DetectionFrame frame;
      det.make_frame(&frame);
      // AllocationScope counts operator new and, on glibc without ASan, the malloc family too
      // (Eigen and FFTW allocate with malloc/posix_memalign).
      if (test::malloc_counting_active()) {  // the counter itself works
        test::AllocationScope probe_scope;
        void* volatile probe = std::malloc(64);
        std::free(probe);
        ASSERT_EQ(probe_scope.allocations(), 1u);
      }
      test::AllocationScope scope;
      std::size_t total = 0;
      for (int i = 0; i < 100; ++i) {
        const auto& c = cubes[static_cast<std::size_t>(i) % cubes.size()];
        ASSERT_TRUE(det.process(c.data(), c.size(), &frame).is_ok());
        total += frame.detections.size();
      }
      EXPECT_EQ(scope.allocations(), 0u) << "heap allocation inside process()";
      EXPECT_GE(total, 300u);
    }
  }
}

TEST(Detector, OverflowKeepsStrongestAndFlags) {
  const RadarConfig cfg;
  std::vector<Target> t = kFour;
  for (std::size_t i = 0; i < t.size(); ++i) t[i].amplitude = 10.0 * double(1 << i);
  const auto cube = synthesize(cfg, t, 1.0, 5);
  DetectorCapacity cap;
  cap.max_detections = 2;
  Detector det;
  ASSERT_TRUE(det.configure(cfg, point_params(), cap).is_ok());
  DetectionFrame frame;
  det.make_frame(&frame);
  ASSERT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
  ASSERT_EQ(frame.detections.size(), 2u);
  EXPECT_TRUE(frame.stats.overflow);
  EXPECT_NEAR(frame.detections[0].range_m, 25.1, 0.1);  // the strongest two
  EXPECT_NEAR(frame.detections[1].range_m, 18.7, 0.1);
}

TEST(Detector, NonFiniteSamplesAreZeroedAndCounted) {
  const RadarConfig cfg;
  auto cube = synthesize(cfg, kFour, 1.0, 6);
  cube[5] = cfloat(std::nanf(""), 0.0f);
  cube[999] = cfloat(0.0f, INFINITY);
  Detector det;
  ASSERT_TRUE(det.configure(cfg, point_params(), DetectorCapacity{}).is_ok());
  DetectionFrame frame;
  det.make_frame(&frame);
  ASSERT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
  EXPECT_EQ(frame.stats.nonfinite_samples, 2u);
  expect_four(cfg, frame, 1.5);
  for (const Detection& d : frame.detections) EXPECT_TRUE(std::isfinite(d.amplitude_db));
}

TEST(Detector, BadCallsAreStatusesNotCrashes) {
  const RadarConfig cfg;
  Detector det;
  DetectionFrame frame;
  const std::vector<cfloat> cube(static_cast<std::size_t>(cfg.frame_bytes() / 4));
  EXPECT_EQ(det.process(cube.data(), cube.size(), &frame).code(), StatusCode::kNotConfigured);
  ASSERT_TRUE(det.configure(cfg, DetectorParams{}, DetectorCapacity{}).is_ok());
  EXPECT_STREQ(det.process(cube.data(), cube.size(), &frame).field(), "frame");  // unsized
  det.make_frame(&frame);
  EXPECT_STREQ(det.process(cube.data(), cube.size() - 1, &frame).field(), "cube");
  EXPECT_STREQ(det.process(nullptr, cube.size(), &frame).field(), "cube");
  EXPECT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
  EXPECT_EQ(frame.detections.size(), 0u);  // all-zero frame: nothing
}

TEST(Detector, InvalidParamsNameTheField) {
  const RadarConfig cfg;
  auto field = [&](auto change) {
    DetectorParams p;
    change(p);
    Detector det;
    return std::string(det.configure(cfg, p, DetectorCapacity{}).field());
  };
  EXPECT_EQ(field([](DetectorParams& p) { p.cfar.cfar_guard_range = 10; }), "cfar_guard_range");
  EXPECT_EQ(field([](DetectorParams& p) { p.cfar.cfar_guard_doppler = 9; }), "cfar_guard_doppler");
  EXPECT_EQ(field([](DetectorParams& p) { p.pooling.pool_range = 0; }), "pool_range");
  EXPECT_EQ(field([](DetectorParams& p) { p.pooling.pool_doppler = 2; }), "pool_doppler");
  EXPECT_EQ(field([](DetectorParams& p) { p.cfar.cfar_pfa = 1.0; }), "cfar_pfa");
  EXPECT_EQ(field([](DetectorParams& p) { p.angle.angle_bins = 7; }), "angle_bins");
  EXPECT_EQ(field([](DetectorParams& p) { p.angle.capon_subarray = 1; }), "capon_subarray");
  EXPECT_EQ(field([](DetectorParams& p) { p.min_range_m = -1.0; }), "min_range_m");
  DetectorCapacity cap;
  cap.max_detections = 0;
  Detector det;
  EXPECT_STREQ(det.configure(cfg, DetectorParams{}, cap).field(), "max_detections");
}

TEST(Cfar, HitIndexListsTheMaskInOrder) {
  const RadarConfig cfg;
  const auto cube = synthesize(cfg, kFour, 1.0, 7);
  for (CfarMode mode : {CfarMode::kCross, CfarMode::kTwoD}) {
    DetectorParams p;
    p.cfar.cfar_mode = mode;
    RangeDoppler rd;
    ASSERT_TRUE(rd.configure(cfg, p.range_doppler).is_ok());
    ASSERT_TRUE(rd.process(cube.data(), cube.size(), nullptr).is_ok());
    const int N = rd.shape().samples, L = rd.shape().loops;
    Cfar cfar;
    ASSERT_TRUE(cfar.configure(N, L, rd.shape().elements, p.cfar).is_ok());
    const std::size_t cells = static_cast<std::size_t>(N) * static_cast<std::size_t>(L);
    std::vector<std::uint8_t> hit(cells), hit2(cells);
    std::vector<float> noise(cells), noise2(cells);
    std::vector<std::uint32_t> index(cells);
    const std::size_t n = cfar.process(rd.power(), hit.data(), noise.data(), index.data());
    EXPECT_EQ(cfar.process(rd.power(), hit2.data(), noise2.data()), n);
    EXPECT_EQ(hit, hit2);
    EXPECT_EQ(noise, noise2);
    std::vector<std::uint32_t> scan;
    for (std::size_t i = 0; i < cells; ++i)
      if (hit[i]) scan.push_back(static_cast<std::uint32_t>(i));
    ASSERT_GT(scan.size(), 4u);
    EXPECT_EQ(std::vector<std::uint32_t>(index.begin(), index.begin() + static_cast<long>(n)),
              scan);
  }
}

TEST(Detector, SingleElementReportsNoAngle) {
  RadarConfig cfg;
  cfg.num_tx = 1;
  cfg.num_rx = 1;
  ASSERT_TRUE(cfg.validate().is_ok());
  const std::vector<Target> targets = {{6.0, 0.0, 0.0, 10.0}, {12.3, 1.5, 20.0, 10.0}};
  const auto cube = synthesize(cfg, targets, 1.0, 3);
  for (AngleMethod m : {AngleMethod::kFft, AngleMethod::kCapon}) {
    DetectorParams p = point_params();  // one detection per point target
    p.angle.angle_method = m;
    Detector det;
    ASSERT_TRUE(det.configure(cfg, p, DetectorCapacity{}).is_ok());
    DetectionFrame frame;
    det.make_frame(&frame);
    ASSERT_TRUE(det.process(cube.data(), cube.size(), &frame).is_ok());
    ASSERT_EQ(frame.detections.size(), 2u);
    for (const Detection& d : frame.detections) {
      EXPECT_EQ(d.angle_bin, kNoAngleBin);
      EXPECT_EQ(d.azimuth_rad, 0.0f);
      EXPECT_EQ(d.x_m, 0.0f);
      EXPECT_EQ(d.y_m, d.range_m);
      const Target& t = std::fabs(d.range_m - 6.0) < 1.0 ? targets[0] : targets[1];
      EXPECT_LE(std::fabs(d.range_m - t.range_m), 0.3 * cfg.range_resolution_m());
      EXPECT_LE(std::fabs(d.velocity_mps - t.velocity_mps),
                0.5 * cfg.velocity_resolution_m_per_s());
    }
  }
  DetectorParams bad;
  bad.angle.capon_subarray = 2;
  Detector det;
  EXPECT_STREQ(det.configure(cfg, bad, DetectorCapacity{}).field(), "capon_subarray");
}

TEST(Cfar, ScaleReducesToTextbookAlpha) {
  for (int n : {4, 16, 64}) {
    const double alpha = n * (std::pow(1e-6, -1.0 / n) - 1.0);
    EXPECT_NEAR(ca_cfar_scale(1e-6, n, 1), alpha, 1e-9 * alpha);
    EXPECT_NEAR(ca_cfar_pfa(ca_cfar_scale(1e-4, n, 8), n, 8), 1e-4, 1e-10);
  }
}

}  // namespace
}  // namespace fmcwtrack
