#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "alloc_counter.hpp"
#include "fmcwtrack/core/stage_timing.hpp"

namespace fmcwtrack {
namespace {

// A fake tick source: each read advances by `step`, so elapsed ticks are known exactly.
struct FakeClock {
  std::uint64_t t = 1000;
  std::uint64_t step = 7;
  int reads = 0;
  static std::uint64_t now(void* ctx) noexcept {
    auto* self = static_cast<FakeClock*>(ctx);
    ++self->reads;
    self->t += self->step;
    return self->t;
  }
};

TEST(StageTiming, OffByDefaultAndTouchesNothing) {
  const StageClock off;
  EXPECT_FALSE(off.enabled());
  StageTimings timings;
  { ScopedStageTimer t(off, &timings, StageId::kCfar); }
  EXPECT_EQ(timings.total_ticks(), 0u);
  EXPECT_EQ(timings.calls_of(StageId::kCfar), 0u);
}

TEST(StageTiming, AccumulatesTicksAndCallsPerStage) {
  FakeClock fake;
  const StageClock clock{&FakeClock::now, &fake};
  StageTimings timings;
  for (int i = 0; i < 3; ++i) {
    ScopedStageTimer t(clock, &timings, StageId::kPredict);
  }
  {
    ScopedStageTimer outer(clock, &timings, StageId::kCluster);  // start read: +7
    fake.step = 100;
    ScopedStageTimer inner(clock, &timings, StageId::kFeatures);  // start read: +100
  }  // inner end: +100 -> inner 100 ticks; outer end: +100 -> outer 3 * 100 ticks
  EXPECT_EQ(timings.calls_of(StageId::kPredict), 3u);
  EXPECT_EQ(timings.ticks_of(StageId::kPredict), 3u * 7u);
  EXPECT_EQ(timings.ticks_of(StageId::kFeatures), 100u);
  EXPECT_EQ(timings.ticks_of(StageId::kCluster), 300u);
  EXPECT_EQ(timings.ticks_of(StageId::kUpdate), 0u);
  EXPECT_EQ(timings.total_ticks(), 21u + 100u + 300u);
  EXPECT_EQ(fake.reads, 10);
  timings.clear();
  EXPECT_EQ(timings.total_ticks(), 0u);
  EXPECT_EQ(timings.calls_of(StageId::kPredict), 0u);
}

TEST(StageTiming, NullTimingsDisablesEvenWithAClock) {
  FakeClock fake;
  const StageClock clock{&FakeClock::now, &fake};
  { ScopedStageTimer t(clock, nullptr, StageId::kAngle); }
  EXPECT_EQ(fake.reads, 0);
}

TEST(StageTiming, WrappingTickSourceStillGivesTheDifference) {
  FakeClock fake;
  fake.t = UINT64_MAX - 3;  // the end read wraps past zero
  fake.step = 5;
  const StageClock clock{&FakeClock::now, &fake};
  StageTimings timings;
  { ScopedStageTimer t(clock, &timings, StageId::kManage); }
  EXPECT_EQ(timings.ticks_of(StageId::kManage), 5u);
}

TEST(StageTiming, SteadyClockIsMonotonicAndAllocationFree) {
  const StageClock clock = steady_stage_clock();
  ASSERT_TRUE(clock.enabled());
  StageTimings timings;
  test::AllocationScope scope;
  for (int i = 0; i < 100; ++i) {
    ScopedStageTimer t(clock, &timings, StageId::kRangeFft);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(timings.calls_of(StageId::kRangeFft), 100u);
  const std::uint64_t a = steady_clock_ns(nullptr);
  const std::uint64_t b = steady_clock_ns(nullptr);
  EXPECT_LE(a, b);
}

TEST(StageTiming, EveryStageHasADistinctName) {
  for (std::size_t i = 0; i < kNumStages; ++i) {
    const char* a = stage_name(static_cast<StageId>(i));
    EXPECT_STRNE(a, "unknown");
    for (std::size_t j = i + 1; j < kNumStages; ++j)
      EXPECT_STRNE(a, stage_name(static_cast<StageId>(j)));
  }
  EXPECT_STREQ(stage_name(StageId::kCfar), "cfar");
  EXPECT_STREQ(stage_name(StageId::kCount), "unknown");
}

}  // namespace
}  // namespace fmcwtrack
