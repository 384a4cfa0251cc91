// PerceptionChain from plots: clustering + tracking per frame, allocation-free after configure().
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/chain.hpp"

namespace fmcwtrack {
namespace {

// Plots of `targets` moving objects (3-6 plots each within 0.4 m) plus uniform false alarms.
std::vector<Plot> frame(std::mt19937& rng, int targets, int false_alarms, double t) {
  std::vector<Plot> plots;
  std::normal_distribution<float> n(0.0f, 0.1f);
  std::uniform_real_distribution<float> ux(-30.0f, 30.0f), uy(2.0f, 50.0f), uv(-8.0f, 8.0f);
  for (int i = 0; i < targets; ++i) {
    const float x = -25.0f + 50.0f * static_cast<float>(i) / static_cast<float>(targets) +
                    1.0f * static_cast<float>(t);
    const float y = 5.0f + static_cast<float>((i * 13) % 40);
    const float vr = 1.0f * std::sin(std::atan2(x, y));
    const int k = 3 + static_cast<int>(rng() % 4);
    for (int j = 0; j < k; ++j) plots.push_back(Plot{x + n(rng), y + n(rng), 20.0f, vr});
  }
  for (int i = 0; i < false_alarms; ++i) plots.push_back(Plot{ux(rng), uy(rng), 10.0f, uv(rng)});
  return plots;
}

TEST(PlotChain, ClustersAndTracksWithoutAllocating) {
  ClusterCapacity cc;
  cc.max_plots = 1024;
  cc.max_clusters = 256;
  TrackerCapacity tc;
  tc.max_clusters = 256;
  ChainConfig cfg;
  cfg.cluster_capacity = cc;
  cfg.track_capacity = tc;
  PerceptionChain pipe;
  ASSERT_TRUE(pipe.configure(cfg).is_ok());
  TrackFrame out;
  pipe.make_frame(&out);
  std::mt19937 rng(9);
  std::vector<std::vector<Plot>> frames;
  for (int k = 0; k < 40; ++k) frames.push_back(frame(rng, 20, 8, 0.05 * k));
  fmcwtrack::test::AllocationScope scope;
  for (int k = 0; k < 40; ++k) {
    const auto& f = frames[static_cast<std::size_t>(k)];
    ASSERT_TRUE(pipe.step(f.data(), f.size(), 0.05 * k, nullptr, &out).is_ok());
  }
  EXPECT_EQ(scope.allocations(), 0u);
  std::size_t confirmed = 0;
  for (const TrackRecord& r : out.tracks) confirmed += r.status != TrackStatus::kTentative;
  EXPECT_EQ(confirmed, 20u);
  EXPECT_GE(pipe.clusters().features.size(), 20u);
}

TEST(PlotChain, RejectsUseBeforeConfigureAndBadTime) {
  PerceptionChain pipe;
  TrackFrame out;
  out.configure(TrackerCapacity());
  EXPECT_EQ(pipe.step(nullptr, 0, 0.0, nullptr, &out).code(), StatusCode::kNotConfigured);
  ASSERT_TRUE(pipe.configure(ChainConfig()).is_ok());
  ASSERT_TRUE(pipe.step(nullptr, 0, 1.0, nullptr, &out).is_ok());
  EXPECT_STREQ(pipe.step(nullptr, 0, 1.0, nullptr, &out).field(), "time_s");
}

}  // namespace
}  // namespace fmcwtrack
