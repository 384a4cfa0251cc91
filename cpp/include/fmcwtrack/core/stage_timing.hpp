// Optional per-stage timing, in the spirit of gtrack's per-step benchmarks and the mmWave DPUs'
// cycle counts: a stage wraps each of its steps in a ScopedStageTimer, which reads a
// caller-supplied tick source (a cycle counter on an MCU, a monotonic clock on a host) and adds
// the elapsed ticks to a StageTimings table that the stage returns with its stats.
//
// Off by default: a default StageClock has no tick source, and a ScopedStageTimer over it costs
// one predictable branch, reads nothing and writes nothing. Defining FMCWTRACK_DISABLE_STAGE_TIMING
// compiles the timers out entirely (empty inline objects). Never allocates, never throws.
//
//   void Tracker::step(...) noexcept {
//     { ScopedStageTimer t(config_.clock, &stats.timings, StageId::kPredict); predict(); }
//     { ScopedStageTimer t(config_.clock, &stats.timings, StageId::kAssociate); associate(); }
//     ...
//   }
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace fmcwtrack {

// The steps of the chain, in order; stages time the ones they own.
enum class StageId : std::uint8_t {
  kRangeFft,    // detection: range FFT per chirp
  kDopplerFft,  // detection: Doppler FFT per range bin
  kCfar,        // detection: CFAR
  kAngle,       // detection: angle estimation
  kPooling,     // detection: max pooling of CFAR plots
  kCluster,     // clustering: DBSCAN
  kFeatures,    // clustering: cluster features
  kPredict,     // tracking: Kalman predict
  kAssociate,   // tracking: similarity + assignment
  kUpdate,      // tracking: Kalman update
  kManage,      // tracking: track birth, confirmation, deletion
  kDetection,   // whole chain (PerceptionChain): Detector::process, all detection steps
  kTracking,    // whole chain (PerceptionChain): Tracker::step, all tracking steps
  kCount        // number of stages (not a stage)
};

inline constexpr std::size_t kNumStages = static_cast<std::size_t>(StageId::kCount);

// Name of a stage, e.g. "cfar"; "unknown" for values outside the enum.
const char* stage_name(StageId id) noexcept;

// A monotonic tick source. `now(context)` returns ticks in any unit the caller chooses (cycles,
// ns); they are only subtracted. A null `now` (the default) switches timing off.
struct StageClock {
  using NowFn = std::uint64_t (*)(void* context) noexcept;
  NowFn now = nullptr;
  void* context = nullptr;

  constexpr bool enabled() const noexcept { return now != nullptr; }
};

// Accumulated ticks and call counts per stage. Plain data: copy it, reset it per frame or keep
// summing. Unsigned arithmetic: a tick source that wraps (a 32-bit cycle counter widened by the
// caller) still gives correct differences modulo 2^64.
struct StageTimings {
  std::array<std::uint64_t, kNumStages> ticks{};
  std::array<std::uint32_t, kNumStages> calls{};

  void clear() noexcept {
    ticks.fill(0);
    calls.fill(0);
  }
  std::uint64_t ticks_of(StageId id) const noexcept { return ticks[static_cast<std::size_t>(id)]; }
  std::uint32_t calls_of(StageId id) const noexcept { return calls[static_cast<std::size_t>(id)]; }
  std::uint64_t total_ticks() const noexcept {
    std::uint64_t sum = 0;
    for (const std::uint64_t t : ticks) sum += t;
    return sum;
  }
};

// Times one scope: adds (now at destruction - now at construction) to timings->ticks[id] and
// one to timings->calls[id]. Does nothing when the clock is off or `timings` is null.
class ScopedStageTimer {
 public:
#if defined(FMCWTRACK_DISABLE_STAGE_TIMING)
  ScopedStageTimer(const StageClock&, StageTimings*, StageId) noexcept {}
#else
  ScopedStageTimer(const StageClock& clock, StageTimings* timings, StageId id) noexcept
      : clock_(clock.enabled() && timings != nullptr ? &clock : nullptr),
        timings_(timings),
        index_(static_cast<std::size_t>(id)),
        start_(clock_ != nullptr ? clock_->now(clock_->context) : 0) {}
  ~ScopedStageTimer() {
    if (clock_ == nullptr || index_ >= kNumStages) return;
    timings_->ticks[index_] += clock_->now(clock_->context) - start_;
    timings_->calls[index_] += 1;
  }
#endif
  ScopedStageTimer(const ScopedStageTimer&) = delete;
  ScopedStageTimer& operator=(const ScopedStageTimer&) = delete;

#if !defined(FMCWTRACK_DISABLE_STAGE_TIMING)
 private:
  const StageClock* clock_;
  StageTimings* timings_;
  std::size_t index_;
  std::uint64_t start_;
#endif
};

// Consecutive laps of one function: mark(id) adds the ticks since the previous mark (or the
// construction) to timings->ticks[id] and one to calls[id]. Off (no clock read) when the clock
// has no tick source or `timings` is null.
class StageLaps {
 public:
  StageLaps(const StageClock& clock, StageTimings* timings) noexcept
      : clock_(clock.enabled() && timings != nullptr ? &clock : nullptr),
        timings_(timings),
        last_(clock_ != nullptr ? clock_->now(clock_->context) : 0) {}
  void mark(StageId id) noexcept {
    if (clock_ == nullptr) return;
    const std::uint64_t now = clock_->now(clock_->context);
    const std::size_t i = static_cast<std::size_t>(id);
    timings_->ticks[i] += now - last_;
    timings_->calls[i] += 1;
    last_ = now;
  }

 private:
  const StageClock* clock_;
  StageTimings* timings_;
  std::uint64_t last_;
};

// A host tick source: std::chrono::steady_clock in nanoseconds. On an MCU, pass a cycle counter
// instead (see examples/firmware/main.cpp).
std::uint64_t steady_clock_ns(void* context) noexcept;
inline StageClock steady_stage_clock() noexcept { return StageClock{&steady_clock_ns, nullptr}; }

}  // namespace fmcwtrack
