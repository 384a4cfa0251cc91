// The whole chain (PerceptionChain: detection -> clustering -> tracking) on synthetic cubes:
// tracking a moving target, the 1,000-frame no-allocation proof (counting allocator, malloc family
// included on glibc, and EIGEN_RUNTIME_NO_MALLOC), bit-identical repeat runs, the working memory
// of the default configuration per stage, timing hooks and the error contract.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <vector>

#include "alloc_counter.hpp"
#include "cube_synth.hpp"
#include "eigen_no_malloc.hpp"
#include "fmcwtrack/chain.hpp"

namespace {

using fmcwtrack::ChainConfig;
using fmcwtrack::PerceptionChain;
using fmcwtrack::Status;
using fmcwtrack::StatusCode;
using fmcwtrack::TrackFrame;
using fmcwtrack::TrackRecord;
using fmcwtrack::TrackStatus;
using fmcwtrack::test::Scatterer;

constexpr double kFrameS = 0.05;

// A scenario of a few moving scatterers at frame f: a car (2 points 1.2 m apart in range) weaving
// in range and azimuth, a pedestrian walking away, and a cyclist present only in frames
// [300, 700).
std::vector<Scatterer> scene(int f) {
  const double t = f * kFrameS;
  const double w = 2.0 * fmcwtrack::kPi / 25.0;
  std::vector<Scatterer> s;
  const double car_r = 15.0 + 6.0 * std::sin(w * t), car_v = 6.0 * w * std::cos(w * t);
  const double car_az = 0.35 * std::sin(0.5 * w * t);
  for (int k = 0; k < 2; ++k) s.push_back({car_r + 1.2 * k, car_v, car_az + 0.02 * k, 0.8});
  s.push_back({5.0 + 0.08 * t, 0.08, -0.4, 0.3});
  if (f >= 300 && f < 700) {
    const double tc = (f - 300) * kFrameS;
    s.push_back({25.0 - 0.6 * tc, -0.6, 0.2, 0.5});
  }
  return s;
}

// The default chain from cubes.
ChainConfig radar_chain_config() {
  ChainConfig cfg;
  cfg.use_detection = true;
  return cfg;
}

// The small radar (128 samples, 0.24 m bins; 2 TX x 32 loops; 4 RX: 32,768 samples per frame,
// an eighth of the default radar, so 1,000 frames are cheap) and settings for its coarser
// plots: pooling over 3 range bins, and clusters of any size within 1.5 m (its objects give 1-2
// plots each). Everything else is the default.
ChainConfig small_config() {
  ChainConfig cfg;
  cfg.use_detection = true;
  cfg.radar = fmcwtrack::test::small_radar();
  cfg.detect.pooling.pool_range = 3;
  cfg.cluster.min_pts = 1;
  cfg.cluster.eps_m = 1.5f;
  cfg.detect_capacity.max_peaks = 256;
  cfg.detect_capacity.max_detections = 128;
  cfg.cluster_capacity.max_plots = 128;
  cfg.cluster_capacity.max_clusters = 32;
  cfg.track_capacity.max_clusters = 32;
  cfg.track_capacity.max_tracks = 32;
  return cfg;
}

// The frame's cube: the scatterers without noise, plus a window of one precomputed noise frame
// (std 0.05) at a frame-dependent offset, so that the 1,000 frames stay cheap under emulation
// (qemu runs libm slowly) and still differ in their noise.
void cube_at(const ChainConfig& cfg, int f, std::vector<std::complex<float>>* cube) {
  static std::vector<std::complex<float>> noise;
  fmcwtrack::test::synthesize_cube(cfg.radar, scene(f), 0.0, 0, cube);
  if (noise.size() != cube->size()) {
    std::vector<Scatterer> none;
    fmcwtrack::test::synthesize_cube(cfg.radar, none, 0.05, 1, &noise);
  }
  const std::size_t n = cube->size(), offset = (static_cast<std::size_t>(f) * 7919u) % n;
  for (std::size_t i = 0; i < n; ++i) (*cube)[i] += noise[(i + offset) % n];
}

bool same_bits(const TrackFrame& a, const TrackFrame& b) {
  if (a.tracks.size() != b.tracks.size()) return false;
  for (std::size_t i = 0; i < a.tracks.size(); ++i)
    if (std::memcmp(&a.tracks[i], &b.tracks[i], sizeof(TrackRecord)) != 0) return false;
  return true;
}

TEST(Chain, TracksAMovingTargetFromRawCubes) {
  const ChainConfig cfg = small_config();
  PerceptionChain chain;
  ASSERT_TRUE(chain.configure(cfg).is_ok());
  TrackFrame out;
  chain.make_frame(&out);
  std::vector<std::complex<float>> cube;
  for (int f = 0; f < 40; ++f) {
    cube_at(cfg, f, &cube);
    ASSERT_EQ(cube.size(), chain.cube_size());
    const Status s = chain.process(cube.data(), cube.size(), f * kFrameS, nullptr, &out);
    ASSERT_TRUE(s.is_ok()) << s.field() << ": " << s.message();
  }
  EXPECT_GT(chain.stats().detection.detections, 0u);
  EXPECT_GT(chain.stats().cluster.clusters, 0u);
  // The car's centroid: the middle of its two points at frame 39.
  const std::vector<Scatterer> truth = scene(39);
  const double r = 0.5 * (truth[0].range_m + truth[1].range_m), az = truth[0].azimuth_rad + 0.01;
  const double cx = r * std::sin(az), cy = r * std::cos(az);
  bool found = false;
  for (std::size_t i = 0; i < out.tracks.size(); ++i) {
    const TrackRecord& t = out.tracks[i];
    if (t.status == TrackStatus::kTentative) continue;
    if (std::hypot(t.state[0] - cx, t.state[1] - cy) < 1.5) found = true;
  }
  EXPECT_TRUE(found) << "no confirmed track within 1.5 m of the car at (" << cx << ", " << cy
                     << "); tracks: " << out.tracks.size();
}

// The acceptance item: 1,000 frames of a simulated scenario through the whole chain with
// no heap allocation in process(). Each frame is synthesized outside the counted region (the
// synthesizer allocates); each process() call runs inside an AllocationScope (operator new and,
// on glibc, the malloc family) and, with FMCWTRACK_EIGEN_NO_MALLOC, under EigenNoMalloc, which
// aborts on any Eigen heap allocation.
TEST(Chain, ThousandFramesWithoutAllocation) {
  const ChainConfig cfg = small_config();
  PerceptionChain chain;
  ASSERT_TRUE(chain.configure(cfg).is_ok());
  TrackFrame out;
  chain.make_frame(&out);
  std::vector<std::complex<float>> cube;
  std::size_t allocations = 0, frames_with_tracks = 0, max_tracks = 0;
  std::uint64_t max_id = 0;
  for (int f = 0; f < 1000; ++f) {
    cube_at(cfg, f, &cube);
    Status s;
    {
      fmcwtrack::test::AllocationScope scope;
      {
        fmcwtrack::test::EigenNoMalloc guard;
        s = chain.process(cube.data(), cube.size(), f * kFrameS, nullptr, &out);
      }
      allocations += scope.allocations();
    }
    ASSERT_TRUE(s.is_ok()) << "frame " << f << ": " << s.field() << ": " << s.message();
    if (out.tracks.size() > 0) ++frames_with_tracks;
    if (out.tracks.size() > max_tracks) max_tracks = out.tracks.size();
    for (std::size_t i = 0; i < out.tracks.size(); ++i)
      if (out.tracks[i].id > max_id) max_id = out.tracks[i].id;
  }
  EXPECT_EQ(allocations, 0u);
  // The scenario really exercised the chain: tracks most of the time, and births after the start
  // (the cyclist), yet no runaway.
  EXPECT_GT(frames_with_tracks, 900u);
  EXPECT_GE(max_tracks, 2u);
  EXPECT_LE(max_tracks, cfg.track_capacity.max_tracks);
  EXPECT_GE(max_id, 3u);
  std::printf(
      "[chain] 1000 frames: malloc counted=%d eigen guard=%d, max tracks %zu, ids up to "
      "%llu\n",
      fmcwtrack::test::malloc_counting_active() ? 1 : 0,
      fmcwtrack::test::EigenNoMalloc::kActive ? 1 : 0, max_tracks,
      static_cast<unsigned long long>(max_id));
}

TEST(Chain, SameInputGivesBitIdenticalOutput) {
  const ChainConfig cfg = small_config();
  PerceptionChain a, b;
  ASSERT_TRUE(a.configure(cfg).is_ok());
  ASSERT_TRUE(b.configure(cfg).is_ok());
  TrackFrame oa, ob;
  a.make_frame(&oa);
  b.make_frame(&ob);
  std::vector<std::complex<float>> cube;
  for (int f = 0; f < 60; ++f) {
    cube_at(cfg, f, &cube);
    ASSERT_TRUE(a.process(cube.data(), cube.size(), f * kFrameS, nullptr, &oa).is_ok());
    ASSERT_TRUE(b.process(cube.data(), cube.size(), f * kFrameS, nullptr, &ob).is_ok());
    const auto& da = a.detections().detections;
    const auto& db = b.detections().detections;
    ASSERT_EQ(da.size(), db.size());
    ASSERT_EQ(std::memcmp(da.data(), db.data(), da.size() * sizeof(da[0])), 0) << "frame " << f;
    ASSERT_TRUE(same_bits(oa, ob)) << "frame " << f;
  }
}

// Working memory per stage, as AllocationScope::bytes() over configure() (requested bytes, frees
// not subtracted), for the default configuration (default radar and capacities) and for the
// firmware example's ECU profile (examples/firmware: 128 samples, 2 TX x 32 loops, 4 RX, small
// capacities). The numbers go in docs/ecu.md; the test checks the accounting is consistent.
struct Memory {
  std::size_t detector = 0, detection_frame = 0, plots = 0, clusterer = 0, tracker = 0, chain = 0,
              track_frame = 0;
};

Memory measure(const ChainConfig& cfg) {
  Memory m;
  {  // FFTW's first plans in a process allocate its planner state: not counted per stage.
    fmcwtrack::Detector warm;
    EXPECT_TRUE(warm.configure(cfg.radar, cfg.detect, cfg.detect_capacity).is_ok());
  }
  {
    fmcwtrack::Detector det;
    fmcwtrack::DetectionFrame frame;
    {
      fmcwtrack::test::AllocationScope s;
      EXPECT_TRUE(det.configure(cfg.radar, cfg.detect, cfg.detect_capacity).is_ok());
      m.detector = s.bytes();
    }
    fmcwtrack::test::AllocationScope s;
    det.make_frame(&frame);
    m.detection_frame = s.bytes();
  }
  {
    fmcwtrack::Clusterer c;
    fmcwtrack::ClusterFrame frame;
    fmcwtrack::test::AllocationScope s;
    EXPECT_TRUE(c.configure(cfg.cluster_capacity, cfg.cluster).is_ok());
    frame.reserve(cfg.cluster_capacity);
    m.clusterer = s.bytes();
  }
  {
    fmcwtrack::Tracker t;
    fmcwtrack::test::AllocationScope s;
    EXPECT_TRUE(t.configure(cfg.track_capacity, cfg.track).is_ok());
    m.tracker = s.bytes();
  }
  PerceptionChain chain;
  TrackFrame out;
  {
    fmcwtrack::test::AllocationScope s;
    EXPECT_TRUE(chain.configure(cfg).is_ok());
    m.chain = s.bytes();
  }
  fmcwtrack::test::AllocationScope s;
  chain.make_frame(&out);
  m.track_frame = s.bytes();
  // The plot buffer takes a frame of detections or, through step(), of plots given directly:
  // the larger of the two capacities.
  m.plots =
      std::max<std::size_t>(cfg.detect_capacity.max_detections, cfg.cluster_capacity.max_plots) *
      sizeof(fmcwtrack::Plot);
  return m;
}

void check_and_print(const char* name, const Memory& m) {
  EXPECT_GT(m.detector, 0u);
  EXPECT_GT(m.clusterer, 0u);
  EXPECT_GT(m.tracker, 0u);
  // The chain is its stages plus the detection frame and the plot buffer. With the FFTW backend
  // the planner's own allocations vary between plans made in one process (FFTW keeps what it
  // learnt), so the sum is compared within 1%; with kissfft it is exact.
  const std::size_t parts = m.detector + m.detection_frame + m.plots + m.clusterer + m.tracker;
#if defined(FMCWTRACK_FFT_EIGEN)
  EXPECT_EQ(m.chain, parts);
#else
  EXPECT_NEAR(static_cast<double>(m.chain), static_cast<double>(parts),
              0.01 * static_cast<double>(parts));
#endif
  std::printf(
      "[chain] working memory, %s (bytes): detector %zu, detection frame %zu, plots %zu, "
      "clusterer+frame %zu, tracker %zu, chain total %zu; track output frame %zu\n",
      name, m.detector, m.detection_frame, m.plots, m.clusterer, m.tracker, m.chain, m.track_frame);
}

TEST(Chain, WorkingMemoryOfTheDefaultConfiguration) {
  check_and_print("default", measure(radar_chain_config()));
}

TEST(Chain, WorkingMemoryOfTheFirmwareProfile) {
  // The same capacities as examples/firmware/main.cpp.
  ChainConfig cfg = small_config();
  cfg.detect_capacity.max_peaks = 128;
  cfg.detect_capacity.max_detections = 64;
  cfg.cluster_capacity.max_plots = 64;
  cfg.cluster_capacity.max_clusters = 16;
  cfg.track_capacity.max_clusters = 16;
  cfg.track_capacity.max_tracks = 16;
  check_and_print("firmware profile", measure(cfg));
}

std::uint64_t fake_now(void* context) noexcept {
  auto* t = static_cast<std::uint64_t*>(context);
  *t += 10;
  return *t;
}

TEST(Chain, TimingHooksCountEachStageOncePerFrameAndAreOffByDefault) {
  ChainConfig cfg = small_config();
  std::vector<std::complex<float>> cube;
  cube_at(cfg, 0, &cube);
  {
    PerceptionChain chain;
    ASSERT_TRUE(chain.configure(cfg).is_ok());
    TrackFrame out;
    chain.make_frame(&out);
    ASSERT_TRUE(chain.process(cube.data(), cube.size(), 0.0, nullptr, &out).is_ok());
    EXPECT_EQ(chain.timings().total_ticks(), 0u);
    EXPECT_EQ(chain.timings().calls_of(fmcwtrack::StageId::kDetection), 0u);
  }
  std::uint64_t ticks = 0;
  cfg.clock = fmcwtrack::StageClock{&fake_now, &ticks};
  PerceptionChain chain;
  ASSERT_TRUE(chain.configure(cfg).is_ok());
  TrackFrame out;
  chain.make_frame(&out);
  for (int f = 0; f < 3; ++f)
    ASSERT_TRUE(chain.process(cube.data(), cube.size(), f * kFrameS, nullptr, &out).is_ok());
  const fmcwtrack::StageTimings& t = chain.timings();  // the last frame only
  for (auto id : {fmcwtrack::StageId::kDetection, fmcwtrack::StageId::kCluster,
                  fmcwtrack::StageId::kTracking}) {
    EXPECT_EQ(t.calls_of(id), 1u) << fmcwtrack::stage_name(id);
    EXPECT_EQ(t.ticks_of(id), 10u) << fmcwtrack::stage_name(id);  // one clock read apart
  }
  EXPECT_EQ(t.total_ticks(), 30u);
}

TEST(Chain, ErrorsNameTheFieldAndChangeNothing) {
  ChainConfig cfg = small_config();
  PerceptionChain chain;
  TrackFrame out;
  std::vector<std::complex<float>> cube;
  cube_at(cfg, 0, &cube);
  Status s = chain.process(cube.data(), cube.size(), 0.0, nullptr, &out);
  EXPECT_EQ(s.code(), StatusCode::kNotConfigured);

  ChainConfig bad = cfg;
  bad.cluster.eps_m = -1.0f;
  s = chain.configure(bad);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.field(), "eps_m");
  EXPECT_FALSE(chain.configured());
  bad = cfg;
  bad.radar.samples_per_chirp = 0;
  s = chain.configure(bad);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(s.field(), "samples_per_chirp");

  ASSERT_TRUE(chain.configure(cfg).is_ok());
  chain.make_frame(&out);
  ASSERT_TRUE(chain.process(cube.data(), cube.size(), 1.0, nullptr, &out).is_ok());
  const std::size_t tracks = out.tracks.size();
  s = chain.process(cube.data(), cube.size() - 1, 2.0, nullptr, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  s = chain.process(nullptr, cube.size(), 2.0, nullptr, &out);
  EXPECT_STREQ(s.field(), "cube");
  s = chain.process(cube.data(), cube.size(), 0.5, nullptr, &out);  // time going back
  EXPECT_STREQ(s.field(), "time_s");
  ASSERT_TRUE(chain.process(cube.data(), cube.size(), 2.0, nullptr, &out).is_ok());
  EXPECT_GE(out.tracks.size(), tracks);  // the tracker saw neither bad frame
}

}  // namespace
