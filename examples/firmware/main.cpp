// A firmware-style use of the fmcwtrack core on a bare-metal Arm core: the shape an ECU
// integration takes, built in CI for arm-none-eabi to prove the core links there and to measure
// its footprint (tools/cross prints the arm-none-eabi-size report). It does not run.
//
// Life cycle (TI gtrack style):
//   init:  parse the radar .cfg (flash), check it fits the static buffers, configure every stage
//          (allocations come from the sealed arena of runtime.cpp), seal the heap;
//   frame: wait for the ADC frame (DMA into g_raw), decode, run the chain, publish; no allocation
//          can happen here (runtime.cpp traps it).
//
// The chain is fmcwtrack::PerceptionChain (detection -> clustering -> tracking): one static object,
// configured in init() from the parsed radar and the firmware's capacities, then one process()
// call per frame on the decoded cube. Its tracks are copied into a static report.
#include <complex>
#include <cstddef>
#include <cstdint>

#include "fmcwtrack/chain.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"
#include "fmcwtrack/core/assert.hpp"
#include "fmcwtrack/core/stage_timing.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/io/dca1000.hpp"
#include "runtime.hpp"

namespace {

// Compile-time capacities of the raw ADC frame and the radar cube: the ECU profile below
// (128 samples, 2 TX x 32 loops, 4 RX) fits exactly.
constexpr int kMaxSamples = 128;
constexpr int kMaxChirps = 64;
constexpr int kMaxRx = 4;
constexpr std::size_t kCubeCount = std::size_t{kMaxSamples} * kMaxChirps * kMaxRx;
constexpr std::size_t kRawCount = 2 * kCubeCount;  // int16 I and Q per complex sample
// Capacities of the chain (working memory: docs/ecu.md, "firmware profile").
constexpr std::size_t kMaxPeaks = 128;
constexpr std::size_t kMaxDetections = 64;
constexpr std::size_t kMaxClusters = 16;
constexpr std::size_t kMaxTracks = 16;

// The radar configuration as shipped in flash (TI mmWave CLI format).
constexpr char kRadarCfg[] =
    "% fmcwtrack ECU profile: 77 GHz, 30 MHz/us, 128 samples, 2 TX TDM x 32 loops, 4 RX\n"
    "sensorStop\n"
    "channelCfg 15 3 0\n"
    "adcCfg 2 1\n"
    "adcbufCfg -1 0 1 1 1\n"
    "profileCfg 0 77 7 6 30 0 0 30 1 128 6250 0 0 30\n"
    "chirpCfg 0 0 0 0 0 0 0 1\n"
    "chirpCfg 1 1 0 0 0 0 0 2\n"
    "frameCfg 0 1 32 0 50 1 0\n"
    "sensorStart\n";

// The DMA target for one frame of ADC samples (DCA1000/LVDS layout), and the decoded cube.
alignas(32) std::int16_t g_raw[kRawCount];
alignas(32) std::complex<float> g_cube[kCubeCount];

fmcwtrack::RadarConfig g_radar;
fmcwtrack::CubeShape g_shape;
fmcwtrack::PerceptionChain g_chain;  // its buffers come from the init arena (runtime.cpp)
fmcwtrack::TrackFrame g_tracks;

// Per-frame results the rest of the ECU reads (a real firmware hands them to its bus stack).
struct FrameReport {
  std::uint32_t frame = 0;
  std::uint32_t status = 0;  // fmcwtrack::StatusCode of the frame
  float first_sample_re = 0.0f;
  std::uint32_t detections = 0;
  std::uint32_t clusters = 0;
  std::uint32_t num_tracks = 0;
  fmcwtrack::TrackRecord tracks[kMaxTracks];
  fmcwtrack::StageTimings timings;
};
volatile std::uint32_t g_frames_done = 0;
FrameReport g_report;

// Cycle counter for the stage timing hooks: PMCCNTR on Cortex-R (enabled by the startup code),
// DWT->CYCCNT on Cortex-M7. 32-bit counters are widened to 64 bits here.
std::uint64_t cycle_counter(void* /*context*/) noexcept {
  static std::uint32_t last = 0;
  static std::uint64_t high = 0;
  std::uint32_t now = 0;
#if defined(__ARM_ARCH_7R__)
  __asm__ volatile("mrc p15, 0, %0, c9, c13, 0" : "=r"(now));
#elif defined(__ARM_ARCH_7EM__)
  now = *reinterpret_cast<volatile std::uint32_t*>(0xE0001004u);  // DWT_CYCCNT
#endif
  if (now < last) high += std::uint64_t{1} << 32;
  last = now;
  return high | now;
}
const fmcwtrack::StageClock kClock{&cycle_counter, nullptr};

void on_assert(const char* /*expression*/, const char* /*file*/, int /*line*/) {
  firmware::fatal("FMCWTRACK_ASSERT");
}

// Blocks until the ADC frame is in g_raw. A real board waits on the frame-done interrupt.
void wait_for_frame() noexcept { __asm__ volatile("" ::: "memory"); }

fmcwtrack::Status init() {
  fmcwtrack::set_assert_handler(&on_assert);
  FMCWTRACK_RETURN_IF_ERROR(fmcwtrack::parse_ti_cfg(kRadarCfg, sizeof(kRadarCfg) - 1, &g_radar));
  if (g_radar.samples_per_chirp > kMaxSamples || g_radar.chirps_per_frame() > kMaxChirps ||
      g_radar.num_rx > kMaxRx)
    return fmcwtrack::Status(fmcwtrack::StatusCode::kCapacityExceeded, "radar_cfg",
                             "the radar configuration exceeds the firmware's buffers");
  g_shape = fmcwtrack::cube_shape(g_radar);
  fmcwtrack::ChainConfig chain;
  chain.use_detection = true;
  chain.radar = g_radar;
  chain.detect_capacity.max_peaks = kMaxPeaks;
  chain.detect_capacity.max_detections = kMaxDetections;
  chain.cluster_capacity.max_plots = kMaxDetections;
  chain.cluster_capacity.max_clusters = kMaxClusters;
  chain.track_capacity.max_clusters = kMaxClusters;
  chain.track_capacity.max_tracks = kMaxTracks;
  chain.clock = kClock;  // per-stage cycle counts in every report
  FMCWTRACK_RETURN_IF_ERROR(g_chain.configure(chain));
  g_chain.make_frame(&g_tracks);
  firmware::seal_heap();
  return fmcwtrack::Status::ok();
}

void process_frame() noexcept {
  fmcwtrack::StageTimings timings;
  fmcwtrack::Status status;
  {
    fmcwtrack::ScopedStageTimer t(kClock, &timings, fmcwtrack::StageId::kRangeFft);
    status = fmcwtrack::decode_dca1000_frame(g_raw, kRawCount, g_shape, g_radar.iq_swap, g_cube,
                                             kCubeCount);
  }
  const double time_s = g_frames_done * g_radar.frame_period_s;  // or the frame's hardware stamp
  if (status.is_ok())
    status = g_chain.process(g_cube, g_chain.cube_size(), time_s, nullptr, &g_tracks);
  const fmcwtrack::StageTimings& chain = g_chain.timings();
  for (std::size_t i = 0; i < fmcwtrack::kNumStages; ++i) {
    timings.ticks[i] += chain.ticks[i];
    timings.calls[i] += chain.calls[i];
  }
  g_report.frame = g_frames_done;
  g_report.detections = g_chain.stats().detection.detections;
  g_report.clusters = static_cast<std::uint32_t>(g_chain.stats().cluster.clusters);
  const std::size_t n = status.is_ok() ? g_tracks.tracks.size() : 0;
  g_report.num_tracks = static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < n && i < kMaxTracks; ++i) g_report.tracks[i] = g_tracks.tracks[i];
  g_report.status = static_cast<std::uint32_t>(status.code());
  g_report.first_sample_re = g_cube[0].real();
  g_report.timings = timings;
  g_frames_done = g_frames_done + 1;
}

}  // namespace

int main() {
  if (!init().is_ok()) firmware::fatal("init");
  for (;;) {
    wait_for_frame();
    process_frame();
  }
}
