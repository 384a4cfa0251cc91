#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/cluster/dbscan.hpp"
#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/cluster/grid_index.hpp"

namespace fmcwtrack {
namespace {

ClusterParams standard(float eps, int min_pts) {
  ClusterParams p;
  p.mode = ClusterMode::kStandard;
  p.eps_m = eps;
  p.min_pts = min_pts;  // velocity_scale_s unset: plain DBSCAN on (x, y)
  return p;
}

struct Result {
  std::vector<std::int32_t> labels;
  std::vector<ClusterFeatures> features;
  ClusterStats stats;
};

Result cluster_plots(const std::vector<Plot>& plots, const ClusterParams& params,
                     ClusterCapacity cap = ClusterCapacity{}) {
  Clusterer c;
  EXPECT_TRUE(c.configure(cap, params).is_ok());
  ClusterFrame f;
  f.reserve(cap);
  EXPECT_TRUE(c.process(plots.data(), plots.size(), &f).is_ok());
  return Result{
      {f.labels.begin(), f.labels.end()}, {f.features.begin(), f.features.end()}, f.stats};
}

// Two targets 0.8 m apart (each 3 plots), radial velocities 2 m/s apart.
std::vector<Plot> two_targets() {
  std::vector<Plot> p;
  for (int i = 0; i < 3; ++i)
    p.push_back({0.0f + 0.2f * static_cast<float>(i), 10.0f, 20.0f, 1.0f});
  for (int i = 0; i < 3; ++i)
    p.push_back({1.2f + 0.2f * static_cast<float>(i), 10.0f, 20.0f, 3.0f});
  return p;
}

TEST(Cluster, TwoTargetsStandardMergesPaperSeparates) {
  const auto plots = two_targets();  // gap between targets: 1.2 - 0.4 = 0.8 m
  const Result s = cluster_plots(plots, standard(1.0f, 3));
  EXPECT_EQ(s.stats.clusters, 1u);
  for (auto l : s.labels) EXPECT_EQ(l, 0);
  ClusterParams paper;
  paper.eps_m = 1.0f;
  paper.min_pts = 3;
  const Result v = cluster_plots(plots, paper);
  ASSERT_EQ(v.stats.clusters, 2u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(v.labels[i], 0);
  for (int i = 3; i < 6; ++i) EXPECT_EQ(v.labels[i], 1);
  EXPECT_NEAR(v.features[0].vr_mps, 1.0f, 1e-6);
  EXPECT_NEAR(v.features[1].vr_mps, 3.0f, 1e-6);
}

TEST(Cluster, StrongTwoPlotObstacleSurvivesOnlyInPaperMode) {
  std::vector<Plot> plots;
  // A dense weak target (5 plots at 10 dB) and a 2-plot strong obstacle (30 dB) far away.
  for (int i = 0; i < 5; ++i) plots.push_back({0.1f * static_cast<float>(i), 8.0f, 10.0f, 0.5f});
  plots.push_back({5.0f, 12.0f, 30.0f, 0.0f});
  plots.push_back({5.3f, 12.0f, 31.0f, 0.0f});
  plots.push_back({-6.0f, 20.0f, 5.0f, 0.0f});  // an isolated weak plot: noise in both
  const Result s = cluster_plots(plots, standard(1.0f, 3));
  EXPECT_EQ(s.stats.clusters, 1u);
  EXPECT_EQ(s.labels[5], -1);
  EXPECT_EQ(s.labels[6], -1);
  EXPECT_EQ(s.labels[7], -1);
  ClusterParams paper;
  const Result v = cluster_plots(plots, paper);
  ASSERT_EQ(v.stats.clusters, 2u);
  EXPECT_EQ(v.labels[5], 1);
  EXPECT_EQ(v.labels[6], 1);
  EXPECT_EQ(v.labels[7], -1);
  EXPECT_EQ(v.features[1].count, 2);
  // A single strong plot is dissolved by min_strong_cluster_size = 2, kept with 1 (the default).
  paper.min_strong_cluster_size = 2;
  plots.resize(6);
  EXPECT_EQ(cluster_plots(plots, paper).stats.clusters, 1u);
  EXPECT_EQ(cluster_plots(plots, paper).stats.dissolved_clusters, 1u);
  paper.min_strong_cluster_size = 1;
  EXPECT_EQ(cluster_plots(plots, paper).stats.clusters, 2u);
}

TEST(Cluster, EmptyFrameGivesNoClusters) {
  Clusterer c;
  ASSERT_TRUE(c.configure({}, {}).is_ok());
  ClusterFrame f;
  f.reserve({});
  ASSERT_TRUE(c.process(nullptr, 0, &f).is_ok());
  EXPECT_EQ(f.labels.size(), 0u);
  EXPECT_EQ(f.features.size(), 0u);
  EXPECT_EQ(f.stats.clusters, 0u);
}

TEST(Cluster, ConfigureRejectsBadParamsNamingTheField) {
  struct Case {
    const char* field;
    void (*mutate)(ClusterParams*);
  };
  const Case cases[] = {
      {"eps_m", [](ClusterParams* p) { p->eps_m = 0.0f; }},
      {"eps_m", [](ClusterParams* p) { p->eps_m = -1.0f; }},
      {"eps_m", [](ClusterParams* p) { p->eps_m = std::numeric_limits<float>::quiet_NaN(); }},
      {"min_pts", [](ClusterParams* p) { p->min_pts = 0; }},
      {"amplitude_threshold_db", [](ClusterParams* p) { p->amplitude_threshold_db = -1.0f; }},
      {"velocity_threshold_mps", [](ClusterParams* p) { p->velocity_threshold_mps = -0.5f; }},
      {"velocity_threshold_mps", [](ClusterParams* p) { p->velocity_threshold_mps = 0.0f; }},
      {"min_strong_cluster_size", [](ClusterParams* p) { p->min_strong_cluster_size = 0; }},
      {"velocity_scale_s", [](ClusterParams* p) { p->velocity_scale_s = -1.0f; }},
      {"min_box_range_m", [](ClusterParams* p) { p->min_box_range_m = -0.1f; }},
      {"min_box_azimuth_rad", [](ClusterParams* p) { p->min_box_azimuth_rad = -0.1f; }},
  };
  for (const auto& cs : cases) {
    ClusterParams p;
    cs.mutate(&p);
    Clusterer c;
    const Status s = c.configure({}, p);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << cs.field;
    EXPECT_STREQ(s.field(), cs.field);
    EXPECT_FALSE(c.configured());
  }
  Clusterer c;
  EXPECT_STREQ(c.configure({0, 10}, {}).field(), "max_plots");
  EXPECT_STREQ(c.configure({10, 0}, {}).field(), "max_clusters");
  // Zero gates are fine in standard mode, where they are unused.
  ClusterParams z = standard(1.0f, 3);
  z.velocity_threshold_mps = 0.0f;
  EXPECT_TRUE(c.configure({}, z).is_ok());
}

TEST(Cluster, ProcessChecksStateAndOutput) {
  Clusterer c;
  ClusterFrame f;
  f.reserve({});
  Plot p{};
  EXPECT_EQ(c.process(&p, 1, &f).code(), StatusCode::kNotConfigured);
  ASSERT_TRUE(c.configure({}, {}).is_ok());
  ClusterFrame small;
  small.reserve({10, 10});
  EXPECT_STREQ(c.process(&p, 1, &small).field(), "out");
  EXPECT_STREQ(c.process(nullptr, 1, &f).field(), "plots");
}

TEST(Cluster, NonFinitePlotsAreSkippedAndCounted) {
  auto plots = two_targets();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  plots.push_back({nan, 10.0f, 20.0f, 1.0f});
  plots.push_back({0.1f, inf, 20.0f, 1.0f});
  plots.push_back({0.1f, 10.0f, nan, 1.0f});
  plots.push_back({0.1f, 10.0f, 20.0f, -inf});
  const Result r = cluster_plots(plots, ClusterParams{});
  EXPECT_EQ(r.stats.skipped_nonfinite, 4u);
  EXPECT_EQ(r.stats.processed_plots, 6u);
  EXPECT_EQ(r.stats.clusters, 2u);
  for (int i = 6; i < 10; ++i) EXPECT_EQ(r.labels[i], -1);
  EXPECT_EQ(r.features[0].count, 3);
  EXPECT_FLOAT_EQ(r.stats.mean_amplitude_db, 20.0f);
}

TEST(Cluster, PlotOverflowIsFlaggedNeverOverrun) {
  std::vector<Plot> plots;
  for (int i = 0; i < 50; ++i) plots.push_back({0.05f * static_cast<float>(i), 5.0f, 10.0f, 0.0f});
  const ClusterCapacity cap{20, 4};
  const Result r = cluster_plots(plots, standard(0.5f, 2), cap);
  EXPECT_TRUE(r.stats.plot_overflow);
  EXPECT_EQ(r.stats.plots_dropped, 30u);
  EXPECT_EQ(r.labels.size(), 20u);
  ASSERT_EQ(r.features.size(), 1u);
  EXPECT_EQ(r.features[0].count, 20);
}

TEST(Cluster, ClusterOverflowIsFlaggedAndDroppedClustersAreNoise) {
  std::vector<Plot> plots;
  for (int k = 0; k < 10; ++k)
    for (int i = 0; i < 3; ++i)
      plots.push_back(
          {5.0f * static_cast<float>(k) + 0.1f * static_cast<float>(i), 5.0f, 10.0f, 0.0f});
  const Result r = cluster_plots(plots, standard(0.5f, 2), ClusterCapacity{100, 4});
  EXPECT_TRUE(r.stats.cluster_overflow);
  EXPECT_EQ(r.stats.clusters, 4u);
  EXPECT_EQ(r.stats.clusters_dropped, 6u);
  EXPECT_EQ(r.stats.plots_in_dropped_clusters, 18u);
  EXPECT_EQ(r.features.size(), 4u);
  for (std::size_t i = 0; i < plots.size(); ++i)
    EXPECT_EQ(r.labels[i], i < 12 ? static_cast<std::int32_t>(i / 3) : -1);
}

std::vector<Plot> random_scene(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<Plot> plots;
  const int blobs = std::max(1, n / 20);
  const float side = std::sqrt(static_cast<float>(n)) * 1.5f;
  while (static_cast<int>(plots.size()) < n) {
    const float cx = u(rng) * side - side / 2, cy = 2.0f + u(rng) * side;
    const float cv = g(rng) * 5.0f, ca = 10.0f + 20.0f * u(rng);
    const int k = static_cast<int>(3 + u(rng) * 25);
    for (int i = 0; i < k && static_cast<int>(plots.size()) < n; ++i)
      plots.push_back(
          {cx + 0.3f * g(rng), cy + 0.3f * g(rng), ca + 3.0f * g(rng), cv + 0.2f * g(rng)});
    if (u(rng) < 0.5f)
      plots.push_back(
          {u(rng) * side - side / 2, u(rng) * side, 5.0f + 20.0f * u(rng), g(rng) * 5.0f});
  }
  (void)blobs;
  plots.resize(static_cast<std::size_t>(n));
  return plots;
}

// Independent O(n^2) DBSCAN (sklearn's order: clusters found from the lowest-index core point,
// border points to the first cluster that reaches them). Only core-point partitions and
// unambiguous border points are compared.
std::vector<int> brute_dbscan(const std::vector<Plot>& p, double eps, int min_pts,
                              std::vector<bool>* core) {
  const std::size_t n = p.size();
  auto near = [&](std::size_t i, std::size_t j) {
    const double dx = double(p[i].x_m) - p[j].x_m, dy = double(p[i].y_m) - p[j].y_m;
    return dx * dx + dy * dy <= eps * eps;
  };
  core->assign(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    int c = 0;
    for (std::size_t j = 0; j < n; ++j) c += near(i, j);
    (*core)[i] = c >= min_pts;
  }
  std::vector<int> lab(n, -1);
  int k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(*core)[i] || lab[i] >= 0) continue;
    std::vector<std::size_t> st{i};
    lab[i] = k;
    while (!st.empty()) {
      const std::size_t a = st.back();
      st.pop_back();
      for (std::size_t j = 0; j < n; ++j) {
        if (lab[j] >= 0 || !near(a, j)) continue;
        lab[j] = k;
        if ((*core)[j]) st.push_back(j);
      }
    }
    ++k;
  }
  return lab;
}

TEST(Cluster, StandardModeMatchesBruteForceDbscan) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const auto plots = random_scene(rng, 300);
    std::vector<bool> core;
    const auto ref = brute_dbscan(plots, 0.7, 4, &core);
    const Result r = cluster_plots(plots, standard(0.7f, 4));
    std::map<int, int> fwd, back;
    for (std::size_t i = 0; i < plots.size(); ++i) {
      if (!core[i]) {
        EXPECT_EQ(ref[i] < 0, r.labels[i] < 0) << i;
        continue;
      }
      ASSERT_GE(r.labels[i], 0);
      auto f = fwd.emplace(ref[i], r.labels[i]).first;
      auto b = back.emplace(r.labels[i], ref[i]).first;
      EXPECT_EQ(f->second, r.labels[i]);
      EXPECT_EQ(b->second, ref[i]);
    }
  }
}

TEST(Cluster, PermutationChangesLabelsNotPartition) {
  std::mt19937 rng(11);
  for (GateReference g : {GateReference::kReaching, GateReference::kSeed}) {
    for (int trial = 0; trial < 10; ++trial) {
      auto plots = random_scene(rng, 400);
      ClusterParams p;
      p.gate_reference = g;
      const Result a = cluster_plots(plots, p);
      std::vector<std::size_t> perm(plots.size());
      for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
      std::shuffle(perm.begin(), perm.end(), rng);
      std::vector<Plot> shuffled(plots.size());
      for (std::size_t i = 0; i < perm.size(); ++i) shuffled[i] = plots[perm[i]];
      const Result b = cluster_plots(shuffled, p);
      std::map<int, int> m;
      for (std::size_t i = 0; i < perm.size(); ++i) {
        const int la = a.labels[perm[i]], lb = b.labels[i];
        ASSERT_EQ(la < 0, lb < 0);
        if (la < 0) continue;
        auto it = m.emplace(la, lb).first;
        ASSERT_EQ(it->second, lb);
      }
      EXPECT_EQ(a.stats.clusters, b.stats.clusters);
    }
  }
}

TEST(Cluster, HostileValuesKeepLabelsAndFeaturesConsistent) {
  std::mt19937 rng(17);
  const float specials[] = {0.0f,
                            -0.0f,
                            1e-40f,
                            1e30f,
                            -1e30f,
                            3.4e38f,
                            std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            0.5f,
                            1.0f};
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Plot> plots(200);
    for (auto& p : plots) {
      float* f[4] = {&p.x_m, &p.y_m, &p.amplitude_db, &p.velocity_mps};
      for (float* v : f) *v = pick(rng) < 3 ? specials[pick(rng)] : u(rng);
    }
    ClusterParams params;
    params.min_strong_cluster_size = 1 + trial % 2;
    params.gate_reference = trial % 3 == 0 ? GateReference::kSeed : GateReference::kReaching;
    const Result r = cluster_plots(plots, params, ClusterCapacity{200, 16});
    std::vector<int> counts(r.features.size(), 0);
    for (auto l : r.labels) {
      ASSERT_GE(l, -1);
      ASSERT_LT(l, static_cast<int>(r.features.size()));
      if (l >= 0) ++counts[static_cast<std::size_t>(l)];
    }
    for (std::size_t k = 0; k < counts.size(); ++k) EXPECT_EQ(counts[k], r.features[k].count);
    EXPECT_EQ(r.stats.processed_plots + r.stats.skipped_nonfinite, plots.size());
  }
}

TEST(Cluster, HugeVelocityScaleKeepsEveryPlotInItsOwnNeighbourhood) {
  ClusterParams p = standard(1.0f, 1);
  p.velocity_scale_s = 1e30f;  // alpha * V overflows float for |V| >= ~340
  const std::vector<Plot> plots = {{0.0f, 5.0f, 10.0f, 1e10f}, {0.1f, 5.0f, 10.0f, -1e10f}};
  const Result r = cluster_plots(plots, p);
  EXPECT_EQ(r.stats.core_plots, 2u);  // min_pts = 1: each plot is its own neighbour
  EXPECT_EQ(r.stats.clusters, 2u);
}

TEST(Cluster, SameInputGivesBitIdenticalOutput) {
  std::mt19937 rng(5);
  const auto plots = random_scene(rng, 1000);
  const Result a = cluster_plots(plots, ClusterParams{}), b = cluster_plots(plots, ClusterParams{});
  EXPECT_EQ(a.labels, b.labels);
  ASSERT_EQ(a.features.size(), b.features.size());
  EXPECT_EQ(0, std::memcmp(a.features.data(), b.features.data(),
                           a.features.size() * sizeof(ClusterFeatures)));
}

TEST(Cluster, NoHeapAllocationInProcess) {
  std::mt19937 rng(9);
  std::vector<std::vector<Plot>> frames;
  for (int f = 0; f < 40; ++f) frames.push_back(random_scene(rng, 50 + 97 * f));
  frames.push_back({});
  const ClusterCapacity cap{4096, 512};
  ClusterParams seed;
  seed.gate_reference = GateReference::kSeed;
  ClusterParams scaled = standard(1.0f, 3);
  scaled.velocity_scale_s = 0.5f;
  for (const ClusterParams& params : {ClusterParams{}, standard(1.0f, 3), seed, scaled}) {
    Clusterer c;
    ASSERT_TRUE(c.configure(cap, params).is_ok());
    ClusterFrame out;
    out.reserve(cap);
    std::size_t clusters = 0;
    fmcwtrack::test::AllocationScope scope;
    for (int rep = 0; rep < 3; ++rep) {
      for (const auto& fr : frames) {
        const Status s = c.process(fr.data(), fr.size(), &out);
        ASSERT_TRUE(s.is_ok());
        clusters += out.stats.clusters;
      }
    }
    EXPECT_EQ(scope.allocations(), 0u);
    EXPECT_GT(clusters, 0u);
  }
}

TEST(Features, MatchHandComputedValues) {
  const std::vector<Plot> plots = {
      {1.0f, 10.0f, 20.0f, 1.0f}, {2.0f, 11.0f, 24.0f, 2.0f}, {3.0f, 13.0f, 22.0f, 6.0f}};
  const FeatureParams none{0.0f, 0.0f};
  const ClusterFeatures f = compute_features(plots.data(), plots.size(), none);
  EXPECT_FLOAT_EQ(f.px_m, 2.0f);
  EXPECT_FLOAT_EQ(f.py_m, 34.0f / 3.0f);
  EXPECT_FLOAT_EQ(f.vr_mps, 3.0f);
  EXPECT_FLOAT_EQ(f.amplitude_db, 22.0f);
  EXPECT_FLOAT_EQ(f.bx_min_m, 1.0f);
  EXPECT_FLOAT_EQ(f.bx_max_m, 3.0f);
  EXPECT_FLOAT_EQ(f.by_min_m, 10.0f);
  EXPECT_FLOAT_EQ(f.by_max_m, 13.0f);
  EXPECT_FLOAT_EQ(f.area_m2, 6.0f);
  EXPECT_EQ(f.count, 3);
  EXPECT_FLOAT_EQ(f.range_m, std::hypot(2.0f, 34.0f / 3.0f));
  EXPECT_FLOAT_EQ(f.azimuth_rad, std::atan2(2.0f, 34.0f / 3.0f));
}

TEST(Features, SinglePlotGetsTheResolutionCellBox) {
  const FeatureParams fp{0.24f, 0.03f};
  // On boresight at 20 m: 0.24 m deep, 20 * 0.03 = 0.6 m wide.
  Plot p{0.0f, 20.0f, 10.0f, 0.0f};
  ClusterFeatures f = compute_features(&p, 1, fp);
  EXPECT_NEAR(f.bx_max_m - f.bx_min_m, 0.6f, 1e-5);
  EXPECT_NEAR(f.by_max_m - f.by_min_m, 0.24f, 1e-5);
  EXPECT_NEAR(f.bx_min_m, -0.3f, 1e-5);
  EXPECT_NEAR(f.area_m2, 0.6f * 0.24f, 1e-5);
  // At 90 deg the axes swap.
  p = {20.0f, 0.0f, 10.0f, 0.0f};
  f = compute_features(&p, 1, fp);
  EXPECT_NEAR(f.bx_max_m - f.bx_min_m, 0.24f, 1e-5);
  EXPECT_NEAR(f.by_max_m - f.by_min_m, 0.6f, 1e-5);
  // A large cluster keeps its own box.
  const std::vector<Plot> big = {{-1.0f, 19.0f, 0, 0}, {1.0f, 21.0f, 0, 0}};
  f = compute_features(big.data(), big.size(), fp);
  EXPECT_FLOAT_EQ(f.bx_min_m, -1.0f);
  EXPECT_FLOAT_EQ(f.by_max_m, 21.0f);
  EXPECT_FLOAT_EQ(f.area_m2, 4.0f);
}

void check_grid_finds_all_pairs(const std::vector<double>& x, const std::vector<double>& y,
                                double r, bool expect_dense) {
  GridIndex g;
  ASSERT_TRUE(g.configure(x.size()).is_ok());
  std::vector<Plot> pts(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    pts[i] = Plot{static_cast<float>(x[i]), static_cast<float>(y[i]), 0.0f, 0.0f};
  ASSERT_TRUE(g.build(pts.data(), pts.size(), r * (1.0 + GridIndex::kCellMargin)));
  EXPECT_EQ(g.dense(), expect_dense);
  for (std::uint32_t i = 0; i < x.size(); ++i) {
    std::set<std::uint32_t> found;
    std::uint32_t b[GridIndex::kMaxRuns], e[GridIndex::kMaxRuns];
    const int runs = g.neighbour_runs(g.position()[i], b, e);
    for (int k = 0; k < runs; ++k)
      for (std::uint32_t t = b[k]; t < e[k]; ++t) found.insert(g.order()[t]);
    for (std::uint32_t j = 0; j < x.size(); ++j) {
      const double dx = double(pts[i].x_m) - pts[j].x_m, dy = double(pts[i].y_m) - pts[j].y_m;
      if (dx * dx + dy * dy <= r * r) {
        EXPECT_TRUE(found.count(j)) << i << " " << j;
      }
    }
  }
  EXPECT_FALSE(g.build(pts.data(), pts.size() + 1, r));
}

TEST(GridIndex, FindsEveryPairWithinRadiusDenseAndHashed) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::vector<double> x(500), y(500);
  for (int i = 0; i < 500; ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  for (auto* v : {&x, &y})
    for (auto& e : *v) e = std::round(e * 64.0) / 64.0;  // float-exact lattice
  x[1] = x[0] + 0.5;                                     // exact-distance ties along the axes
  y[1] = y[0];
  x[3] = x[2];
  y[3] = y[2] - 0.5;
  check_grid_finds_all_pairs(x, y, 0.5, true);
  x[4] = 1e6;  // one far outlier: the bounding box is too large for a dense grid
  x[5] = 1e6 + 0.25;
  y[5] = y[4];
  check_grid_finds_all_pairs(x, y, 0.5, false);
  x[6] = 1e30;  // beyond the clamp
  x[7] = -1e30;
  check_grid_finds_all_pairs(x, y, 0.5, false);
}

TEST(Cluster, DenseAndHashedGridsGiveTheSameClusters) {
  std::mt19937 rng(21);
  auto plots = random_scene(rng, 800);
  const Result a = cluster_plots(plots, ClusterParams{});
  plots.push_back({5e6f, 5e6f, 1.0f, 0.0f});  // forces the hashed layout
  const Result b = cluster_plots(plots, ClusterParams{});
  ASSERT_EQ(b.labels.size(), a.labels.size() + 1);
  EXPECT_EQ(b.labels.back(), -1);
  EXPECT_TRUE(std::equal(a.labels.begin(), a.labels.end(), b.labels.begin()));
  EXPECT_EQ(a.stats.clusters, b.stats.clusters);
}

TEST(Cluster, VelocityScaleDefaultsPerModeAndAppliesWhenSet) {
  ClusterParams p;
  EXPECT_FALSE(p.velocity_scale_s.has_value());
  EXPECT_EQ(p.effective_velocity_scale_s(), kPaperVelocityScaleS);
  p.mode = ClusterMode::kStandard;
  EXPECT_EQ(p.effective_velocity_scale_s(), 0.0f);  // plain DBSCAN on (x, y)
  p.velocity_scale_s = 0.5f;
  EXPECT_EQ(p.effective_velocity_scale_s(), 0.5f);
  p.mode = ClusterMode::kPaper;
  EXPECT_EQ(p.effective_velocity_scale_s(), 0.5f);
  p.velocity_scale_s = 0.0f;
  EXPECT_EQ(p.effective_velocity_scale_s(), 0.0f);
}

}  // namespace
}  // namespace fmcwtrack
