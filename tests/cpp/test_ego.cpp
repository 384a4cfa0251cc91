#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/core/units_and_frames.hpp"
#include "fmcwtrack/ego/ego_motion.hpp"
#include "fmcwtrack/ego/ego_pipeline.hpp"
#include "fmcwtrack/ego/moving_flag.hpp"
#include "fmcwtrack/ego/world_frame.hpp"
#include "fmcwtrack/pipeline.hpp"

namespace fmcwtrack {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// A small point-level scene seen by a radar moving at (vx, vy): static plots over the field of
// view, a few moving plots and false alarms, with the noise of the issue (sigma_v 0.06 m/s,
// sigma_az 1.2 deg, sigma_r 0.06 m). Returns plots; `is_static` marks the static ones.
struct Scene {
  std::vector<Plot> plots;
  std::vector<bool> is_static;
};

Scene make_frame(std::mt19937& rng, float vx, float vy, int n_static, int n_moving, int n_false,
                 float fov_rad = 1.05f) {
  std::uniform_real_distribution<float> az_u(-fov_rad, fov_rad);
  std::uniform_real_distribution<float> r_u(2.0f, 40.0f);
  std::uniform_real_distribution<float> v_u(-12.0f, 12.0f);
  std::normal_distribution<float> nv(0.0f, 0.06f);
  std::normal_distribution<float> naz(0.0f, 1.2f * static_cast<float>(kPi) / 180.0f);
  std::normal_distribution<float> nr(0.0f, 0.06f);
  std::uniform_real_distribution<float> dir_u(-3.1416f, 3.1416f);
  std::uniform_real_distribution<float> speed_u(1.0f, 6.0f);
  Scene s;
  auto add = [&](float r, float az, float vr, bool st) {
    const float azm = az + naz(rng);
    const float rm = r + nr(rng);
    Plot p;
    p.x_m = rm * std::sin(azm);
    p.y_m = rm * std::cos(azm);
    p.amplitude_db = 20.0f;
    p.velocity_mps = vr + nv(rng);
    s.plots.push_back(p);
    s.is_static.push_back(st);
  };
  for (int i = 0; i < n_static; ++i) {
    const float az = az_u(rng);
    add(r_u(rng), az, static_radial_velocity(vx, vy, az), true);
  }
  for (int i = 0; i < n_moving; ++i) {
    // A target moving over the ground with speed in [1, 6] m/s in a random direction.
    const float az = az_u(rng);
    const float dir = dir_u(rng);
    const float sp = speed_u(rng);
    const float vt_x = sp * std::sin(dir);
    const float vt_y = sp * std::cos(dir);
    // Radial velocity of a moving target: (v_target - v_ego) . LOS.
    const float vr = (vt_x - vx) * std::sin(az) + (vt_y - vy) * std::cos(az);
    add(r_u(rng), az, vr, false);
  }
  for (int i = 0; i < n_false; ++i) add(r_u(rng), az_u(rng), v_u(rng), false);
  return s;
}

// ---------------------------------------------------------------- static separation

TEST(StaticSeparation, StaticRadarLeavesVelocitiesBitIdentical) {
  std::mt19937 rng(1);
  Scene s = make_frame(rng, 0.0f, 0.0f, 30, 5, 5);
  std::vector<Plot> plots = s.plots;
  StaticSeparator sep;
  ASSERT_TRUE(sep.configure({}).is_ok());
  std::vector<std::uint8_t> mask(plots.size(), 9);
  ASSERT_TRUE(sep.process(EgoMotion{}, plots.data(), plots.size(), mask.data(), nullptr).is_ok());
  for (std::size_t i = 0; i < plots.size(); ++i) {
    EXPECT_EQ(plots[i].velocity_mps, s.plots[i].velocity_mps);
    EXPECT_EQ(plots[i].x_m, s.plots[i].x_m);
    EXPECT_EQ(mask[i], std::fabs(s.plots[i].velocity_mps) > 0.25f ? 1 : 0);
  }
}

TEST(StaticSeparation, CompensatesWithEq11AndThresholdsWithEq12) {
  StaticSeparator::Params p;
  p.delta_v0_mps = 0.2f;
  p.delta_v_per_speed = 0.02f;
  p.delta_v_per_tangential = 0.05f;
  StaticSeparator sep;
  ASSERT_TRUE(sep.configure(p).is_ok());
  const EgoMotion ego{1.0f, 5.0f, 0.3f};
  const float az = 0.4f;
  const float r = 10.0f;
  const float v_static = static_radial_velocity(ego.vx_mps, ego.vy_mps, az);
  // Hand-derived threshold: 0.2 + 0.02*|v| + 0.05*|vx cos az - vy sin az|.
  const float thr = 0.2f + 0.02f * std::hypot(1.0f, 5.0f) +
                    0.05f * std::fabs(1.0f * std::cos(az) - 5.0f * std::sin(az));
  EXPECT_NEAR(sep.threshold_mps(ego, r * std::sin(az), r * std::cos(az)), thr, 1e-6f);
  std::vector<Plot> plots(3);
  const float offsets[3] = {0.0f, thr * 0.9f, -thr * 1.1f};
  for (int i = 0; i < 3; ++i) {
    plots[i].x_m = r * std::sin(az);
    plots[i].y_m = r * std::cos(az);
    plots[i].velocity_mps = v_static + offsets[i];
  }
  std::uint8_t mask[3];
  SeparationStats st;
  ASSERT_TRUE(sep.process(ego, plots.data(), 3, mask, &st).is_ok());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(plots[i].velocity_mps, offsets[i], 1e-5f);
  EXPECT_EQ(mask[0], 0);
  EXPECT_EQ(mask[1], 0);
  EXPECT_EQ(mask[2], 1);
  EXPECT_EQ(st.moving, 1u);
  EXPECT_EQ(st.plots, 3u);
}

TEST(StaticSeparation, ClassifiesSimulatedScene) {
  std::mt19937 rng(2);
  StaticSeparator sep;
  ASSERT_TRUE(sep.configure({}).is_ok());
  int static_ok = 0, static_n = 0;
  for (int f = 0; f < 200; ++f) {
    Scene s = make_frame(rng, 0.3f, 5.0f, 20, 0, 0);
    std::vector<std::uint8_t> mask(s.plots.size());
    ASSERT_TRUE(
        sep.process({0.3f, 5.0f, 0.0f}, s.plots.data(), s.plots.size(), mask.data(), nullptr)
            .is_ok());
    for (std::size_t i = 0; i < mask.size(); ++i) {
      ++static_n;
      static_ok += mask[i] == 0;
    }
  }
  EXPECT_GE(static_ok, static_cast<int>(0.98 * static_n));
}

TEST(StaticSeparation, NonFiniteIsSkippedAndCountedEgoRejected) {
  StaticSeparator sep;
  ASSERT_TRUE(sep.configure({}).is_ok());
  std::vector<Plot> plots(4);
  plots[0] = {kNaN, 1.0f, 10.0f, 1.0f};
  plots[1] = {1.0f, 5.0f, 10.0f, kInf};
  plots[2] = {0.0f, 0.0f, 10.0f, 3.0f};  // at the origin: no azimuth
  plots[3] = {0.0f, 5.0f, 10.0f, 3.0f};
  std::uint8_t mask[4] = {7, 7, 7, 7};
  SeparationStats st;
  ASSERT_TRUE(sep.process({0.0f, 5.0f, 0.0f}, plots.data(), 4, mask, &st).is_ok());
  EXPECT_EQ(st.skipped, 3u);
  EXPECT_EQ(mask[0], 0);
  EXPECT_EQ(mask[1], 0);
  EXPECT_EQ(mask[2], 0);
  EXPECT_TRUE(std::isinf(plots[1].velocity_mps));
  EXPECT_EQ(plots[2].velocity_mps, 3.0f);
  EXPECT_NEAR(plots[3].velocity_mps, 8.0f, 1e-6f);  // 3 - (-5)
  EXPECT_EQ(mask[3], 1);
  const Plot before = plots[3];
  const Status bad = sep.process({kNaN, 5.0f, 0.0f}, plots.data(), 4, mask, &st);
  EXPECT_FALSE(bad.is_ok());
  EXPECT_STREQ(bad.field(), "ego");
  EXPECT_EQ(plots[3].velocity_mps, before.velocity_mps);
}

TEST(StaticSeparation, ThresholdGrowsWithTheEgoEstimatesSigmaAlongTheLineOfSight) {
  StaticSeparator sep;
  ASSERT_TRUE(sep.configure({}).is_ok());
  const EgoMotion ego{0.0f, 5.0f, 0.0f};
  // Boresight: delta_v = 0.25 + 0.02 * 5 = 0.35; a compensated 0.4 m/s is moving ...
  auto run = [&](const EgoCovariance* cov) {
    Plot p[2];
    p[0].x_m = 0.0f;
    p[0].y_m = 10.0f;
    p[0].velocity_mps = -5.0f + 0.4f;
    p[1].x_m = 10.0f;  // to the side: sigma of vy does not project on its line of sight
    p[1].y_m = 0.0f;
    p[1].velocity_mps = 0.0f + 0.7f;  // delta_v = 0.35 + 0.05 * 5 = 0.6
    std::uint8_t m[2] = {9, 9};
    EXPECT_TRUE(sep.process(ego, cov, p, 2, m, nullptr).is_ok());
    EXPECT_NEAR(p[0].velocity_mps, 0.4f, 1e-5f);
    return std::make_pair(m[0], m[1]);
  };
  EXPECT_EQ(run(nullptr), std::make_pair(std::uint8_t{1}, std::uint8_t{1}));
  // ... but not when vy has a standard deviation of 0.1 m/s (3 sigma = 0.3 m/s more).
  const EgoCovariance cov{0.0f, 0.0f, 0.01f};
  EXPECT_EQ(run(&cov), std::make_pair(std::uint8_t{0}, std::uint8_t{1}));
  const EgoCovariance bad{std::nanf(""), 0.0f, 0.0f};
  Plot q;
  EXPECT_EQ(sep.process(ego, &bad, &q, 1, nullptr, nullptr).code(), StatusCode::kInvalidArgument);
}

TEST(StaticSeparation, ConfigureRejectsBadThresholds) {
  StaticSeparator sep;
  StaticSeparator::Params p;
  p.delta_v0_mps = -0.1f;
  EXPECT_STREQ(sep.configure(p).field(), "delta_v0_mps");
  p = {};
  p.delta_v_per_speed = kNaN;
  EXPECT_STREQ(sep.configure(p).field(), "delta_v_per_speed");
  p = {};
  p.delta_v_per_tangential = -1.0f;
  EXPECT_STREQ(sep.configure(p).field(), "delta_v_per_tangential");
  std::vector<Plot> plots(1);
  EXPECT_EQ(StaticSeparator().process({}, plots.data(), 1, nullptr, nullptr).code(),
            StatusCode::kNotConfigured);
}

// ---------------------------------------------------------------- ego velocity

EgoVelocityEstimator make_estimator(EgoVelocityEstimator::Params p = {}, std::size_t cap = 512) {
  EgoVelocityEstimator e;
  EgoVelocityEstimator::Config c;
  c.max_plots = cap;
  EXPECT_TRUE(e.configure(c, p).is_ok());
  return e;
}

TEST(EgoVelocity, ExactWithoutNoiseDespiteOutliers) {
  EgoVelocityEstimator e = make_estimator();
  std::vector<Plot> plots;
  const float vx = -0.7f, vy = 4.2f;
  for (int i = 0; i < 15; ++i) {
    const float az = -1.0f + 2.0f * static_cast<float>(i) / 14.0f;
    Plot p;
    p.x_m = 10.0f * std::sin(az);
    p.y_m = 10.0f * std::cos(az);
    p.velocity_mps = static_radial_velocity(vx, vy, az);
    plots.push_back(p);
  }
  for (int i = 0; i < 6; ++i) {  // outliers: gross velocities
    Plot p;
    p.x_m = static_cast<float>(i) - 2.0f;
    p.y_m = 12.0f;
    p.velocity_mps = 3.0f + static_cast<float>(i);
    plots.push_back(p);
  }
  EgoVelocityFit fit;
  ASSERT_TRUE(e.estimate(plots.data(), plots.size(), nullptr, &fit).is_ok());
  EXPECT_NEAR(fit.vx_mps, vx, 1e-4f);
  EXPECT_NEAR(fit.vy_mps, vy, 1e-4f);
  EXPECT_EQ(fit.inliers, 15);
  EXPECT_EQ(fit.used, 21);
  EXPECT_LT(fit.residual_rms_mps, 1e-4f);
  EXPECT_FALSE(fit.unreliable());
}

// The goal: error <= 0.1 m/s at 5 m/s with >= 10 static plots, with moving outliers and
// false alarms, noise sigma_v 0.06 m/s and sigma_az 1.2 deg. Measured per frame (no filter).
TEST(EgoVelocity, SimulatedDriveMeetsTheGoalPerFrame) {
  std::mt19937 rng(3);
  EgoVelocityEstimator e = make_estimator();
  std::vector<float> err;
  int unreliable = 0;
  for (int f = 0; f < 400; ++f) {
    const float vx = 0.2f * std::sin(0.01f * static_cast<float>(f));
    const float vy = 5.0f;
    Scene s = make_frame(rng, vx, vy, 10, 3, 5);
    EgoVelocityFit fit;
    ASSERT_TRUE(e.estimate(s.plots.data(), s.plots.size(), nullptr, &fit).is_ok());
    unreliable += fit.unreliable();
    err.push_back(std::hypot(fit.vx_mps - vx, fit.vy_mps - vy));
  }
  std::sort(err.begin(), err.end());
  const float median = err[err.size() / 2];
  const float p90 = err[err.size() * 9 / 10];
  std::printf(
      "ego fit, 10 static + 3 moving + 5 false alarms: median %.4f p90 %.4f m/s, "
      "unreliable %d/400\n",
      median, p90, unreliable);
  EXPECT_LE(median, 0.1f);
  EXPECT_LE(p90, 0.2f);
  EXPECT_LE(unreliable, 20);
}

TEST(EgoVelocity, IsDeterministic) {
  std::mt19937 rng(4);
  Scene s = make_frame(rng, 1.0f, 5.0f, 12, 4, 8);
  EgoVelocityEstimator a = make_estimator();
  EgoVelocityEstimator b = make_estimator();
  EgoVelocityFit fa, fb, fa2;
  ASSERT_TRUE(a.estimate(s.plots.data(), s.plots.size(), nullptr, &fa).is_ok());
  ASSERT_TRUE(b.estimate(s.plots.data(), s.plots.size(), nullptr, &fb).is_ok());
  ASSERT_TRUE(a.estimate(s.plots.data(), s.plots.size(), nullptr, &fa2).is_ok());
  EXPECT_EQ(fa.vx_mps, fb.vx_mps);
  EXPECT_EQ(fa.vy_mps, fb.vy_mps);
  EXPECT_EQ(fa.inliers, fb.inliers);
  EXPECT_EQ(fa.vx_mps, fa2.vx_mps);
  EXPECT_EQ(fa.residual_rms_mps, fa2.residual_rms_mps);
}

TEST(EgoVelocity, FlagsUnreliableFits) {
  EgoVelocityEstimator e = make_estimator();
  EgoVelocityFit fit;
  // No plots, one plot.
  ASSERT_TRUE(e.estimate(nullptr, 0, nullptr, &fit).is_ok());
  EXPECT_TRUE(fit.flags & kEgoFitTooFewPlots);
  Plot one{1.0f, 5.0f, 10.0f, -5.0f};
  ASSERT_TRUE(e.estimate(&one, 1, nullptr, &fit).is_ok());
  EXPECT_TRUE(fit.flags & kEgoFitTooFewPlots);
  // Few plots: too few inliers.
  std::mt19937 rng(5);
  Scene few = make_frame(rng, 0.0f, 5.0f, 4, 0, 0);
  ASSERT_TRUE(e.estimate(few.plots.data(), few.plots.size(), nullptr, &fit).is_ok());
  EXPECT_TRUE(fit.flags & kEgoFitTooFewInliers);
  // All plots within +-1 deg of boresight: vx is unobservable.
  Scene narrow = make_frame(rng, 0.0f, 5.0f, 30, 0, 0, 0.017f);
  ASSERT_TRUE(e.estimate(narrow.plots.data(), narrow.plots.size(), nullptr, &fit).is_ok());
  EXPECT_TRUE(fit.flags & kEgoFitIllConditioned) << fit.condition;
  // Mostly outliers: low inlier fraction.
  Scene noisy = make_frame(rng, 0.0f, 5.0f, 8, 0, 40);
  ASSERT_TRUE(e.estimate(noisy.plots.data(), noisy.plots.size(), nullptr, &fit).is_ok());
  EXPECT_TRUE(fit.flags & kEgoFitLowInlierFraction);
  // A good frame is reliable.
  Scene good = make_frame(rng, 0.0f, 5.0f, 20, 2, 2);
  ASSERT_TRUE(e.estimate(good.plots.data(), good.plots.size(), nullptr, &fit).is_ok());
  EXPECT_EQ(fit.flags, 0u);
  EXPECT_GT(fit.cov_xx, 0.0f);
  EXPECT_GT(fit.cov_yy, 0.0f);
}

TEST(EgoVelocity, SkipsNonFiniteAndFlagsTruncation) {
  std::mt19937 rng(6);
  Scene s = make_frame(rng, 0.5f, 5.0f, 20, 0, 0);
  EgoVelocityEstimator e = make_estimator();
  EgoVelocityFit clean;
  ASSERT_TRUE(e.estimate(s.plots.data(), s.plots.size(), nullptr, &clean).is_ok());
  std::vector<Plot> dirty = s.plots;
  dirty.insert(dirty.begin() + 3, Plot{kNaN, 1.0f, 1.0f, 1.0f});
  dirty.push_back(Plot{1.0f, 1.0f, 1.0f, kInf});
  dirty.push_back(Plot{0.0f, 0.0f, 1.0f, 1.0f});
  EgoVelocityFit fit;
  ASSERT_TRUE(e.estimate(dirty.data(), dirty.size(), nullptr, &fit).is_ok());
  EXPECT_EQ(fit.skipped, 3);
  EXPECT_EQ(fit.used, 20);
  EXPECT_EQ(fit.vx_mps, clean.vx_mps);
  EXPECT_EQ(fit.vy_mps, clean.vy_mps);
  EgoVelocityEstimator small = make_estimator({}, 8);
  ASSERT_TRUE(small.estimate(s.plots.data(), s.plots.size(), nullptr, &fit).is_ok());
  EXPECT_TRUE(fit.truncated);
  EXPECT_EQ(fit.used, 8);
}

TEST(EgoVelocity, ConfigureValidates) {
  EgoVelocityEstimator e;
  EgoVelocityEstimator::Params p;
  p.ransac_iterations = 0;
  EXPECT_STREQ(e.configure({}, p).field(), "ransac_iterations");
  p = {};
  p.ransac_inlier_threshold_mps = 0.0f;
  EXPECT_STREQ(e.configure({}, p).field(), "ransac_inlier_threshold_mps");
  p = {};
  p.min_inliers = 1;
  EXPECT_STREQ(e.configure({}, p).field(), "min_inliers");
  p = {};
  p.min_inlier_fraction = 1.5f;
  EXPECT_STREQ(e.configure({}, p).field(), "min_inlier_fraction");
  p = {};
  p.max_condition = 0.5f;
  EXPECT_STREQ(e.configure({}, p).field(), "max_condition");
  EgoVelocityEstimator::Config c;
  c.max_plots = 1;
  EXPECT_STREQ(e.configure(c, {}).field(), "max_plots");
  EgoVelocityFit fit;
  EXPECT_EQ(EgoVelocityEstimator().estimate(nullptr, 0, nullptr, &fit).code(),
            StatusCode::kNotConfigured);
}

// ---------------------------------------------------------------- filter

TEST(EgoVelocityFilter, SmoothsGatesAndRecovers) {
  std::mt19937 rng(7);
  EgoVelocityEstimator e = make_estimator();
  EgoVelocityFilter filt;
  ASSERT_TRUE(filt.configure({}).is_ok());
  std::vector<float> raw, smooth;
  double bias_x = 0, bias_y = 0;
  int nb = 0;
  EgoVelocityEstimate est;
  for (int f = 0; f < 300; ++f) {
    Scene s = make_frame(rng, 0.0f, 5.0f, 10, 3, 5);
    EgoVelocityFit fit;
    ASSERT_TRUE(e.estimate(s.plots.data(), s.plots.size(), nullptr, &fit).is_ok());
    ASSERT_TRUE(filt.update(0.05 * f, fit, &est).is_ok());
    if (f >= 20 && !fit.unreliable()) {
      bias_x += fit.vx_mps;
      bias_y += fit.vy_mps - 5.0f;
      ++nb;
      raw.push_back(std::hypot(fit.vx_mps, fit.vy_mps - 5.0f));
      smooth.push_back(std::hypot(est.vx_mps, est.vy_mps - 5.0f));
    }
  }
  std::sort(raw.begin(), raw.end());
  std::sort(smooth.begin(), smooth.end());
  // No systematic error (the azimuth noise enters the regressors, but symmetrically).
  EXPECT_LT(std::fabs(bias_x / nb), 0.02);
  EXPECT_LT(std::fabs(bias_y / nb), 0.02);
  std::printf("ego filter: median error raw %.4f, filtered %.4f m/s\n", raw[raw.size() / 2],
              smooth[smooth.size() / 2]);
  EXPECT_LT(smooth[smooth.size() / 2], 0.7f * raw[raw.size() / 2]);
  EXPECT_TRUE(est.valid);

  // A wrong but "reliable" fit is gated out...
  EgoVelocityFit wrong;
  wrong.vx_mps = 3.0f;
  wrong.vy_mps = 1.0f;
  wrong.cov_xx = wrong.cov_yy = 0.001f;
  double t = 15.0;
  ASSERT_TRUE(filt.update(t, wrong, &est).is_ok());
  EXPECT_TRUE(est.gated);
  EXPECT_FALSE(est.updated);
  EXPECT_NEAR(est.vy_mps, 5.0f, 0.1f);
  // ... an unreliable one ignored ...
  EgoVelocityFit bad = wrong;
  bad.flags = kEgoFitTooFewInliers;
  ASSERT_TRUE(filt.update(t += 0.05, bad, &est).is_ok());
  EXPECT_FALSE(est.gated);
  EXPECT_FALSE(est.updated);
  // ... and breaks the run of gated fits: 4 more do not re-initialise (with the one before the
  // unreliable fit they would be 5 = max_rejects, but not in consecutive frames) ...
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(filt.update(t += 0.05, wrong, &est).is_ok());
    EXPECT_TRUE(est.gated);
    EXPECT_FALSE(est.updated);
    EXPECT_NEAR(est.vy_mps, 5.0f, 0.1f);
  }
  // ... and a persistent change re-initialises after max_rejects consecutive gated fits.
  ASSERT_TRUE(filt.update(t += 0.05, wrong, &est).is_ok());
  EXPECT_TRUE(est.updated);
  EXPECT_EQ(est.cov_xx, 0.001f);
  EXPECT_EQ(est.cov_xy, 0.0f);
  EXPECT_EQ(est.vx_mps, 3.0f);
  EXPECT_EQ(est.vy_mps, 1.0f);
  EXPECT_EQ(filt.update(t - 1.0, wrong, &est).code(), StatusCode::kInvalidArgument);
}

// ---------------------------------------------------------------- pose

Pose2 integrate_numerically(const EgoMotion& ego, double dt, int steps) {
  Pose2 p;
  const double h = dt / steps;
  for (int i = 0; i < steps; ++i) {  // midpoint rule on the continuous kinematics
    const double yaw_mid = p.yaw_rad + 0.5 * h * ego.yaw_rate_rad_per_s;
    p.x_m += h * (std::cos(yaw_mid) * ego.vx_mps - std::sin(yaw_mid) * ego.vy_mps);
    p.y_m += h * (std::sin(yaw_mid) * ego.vx_mps + std::cos(yaw_mid) * ego.vy_mps);
    p.yaw_rad += h * ego.yaw_rate_rad_per_s;
  }
  return p;
}

TEST(Pose, ConstantTwistMatchesNumericalIntegration) {
  const EgoMotion cases[] = {{0.0f, 5.0f, 0.0f},
                             {0.5f, 5.0f, 0.3f},
                             {-1.0f, 3.0f, -0.8f},
                             {0.0f, 5.0f, 1e-5f},
                             {0.2f, 4.0f, 2.5f}};
  for (const EgoMotion& ego : cases) {
    for (double dt : {0.05, 0.5, 2.0}) {
      const Pose2 exact = integrate_twist(Pose2{}, ego, dt);
      const Pose2 num = integrate_numerically(ego, dt, 20000);
      EXPECT_NEAR(exact.x_m, num.x_m, 1e-6) << ego.yaw_rate_rad_per_s << " " << dt;
      EXPECT_NEAR(exact.y_m, num.y_m, 1e-6);
      EXPECT_NEAR(exact.yaw_rad, num.yaw_rad, 1e-9);
    }
  }
  // Either side of the switch from the small-angle series to the closed form (|w dt| = 1e-3).
  for (float w : {0.0199f, 0.0201f, -0.0199f, -0.0201f}) {
    const EgoMotion ego{0.3f, 5.0f, w};
    const Pose2 exact = integrate_twist(Pose2{}, ego, 0.05);
    const Pose2 num = integrate_numerically(ego, 0.05, 2000);
    EXPECT_NEAR(exact.x_m, num.x_m, 1e-11) << w;
    EXPECT_NEAR(exact.y_m, num.y_m, 1e-11) << w;
  }
}

TEST(Pose, FullCircleReturnsToTheStart) {
  // Speed 5 m/s, yaw rate 0.5 rad/s: a circle of radius 10 m, to the left (counter-clockwise).
  DeadReckoner integ;
  const EgoMotion ego{0.0f, 5.0f, 0.5f};
  const double period = 2.0 * kPi / 0.5;
  Pose2 p;
  const int n = 250;
  for (int k = 0; k <= n; ++k) ASSERT_TRUE(integ.step(period * k / n, ego, &p).is_ok());
  EXPECT_NEAR(p.x_m, 0.0, 1e-4);
  EXPECT_NEAR(p.y_m, 0.0, 1e-4);
  EXPECT_NEAR(p.yaw_rad, 2.0 * kPi, 1e-5);
  // A quarter circle: moving forward (+y) and turning left ends at (-10, 10).
  integ.reset();
  for (int k = 0; k <= 50; ++k) ASSERT_TRUE(integ.step(period / 4 * k / 50, ego, &p).is_ok());
  EXPECT_NEAR(p.x_m, -10.0, 1e-3);
  EXPECT_NEAR(p.y_m, 10.0, 1e-3);
}

TEST(Pose, MeanTwistAndDroppedFrames) {
  DeadReckoner integ;
  Pose2 p;
  ASSERT_TRUE(integ.step(10.0, {0.0f, 2.0f, 0.0f}, &p).is_ok());
  EXPECT_EQ(p.x_m, 0.0);
  EXPECT_EQ(p.y_m, 0.0);
  // Velocity from 2 to 4 m/s over 1 s (a dropped-frame gap): mean 3 m/s, 3 m.
  ASSERT_TRUE(integ.step(11.0, {0.0f, 4.0f, 0.0f}, &p).is_ok());
  EXPECT_NEAR(p.y_m, 3.0, 1e-9);
  EXPECT_FALSE(integ.step(10.5, {0.0f, 4.0f, 0.0f}, &p).is_ok());
  EXPECT_FALSE(integ.step(12.0, {kNaN, 4.0f, 0.0f}, &p).is_ok());
  EXPECT_NEAR(integ.pose().y_m, 3.0, 1e-9);
}

TEST(Pose, TransformsAreInverseAndStaticPointsHaveZeroWorldVelocity) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  const Pose2 pose{3.0, -7.0, 0.8};
  const EgoMotion ego{0.4f, 5.0f, 0.2f};
  for (int i = 0; i < 100; ++i) {
    const float x = u(rng), y = u(rng);
    float wx, wy, bx, by;
    to_world(pose, x, y, &wx, &wy);
    to_radar(pose, wx, wy, &bx, &by);
    EXPECT_NEAR(bx, x, 1e-4f);
    EXPECT_NEAR(by, y, 1e-4f);
    EXPECT_NEAR(std::hypot(wx - 3.0f, wy + 7.0f), std::hypot(x, y), 1e-4f);
    // A static point's coordinates in the radar frame change at -(v_ego + w z x r).
    const float vx_rel = -(ego.vx_mps - ego.yaw_rate_rad_per_s * y);
    const float vy_rel = -(ego.vy_mps + ego.yaw_rate_rad_per_s * x);
    float wvx, wvy;
    velocity_to_world(pose, ego, x, y, vx_rel, vy_rel, &wvx, &wvy);
    EXPECT_NEAR(wvx, 0.0f, 1e-5f);
    EXPECT_NEAR(wvy, 0.0f, 1e-5f);
    float rvx, rvy;
    velocity_to_radar(pose, ego, x, y, 1.5f, -0.5f, &rvx, &rvy);
    velocity_to_world(pose, ego, x, y, rvx, rvy, &wvx, &wvy);
    EXPECT_NEAR(wvx, 1.5f, 1e-5f);
    EXPECT_NEAR(wvy, -0.5f, 1e-5f);
  }
  // Yaw +90 deg: the radar's boresight (+y) points to world -x.
  float wx, wy;
  to_world(Pose2{0.0, 0.0, kPi / 2}, 0.0f, 1.0f, &wx, &wy);
  EXPECT_NEAR(wx, -1.0f, 1e-6f);
  EXPECT_NEAR(wy, 0.0f, 1e-6f);
}

// A static point seen from a driving, turning radar: mapped to the world with the integrated
// pose, it stays where it is.
TEST(Pose, StaticPointStaysPutInTheWorld) {
  DeadReckoner integ;
  const float px = 4.0f, py = 30.0f;  // world position of a post
  Pose2 p;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.05 * k;
    const EgoMotion ego{0.0f, 5.0f, 0.1f};
    ASSERT_TRUE(integ.step(t, ego, &p).is_ok());
    float x, y, wx, wy;
    to_radar(p, px, py, &x, &y);
    to_world(p, x, y, &wx, &wy);
    EXPECT_NEAR(wx, px, 1e-4f);
    // The true pose of a constant twist from the start, closed form.
    const double yaw = 0.1 * t;
    EXPECT_NEAR(p.x_m, -(5.0 / 0.1) * (1.0 - std::cos(yaw)), 1e-4);
    EXPECT_NEAR(p.y_m, (5.0 / 0.1) * std::sin(yaw), 1e-4);
  }
}

// ---------------------------------------------------------------- the stage

EgoMotionStage make_stage(bool estimate, bool smooth = true) {
  EgoMotionStage st;
  EgoMotionStage::Params p;
  p.estimate_from_radar = estimate;
  p.smooth = smooth;
  EgoMotionStage::Config c;
  c.max_plots = 256;
  EXPECT_TRUE(st.configure(c, p).is_ok());
  return st;
}

TEST(EgoMotionStage, StaticRadarIsTheIdentity) {
  std::mt19937 rng(9);
  EgoMotionStage st = make_stage(false);
  const EgoMotion zero{};
  for (int f = 0; f < 20; ++f) {
    Scene s = make_frame(rng, 0.0f, 0.0f, 10, 3, 3);
    std::vector<Plot> plots = s.plots;
    std::vector<std::uint8_t> mask(plots.size());
    EgoFrame out;
    for (const EgoMotion* given : {&zero, static_cast<const EgoMotion*>(nullptr)}) {
      plots = s.plots;
      ASSERT_TRUE(
          st.process(0.05 * f, given, plots.data(), plots.size(), mask.data(), &out).is_ok());
      for (std::size_t i = 0; i < plots.size(); ++i) {
        EXPECT_EQ(plots[i].velocity_mps, s.plots[i].velocity_mps);
      }
      EXPECT_EQ(out.pose.x_m, 0.0);
      EXPECT_EQ(out.pose.y_m, 0.0);
      EXPECT_EQ(out.pose.yaw_rad, 0.0);
    }
  }
}

TEST(EgoMotionStage, EstimatesCompensatesAndIntegrates) {
  std::mt19937 rng(10);
  EgoMotionStage st = make_stage(true);
  EgoFrame out;
  int static_ok = 0, static_n = 0;
  std::vector<float> err;
  for (int f = 0; f < 200; ++f) {
    Scene s = make_frame(rng, 0.0f, 5.0f, 15, 3, 5);
    std::vector<std::uint8_t> mask(s.plots.size());
    ASSERT_TRUE(
        st.process(0.05 * f, nullptr, s.plots.data(), s.plots.size(), mask.data(), &out).is_ok());
    ASSERT_TRUE(out.ego_estimated);
    if (f >= 10) {
      err.push_back(std::hypot(out.ego.vx_mps, out.ego.vy_mps - 5.0f));
      for (std::size_t i = 0; i < mask.size(); ++i) {
        if (!s.is_static[i]) continue;
        ++static_n;
        static_ok += mask[i] == 0;
      }
    }
  }
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.05f);
  EXPECT_GE(static_ok, static_cast<int>(0.98 * static_n));
  EXPECT_NEAR(out.pose.y_m, 5.0 * 0.05 * 199, 0.5);
  EXPECT_NEAR(out.pose.x_m, 0.0, 0.5);
}

TEST(EgoMotionStage, ProcessDoesNotAllocate) {
  std::mt19937 rng(11);
  std::vector<Scene> frames;
  for (int f = 0; f < 20; ++f) frames.push_back(make_frame(rng, 0.3f, 5.0f, 20, 3, 5));
  std::vector<std::uint8_t> mask(64);
  for (bool estimate : {false, true}) {
    EgoMotionStage st = make_stage(estimate);
    const EgoMotion given{0.3f, 5.0f, 0.01f};
    EgoFrame out;
    test::AllocationScope scope;
    for (int f = 0; f < 20; ++f) {
      Scene& s = frames[static_cast<std::size_t>(f)];
      ASSERT_TRUE(st.process(0.05 * f, estimate ? nullptr : &given, s.plots.data(), s.plots.size(),
                             mask.data(), &out)
                      .is_ok());
    }
    EXPECT_EQ(scope.allocations(), 0u);
  }
}

TEST(EgoMotionStage, RejectsBadInput) {
  EgoMotionStage st = make_stage(false);
  std::vector<Plot> plots(2, Plot{1.0f, 5.0f, 10.0f, -1.0f});
  EgoFrame out;
  const EgoMotion nan_ego{kNaN, 0.0f, 0.0f};
  Status s = st.process(0.0, &nan_ego, plots.data(), 2, nullptr, &out);
  EXPECT_STREQ(s.field(), "ego");
  EXPECT_EQ(plots[0].velocity_mps, -1.0f);
  const EgoMotion inf_yaw{0.0f, 0.0f, kInf};
  EXPECT_STREQ(st.process(0.0, &inf_yaw, plots.data(), 2, nullptr, &out).field(), "ego");
  EXPECT_STREQ(st.process(kNaN, nullptr, plots.data(), 2, nullptr, &out).field(), "time_s");
  ASSERT_TRUE(st.process(1.0, nullptr, plots.data(), 2, nullptr, &out).is_ok());
  EXPECT_STREQ(st.process(0.5, nullptr, plots.data(), 2, nullptr, &out).field(), "time_s");
  EXPECT_EQ(EgoMotionStage().process(0.0, nullptr, plots.data(), 2, nullptr, &out).code(),
            StatusCode::kNotConfigured);
}

// ---------------------------------------------------------------- moving flags, world frame

MovingEvidence fraction_only(float f) {
  MovingEvidence e;
  e.has_cluster = true;
  e.fraction = f;
  return e;
}

// Moments of plots at (range 15 m) azimuths `az` with compensated velocities `vr`.
MovingEvidence cluster_evidence(const std::vector<float>& az, const std::vector<float>& vr,
                                float vx, float vy, float fraction = 0.0f) {
  MovingEvidence e;
  e.has_cluster = true;
  e.fraction = fraction;
  e.vx_mps = vx;
  e.vy_mps = vy;
  for (std::size_t i = 0; i < az.size(); ++i) {
    const double ux = std::sin(az[i]), uy = std::cos(az[i]);
    e.sum_ux2 += ux * ux;
    e.sum_uy2 += uy * uy;
    e.sum_uxuy += ux * uy;
    e.sum_vr_ux += vr[i] * ux;
    e.sum_vr_uy += vr[i] * uy;
    e.sum_vr2 += static_cast<double>(vr[i]) * vr[i];
    e.sum_vr += vr[i];
    e.count += 1;
  }
  return e;
}

TEST(MovingTrackFlags, HysteresisNeedsThreeFramesToFlip) {
  MovingTrackFlags flags;
  ASSERT_TRUE(flags.configure({}, {}).is_ok());
  const std::uint64_t ids[2] = {3, 7};
  std::uint8_t out[2];
  // A new track starts static: scores 0.3, 0.51, 0.657 -> on at the third moving frame.
  MovingEvidence ev[2] = {fraction_only(1.0f), fraction_only(0.0f)};
  ASSERT_TRUE(flags.update(ids, ev, 2, out).is_ok());
  EXPECT_EQ(out[0], 0);
  EXPECT_NEAR(flags.score(3), 0.3f, 1e-6f);
  ASSERT_TRUE(flags.update(ids, ev, 2, out).is_ok());
  EXPECT_EQ(out[0], 0);
  ASSERT_TRUE(flags.update(ids, ev, 2, out).is_ok());
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[1], 0);
  // One static frame does not flip it back (0.46), nor does a coasting frame; three do.
  ev[0] = fraction_only(0.0f);
  ASSERT_TRUE(flags.update(ids, ev, 2, out).is_ok());
  EXPECT_EQ(out[0], 1);
  MovingEvidence coast;
  const float before = flags.score(3);
  ASSERT_TRUE(flags.update(ids, &coast, 1, out).is_ok());
  EXPECT_EQ(flags.score(3), before);
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(flags.score(7), -1.0f);  // not reported: forgotten
  ASSERT_TRUE(flags.update(ids, ev, 1, out).is_ok());
  EXPECT_EQ(out[0], 1);  // 0.322
  ASSERT_TRUE(flags.update(ids, ev, 1, out).is_ok());
  EXPECT_EQ(out[0], 0);  // 0.225
  const std::uint64_t bad_ids[2] = {7, 3};
  EXPECT_STREQ(flags.update(bad_ids, ev, 2, out).field(), "ids");
  ev[0].fraction = kNaN;
  EXPECT_STREQ(flags.update(ids, ev, 1, out).field(), "evidence");
}

TEST(MovingTrackFlags, GroundSpeedCountsOnlyWithDopplerSupport) {
  MovingTrackFlags::Params p;
  MovingTrackFlags flags;
  ASSERT_TRUE(flags.configure({}, p).is_ok());
  std::mt19937 rng(12);
  std::normal_distribution<float> nv(0.0f, 0.06f);
  std::normal_distribution<float> limb(0.0f, 0.4f);
  const std::uint64_t ids[3] = {1, 2, 3};
  std::uint8_t out[3];
  for (int f = 0; f < 20; ++f) {
    MovingEvidence ev[3];
    // 1: a parked car seen over 8 deg whose centroid slides tangentially at 1.2 m/s; its plots'
    // Doppler is noise only: inactive, so its speed is no evidence. Stays static.
    std::vector<float> az_car, vr_car;
    for (int i = 0; i < 8; ++i) {
      az_car.push_back(-0.5f + 0.02f * static_cast<float>(i));
      vr_car.push_back(nv(rng));
    }
    ev[0] = cluster_evidence(az_car, vr_car, 1.2f * std::cos(-0.43f), -1.2f * std::sin(-0.43f));
    // 2: a pedestrian crossing at boresight at 1.2 m/s: tiny radial part, limbs' micro-Doppler.
    std::vector<float> az_p{0.0f, 0.01f, -0.01f}, vr_p;
    for (float a : az_p) vr_p.push_back(1.2f * std::sin(a) + limb(rng));
    ev[1] = cluster_evidence(az_p, vr_p, 1.2f, 0.0f);
    // 3: the same pedestrian standing still, tracker velocity noise only.
    std::vector<float> vr_s;
    for (std::size_t i = 0; i < az_p.size(); ++i) vr_s.push_back(nv(rng));
    ev[2] = cluster_evidence(az_p, vr_s, (f % 2) ? 0.6f : -0.6f, 0.0f);
    ASSERT_TRUE(flags.update(ids, ev, 3, out).is_ok());
  }
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[2], 0);  // its smoothed velocity averages out
}

TEST(MovingTrackFlags, ActivityLatchKeepsAQuietMoverMoving) {
  std::mt19937 rng(5);
  std::normal_distribution<float> limb(0.0f, 0.4f), quiet(0.0f, 0.02f);
  for (bool latch : {true, false}) {
    MovingTrackFlags::Params p;
    p.activity_latch = latch;
    MovingTrackFlags flags;
    ASSERT_TRUE(flags.configure({}, p).is_ok());
    const std::uint64_t id = 4;
    std::uint8_t out = 0;
    const std::vector<float> az{0.0f, 0.01f, -0.01f};
    for (int f = 0; f < 80; ++f) {
      // A pedestrian crossing at boresight at 1.2 m/s: micro-Doppler for 20 frames, then its
      // compensated Doppler is noise only (the limbs' returns fade) while it keeps walking.
      std::vector<float> vr;
      for (float a : az) vr.push_back(1.2f * std::sin(a) + (f < 20 ? limb(rng) : quiet(rng)));
      const MovingEvidence ev = cluster_evidence(az, vr, 1.2f, 0.0f);
      ASSERT_TRUE(flags.update(&id, &ev, 1, &out).is_ok());
      if (f == 19) {
        EXPECT_EQ(out, 1);
      }
    }
    EXPECT_EQ(out, latch ? 1 : 0) << latch;
  }
}

TEST(MovingTrackFlags, ActivityNeedsMinPlotsAndSpeedNeedsSignificance) {
  // A track of single-plot clusters, Doppler 0.2 m/s (active), ground speed 1 m/s.
  auto frames_to_flip = [](MovingTrackFlags::Params p, float cov_v) {
    MovingTrackFlags flags;
    EXPECT_TRUE(flags.configure({}, p).is_ok());
    const std::uint64_t id = 1;
    for (int f = 0; f < 40; ++f) {
      MovingEvidence ev = cluster_evidence({0.3f}, {0.2f}, 1.0f, 0.0f);
      ev.cov_vxx = ev.cov_vyy = cov_v;
      std::uint8_t out = 0;
      EXPECT_TRUE(flags.update(&id, &ev, 1, &out).is_ok());
      if (out) return f;
    }
    return -1;
  };
  MovingTrackFlags::Params p;
  p.mean_significance = 0.0f;  // the speed evidence alone (the mean Doppler is tested below)
  p.activity_min_plots = 0;
  EXPECT_EQ(frames_to_flip(p, 0.0f), 2);  // three frames of evidence
  p.activity_min_plots = 8;
  EXPECT_EQ(frames_to_flip(p, 0.0f), 9);  // the 8th plot, then three frames
  p.velocity_significance = 6.0f;
  EXPECT_EQ(frames_to_flip(p, 0.1f), 9);    // 1 / 0.1 = 10 >= 6: significant
  EXPECT_EQ(frames_to_flip(p, 0.25f), -1);  // 1 / 0.25 = 4 < 6: a guess, not evidence
  p.velocity_significance = -1.0f;
  MovingTrackFlags flags;
  EXPECT_STREQ(flags.configure({}, p).field(), "moving_velocity_significance");
}

TEST(MovingTrackFlags, MeanDopplerFlagsASlowRadialMoverButNoStaticTrack) {
  // A pedestrian far ahead whose radial speed over the ground is -0.15 m/s (below eq. 12's
  // per-plot threshold), seen with 3 plots a frame while its tracker velocity is still ~0 (no
  // speed evidence), next to a static post (noise only, sigma_v 0.06 m/s), 300 frames.
  std::mt19937 rng(11);
  std::normal_distribution<float> nv(0.0f, 0.06f);
  for (float significance : {16.0f, 0.0f}) {
    MovingTrackFlags::Params p;
    p.mean_significance = significance;
    MovingTrackFlags flags;
    ASSERT_TRUE(flags.configure({}, p).is_ok());
    const std::uint64_t ids[2] = {1, 2};
    int first_on = -1;
    bool post_ever = false;
    for (int f = 0; f < 300; ++f) {
      const std::vector<float> az{-0.2f, -0.19f, -0.21f};
      std::vector<float> vr_ped, vr_post;
      for (std::size_t i = 0; i < az.size(); ++i) {
        vr_ped.push_back(-0.15f + nv(rng));
        vr_post.push_back(nv(rng));
      }
      MovingEvidence ev[2] = {cluster_evidence(az, vr_ped, 0.1f, 0.0f),
                              cluster_evidence(az, vr_post, 0.0f, 0.1f)};
      std::uint8_t out[2] = {0, 0};
      ASSERT_TRUE(flags.update(ids, ev, 2, out).is_ok());
      if (out[0] && first_on < 0) first_on = f;
      post_ever = post_ever || out[1] != 0;
    }
    EXPECT_FALSE(post_ever) << significance;
    if (significance > 0.0f) {
      // The 8th plot comes in frame 2, then three frames of evidence.
      EXPECT_GE(first_on, 4);
      EXPECT_LE(first_on, 6);
    } else {
      EXPECT_EQ(first_on, -1);  // off: nothing else sees it
    }
  }
}

TEST(MovingTrackFlags, MeanDopplerAccountsForTheEgoUncertaintyAndInvalidFrames) {
  auto flips = [](double ego_var, bool valid_first, int frames) {
    MovingTrackFlags flags;
    EXPECT_TRUE(flags.configure({}, {}).is_ok());
    const std::uint64_t id = 3;
    std::uint8_t out = 0;
    for (int f = 0; f < frames; ++f) {
      // Without a valid ego motion (frame 0 of an estimate) the compensated velocity is the
      // raw one, -5 m/s; afterwards the plots show a common offset of 0.1 m/s.
      const bool valid = f > 0 || valid_first;
      const float v = valid ? 0.1f : -5.0f;
      MovingEvidence ev = cluster_evidence({0.0f, 0.01f, 0.02f, 0.03f}, {v, v, v, v}, 0.0f, 0.0f);
      ev.sum_ego_var = 4.0 * ego_var;
      ev.doppler_valid = valid;
      EXPECT_TRUE(flags.update(&id, &ev, 1, &out).is_ok());
    }
    return out != 0;
  };
  EXPECT_TRUE(flips(0.0, true, 30));      // 0.1 m/s over many plots: significant
  EXPECT_FALSE(flips(0.0025, true, 30));  // an ego std of 0.05 m/s explains it (z = 2)
  // A first frame without ego motion (f = 1 from eq. 12 there) does not enter the mean; with
  // an uncertain ego afterwards the track stays static.
  EXPECT_FALSE(flips(0.0025, false, 30));
}

TEST(MovingTrackFlags, DopplerVetoHasHysteresis) {
  // A track moving at 1 m/s along x whose single plot (az 0.5 rad, v.u = 0.479 m/s) shows a
  // Doppler of 0.145 m/s: D = (0.479^2 - 2 x 0.145 x 0.479) / 0.1^2 = 9.0, between doppler_veto
  // (4) and doppler_veto_moving (16). Eq. (12) flagged it moving in the first 5 frames.
  auto last_flag = [](float veto_moving) {
    MovingTrackFlags::Params p;
    p.doppler_veto_moving = veto_moving;
    p.mean_significance = 0.0f;
    p.activity_min_plots = 0;
    MovingTrackFlags flags;
    EXPECT_TRUE(flags.configure({}, p).is_ok());
    const std::uint64_t id = 8;
    std::uint8_t out = 0;
    for (int f = 0; f < 40; ++f) {
      const float vr = f < 5 ? 0.8f : 0.145f;
      MovingEvidence ev = cluster_evidence({0.5f}, {vr}, 1.0f, 0.0f, f < 5 ? 1.0f : 0.0f);
      EXPECT_TRUE(flags.update(&id, &ev, 1, &out).is_ok());
    }
    return out;
  };
  EXPECT_EQ(last_flag(16.0f), 1);  // moving: D < 16 keeps the speed evidence (latched activity)
  EXPECT_EQ(last_flag(4.0f), 0);   // without hysteresis the veto turns it off
  MovingTrackFlags::Params p;
  p.doppler_veto_moving = 3.0f;
  MovingTrackFlags flags;
  EXPECT_STREQ(flags.configure({}, p).field(), "doppler_veto_moving");
  p = {};
  p.mean_alpha = 0.0f;
  EXPECT_STREQ(flags.configure({}, p).field(), "doppler_mean_alpha");
  p = {};
  p.mean_significance = -1.0f;
  EXPECT_STREQ(flags.configure({}, p).field(), "doppler_mean_significance");
  p = {};
  p.mean_min_mps = std::numeric_limits<float>::quiet_NaN();
  EXPECT_STREQ(flags.configure({}, p).field(), "doppler_mean_min_mps");
}

TEST(MovingTrackFlags, UpdateDoesNotAllocate) {
  MovingTrackFlags flags;
  MovingTrackFlags::Config c;
  c.max_tracks = 64;
  ASSERT_TRUE(flags.configure(c, {}).is_ok());
  std::vector<std::uint64_t> ids(64);
  std::vector<MovingEvidence> ev(64);
  std::vector<std::uint8_t> out(64);
  test::AllocationScope scope;
  for (int f = 0; f < 50; ++f) {
    for (std::size_t i = 0; i < 64; ++i) {
      ids[i] = static_cast<std::uint64_t>(f) + 2 * i;
      ev[i] = fraction_only(static_cast<float>((i + static_cast<std::size_t>(f)) % 3) / 2.0f);
    }
    ASSERT_TRUE(flags.update(ids.data(), ev.data(), 64, out.data()).is_ok());
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(MovingFraction, PerCluster) {
  const std::int32_t labels[7] = {0, 0, 1, -1, 1, 1, 0};
  const std::uint8_t moving[7] = {1, 0, 1, 1, 1, 0, 0};
  float frac[3];
  std::int32_t counts[3];
  moving_fraction_per_cluster(labels, moving, 7, 3, frac, counts);
  EXPECT_FLOAT_EQ(frac[0], 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(frac[1], 2.0f / 3.0f);
  EXPECT_EQ(frac[2], 0.0f);
  EXPECT_EQ(counts[2], 0);
}

TEST(WorldFrame, ClusterAndBoxTransforms) {
  ClusterFeatures c;
  c.px_m = 1.0f;
  c.py_m = 10.0f;
  c.bx_min_m = 0.5f;
  c.bx_max_m = 1.5f;
  c.by_min_m = 9.0f;
  c.by_max_m = 11.0f;
  c.area_m2 = 2.0f;
  c.vr_mps = 0.7f;
  // A straight drive (yaw 0): a pure translation, exact.
  ClusterFeatures w = c;
  cluster_to_world(Pose2{0.0, 12.5, 0.0}, &w);
  EXPECT_EQ(w.px_m, 1.0f);
  EXPECT_EQ(w.py_m, 22.5f);
  EXPECT_EQ(w.by_min_m, 21.5f);
  EXPECT_EQ(w.bx_max_m, 1.5f);
  EXPECT_EQ(w.vr_mps, 0.7f);
  EXPECT_EQ(w.area_m2, 2.0f);
  // Yaw +90 deg: radar x -> world y, radar y -> world -x; the box's extents swap.
  const Pose2 turn{0.0, 0.0, kPi / 2};
  const Box b = box_to_world(turn, Box{0.5f, 1.5f, 9.0f, 11.0f});
  EXPECT_NEAR(b.x_min_m, -11.0f, 1e-5f);
  EXPECT_NEAR(b.x_max_m, -9.0f, 1e-5f);
  EXPECT_NEAR(b.y_min_m, 0.5f, 1e-5f);
  EXPECT_NEAR(b.y_max_m, 1.5f, 1e-5f);
  const Box back = box_to_radar(turn, b);
  EXPECT_NEAR(back.x_min_m, 0.5f, 1e-5f);
  EXPECT_NEAR(back.y_max_m, 11.0f, 1e-5f);
}

// ---------------------------------------------------------------- pipeline (ego + clustering +
// tracking)

// Point-level frames of a static post at world (2, 20) and a pedestrian walking at 1.2 m/s across
// (world frame), seen by a radar driving along +y at `speed` m/s: 4 plots each per frame.
std::vector<std::vector<Plot>> drive_frames(int frames, float speed, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> np(0.0f, 0.05f);
  std::normal_distribution<float> nv(0.0f, 0.06f);
  std::vector<std::vector<Plot>> out;
  for (int k = 0; k < frames; ++k) {
    const float t = 0.05f * static_cast<float>(k);
    const float ry = speed * t;  // radar position (world), no yaw
    std::vector<Plot> f;
    auto add = [&](float wx, float wy, float gvx, float gvy, float amp) {
      for (int i = 0; i < 4; ++i) {
        Plot p;
        p.x_m = wx + 0.15f * static_cast<float>(i % 2) + np(rng);
        p.y_m = wy - ry + 0.15f * static_cast<float>(i / 2) + np(rng);
        const float r = std::hypot(p.x_m, p.y_m);
        // (v_target - v_radar) . LOS, positive receding.
        p.velocity_mps = (gvx * p.x_m + (gvy - speed) * p.y_m) / r + nv(rng);
        p.amplitude_db = amp;
        f.push_back(p);
      }
    };
    add(2.0f, 20.0f, 0.0f, 0.0f, 25.0f);
    add(-4.0f + 1.2f * t, 12.0f + 0.0f * t, 1.2f, 0.0f, 15.0f);
    out.push_back(f);
  }
  return out;
}

EgoPipelineConfig small_pipeline_config() {
  EgoPipelineConfig c;
  c.cluster.max_plots = 256;
  c.cluster.max_clusters = 64;
  c.track.max_tracks = 64;
  c.track.max_clusters = 64;
  return c;
}

TEST(EgoPipeline, StaticRadarEqualsThePlainPipeline) {
  const auto frames = drive_frames(60, 0.0f, 21);
  const EgoPipelineConfig cfg = small_pipeline_config();
  EgoPipeline ego;
  ASSERT_TRUE(ego.configure(cfg, EgoParams{}, ClusterParams{}, TrackerParams{}).is_ok());
  EgoPipelineFrame ef;
  ef.configure(cfg);
  Pipeline plain;
  ASSERT_TRUE(plain.configure(cfg.cluster, ClusterParams{}, cfg.track, TrackerParams{}).is_ok());
  TrackFrame pf;
  pf.configure(cfg.track);
  const EgoMotion zero{};
  for (std::size_t k = 0; k < frames.size(); ++k) {
    std::vector<Plot> a = frames[k];
    const double t = 0.05 * static_cast<double>(k);
    ASSERT_TRUE(ego.step(a.data(), a.size(), t, &zero, &ef).is_ok());
    ASSERT_TRUE(plain.step(frames[k].data(), frames[k].size(), t, nullptr, &pf).is_ok());
    ASSERT_EQ(ef.tracks.tracks.size(), pf.tracks.size());
    for (std::size_t i = 0; i < pf.tracks.size(); ++i) {
      const TrackRecord& x = ef.tracks.tracks[i];
      const TrackRecord& y = pf.tracks[i];
      EXPECT_EQ(x.id, y.id);
      EXPECT_EQ(x.moving, y.moving);
      EXPECT_EQ(x.status, y.status);
      EXPECT_EQ(std::memcmp(x.state, y.state, sizeof(x.state)), 0);
      EXPECT_EQ(std::memcmp(x.covariance, y.covariance, sizeof(x.covariance)), 0);
      EXPECT_EQ(x.world_x_m, y.world_x_m);
      EXPECT_EQ(x.world_y_m, y.world_y_m);
    }
  }
}

TEST(EgoPipeline, MovingRadarTracksInTheWorldFrame) {
  const auto frames = drive_frames(40, 5.0f, 22);
  const EgoPipelineConfig cfg = small_pipeline_config();
  for (FilterFrame ff : {FilterFrame::kWorld, FilterFrame::kRadar}) {
    EgoParams p;
    p.tracking.filter_frame = ff;
    EgoPipeline pipe;
    ASSERT_TRUE(pipe.configure(cfg, p, ClusterParams{}, TrackerParams{}).is_ok());
    EgoPipelineFrame f;
    f.configure(cfg);
    const EgoMotion ego{0.0f, 5.0f, 0.0f};
    for (std::size_t k = 0; k < frames.size(); ++k) {
      std::vector<Plot> a = frames[k];
      ASSERT_TRUE(pipe.step(a.data(), a.size(), 0.05 * static_cast<double>(k), &ego, &f).is_ok());
      if (k == 0) {
        // The post's plots approach at 5 cos(az) m/s; compensated they are ~0 and static.
        for (std::size_t i = 0; i < 4; ++i) {
          EXPECT_NEAR(a[i].velocity_mps, 0.0f, 0.3f);
          EXPECT_EQ(f.moving[i], 0);
        }
      }
      // Stage 2 only adds to eq. (12): every plot moving by its Doppler stays moving.
      ASSERT_EQ(f.moving_doppler.size(), a.size());
      for (std::size_t i = 0; i < a.size(); ++i)
        if (f.moving_doppler[i]) {
          EXPECT_EQ(f.moving[i], 1);
        }
    }
    // The pedestrian crossing ahead: stage 2 classifies its plots moving (its track is).
    int ped_moving = 0, ped_doppler = 0;
    for (std::size_t i = 4; i < f.moving.size(); ++i) {
      ped_moving += f.moving[i];
      ped_doppler += f.moving_doppler[i];
    }
    EXPECT_GE(ped_moving, 3);
    EXPECT_GE(ped_moving, ped_doppler);
    EXPECT_NEAR(f.ego.pose.y_m, 5.0 * 0.05 * 39, 1e-3);
    int seen = 0;
    for (const TrackRecord& r : f.tracks.tracks) {
      if (r.status == TrackStatus::kTentative) continue;
      if (std::fabs(r.world_x_m - 2.07f) < 0.5f && std::fabs(r.world_y_m - 20.07f) < 0.5f) {
        ++seen;  // the post: static over the ground, and where it is in the world
        EXPECT_FALSE(r.moving);
        EXPECT_NEAR(r.state[state_index::kVx], 0.0f, 0.5f);
        EXPECT_NEAR(r.state[state_index::kVy], 0.0f, 0.5f);
        EXPECT_NEAR(r.state[state_index::kPy], 20.07f - 5.0f * 0.05f * 39, 0.5f);
      }
      const float ped_x = -4.0f + 1.2f * 0.05f * 39 + 0.07f;
      if (std::fabs(r.world_x_m - ped_x) < 0.6f && std::fabs(r.world_y_m - 12.07f) < 0.6f) {
        ++seen;  // the pedestrian: moving at 1.2 m/s across, over the ground
        EXPECT_TRUE(r.moving);
        EXPECT_NEAR(r.state[state_index::kVx], 1.2f, 0.5f);
      }
    }
    if (seen != 2) {
      for (const TrackRecord& r : f.tracks.tracks)
        std::printf("track %d status %d moving %d world (%.2f %.2f) v (%.2f %.2f)\n",
                    static_cast<int>(r.id), static_cast<int>(r.status), r.moving ? 1 : 0,
                    r.world_x_m, r.world_y_m, r.state[2], r.state[3]);
    }
    EXPECT_EQ(seen, 2) << static_cast<int>(ff);
  }
}

TEST(EgoPipeline, StepDoesNotAllocate) {
  const auto frames = drive_frames(30, 5.0f, 23);
  const EgoPipelineConfig cfg = small_pipeline_config();
  EgoParams p;
  p.motion.estimate_from_radar = true;
  EgoPipeline pipe;
  ASSERT_TRUE(pipe.configure(cfg, p, ClusterParams{}, TrackerParams{}).is_ok());
  EgoPipelineFrame f;
  f.configure(cfg);
  std::vector<std::vector<Plot>> copies = frames;
  const EgoMotion ego{0.0f, 5.0f, 0.01f};
  test::AllocationScope scope;
  for (std::size_t k = 0; k < copies.size(); ++k) {
    ASSERT_TRUE(pipe.step(copies[k].data(), copies[k].size(), 0.05 * static_cast<double>(k),
                          k % 2 ? &ego : nullptr, &f)
                    .is_ok());
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(EgoPipeline, RejectsBadEgo) {
  const EgoPipelineConfig cfg = small_pipeline_config();
  EgoPipeline pipe;
  ASSERT_TRUE(pipe.configure(cfg, EgoParams{}, ClusterParams{}, TrackerParams{}).is_ok());
  EgoPipelineFrame f;
  f.configure(cfg);
  std::vector<Plot> plots(3, Plot{1.0f, 10.0f, 20.0f, -5.0f});
  const EgoMotion bad{0.0f, kNaN, 0.0f};
  EXPECT_STREQ(pipe.step(plots.data(), plots.size(), 0.0, &bad, &f).field(), "ego");
  EgoParams p;
  p.tracking.moving.off_fraction = 0.9f;
  EXPECT_STREQ(pipe.configure(cfg, p, ClusterParams{}, TrackerParams{}).field(),
               "moving_off_fraction");
}

}  // namespace
}  // namespace fmcwtrack
