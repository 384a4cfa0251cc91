// Tracking: assignment, Kalman filter, similarity, tracker life cycle and the no-allocation rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/track/assignment.hpp"
#include "fmcwtrack/track/kalman.hpp"
#include "fmcwtrack/track/ldlt.hpp"
#include "fmcwtrack/track/measurement.hpp"
#include "fmcwtrack/track/motion_model.hpp"
#include "fmcwtrack/track/similarity.hpp"
#include "fmcwtrack/track/track_manager.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack {
namespace {

using namespace state_index;

// An 8 x 8 matrix of independent N(0, 1) entries (M M^T + c I is then a random SPD matrix).
TrackCov gaussian_matrix(std::mt19937& rng) {
  std::normal_distribution<float> n01(0.0f, 1.0f);
  TrackCov M;
  for (int i = 0; i < M.size(); ++i) M.data()[i] = n01(rng);
  return M;
}

// Brute-force optimum over all injective row->column maps (small matrices).
double brute_force(const std::vector<double>& c, int nr, int nc) {
  const bool wide = nr <= nc;
  const int small = wide ? nr : nc, big = wide ? nc : nr;
  std::vector<int> perm(static_cast<std::size_t>(big));
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double s = 0;
    for (int i = 0; i < small; ++i)
      s += wide ? c[static_cast<std::size_t>(i * nc + perm[static_cast<std::size_t>(i)])]
                : c[static_cast<std::size_t>(perm[static_cast<std::size_t>(i)] * nc + i)];
    best = std::min(best, s);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST(Assignment, MatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  LinearAssignment la;
  ASSERT_TRUE(la.configure(7, 7).is_ok());
  for (int trial = 0; trial < 300; ++trial) {
    const int nr = 1 + static_cast<int>(rng() % 6), nc = 1 + static_cast<int>(rng() % 6);
    std::vector<double> c(static_cast<std::size_t>(nr * nc));
    for (auto& v : c) v = u(rng);
    std::vector<std::int32_t> a(static_cast<std::size_t>(nr));
    ASSERT_TRUE(
        la.solve(c.data(), static_cast<std::size_t>(nr), static_cast<std::size_t>(nc), a.data())
            .is_ok());
    double total = 0;
    std::vector<int> used(static_cast<std::size_t>(nc), 0);
    int assigned = 0;
    for (int i = 0; i < nr; ++i) {
      if (a[static_cast<std::size_t>(i)] < 0) continue;
      ++assigned;
      EXPECT_EQ(used[static_cast<std::size_t>(a[static_cast<std::size_t>(i)])]++, 0);
      total += c[static_cast<std::size_t>(i * nc + a[static_cast<std::size_t>(i)])];
    }
    EXPECT_EQ(assigned, std::min(nr, nc));
    EXPECT_NEAR(total, brute_force(c, nr, nc), 1e-9) << nr << "x" << nc;
  }
}

TEST(Assignment, RejectsNanAndInfeasibleAndOversize) {
  LinearAssignment la;
  ASSERT_TRUE(la.configure(2, 2).is_ok());
  const double inf = std::numeric_limits<double>::infinity();
  std::int32_t a[3];
  const double nan_cost[4] = {0, std::nan(""), 1, 2};
  EXPECT_EQ(la.solve(nan_cost, 2, 2, a).code(), StatusCode::kInvalidArgument);
  const double infeasible[4] = {inf, inf, 1, 2};
  EXPECT_EQ(la.solve(infeasible, 2, 2, a).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(a[0], -1);
  const double big[6] = {1, 2, 3, 4, 5, 6};
  EXPECT_EQ(la.solve(big, 3, 2, a).code(), StatusCode::kCapacityExceeded);
  const double forbidden[4] = {inf, 1, 2, inf};  // one feasible assignment
  ASSERT_TRUE(la.solve(forbidden, 2, 2, a).is_ok());
  EXPECT_EQ(a[0], 1);
  EXPECT_EQ(a[1], 0);
}

bool symmetric_pd(const TrackCov& P) {
  if (!P.allFinite()) return false;
  if ((P - P.transpose()).cwiseAbs().maxCoeff() > 0.0f) return false;
  return TrackFilter::is_positive_definite(P);
}

TEST(Kalman, CovarianceStaysSymmetricPositiveDefiniteOver100kSteps) {
  std::mt19937 rng(11);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  std::uniform_real_distribution<float> udt(0.01f, 0.3f);
  TrackFilter kf;
  TrackState x0 = TrackState::Zero();
  x0 << 0, 10, 1, -1, 0.5f, -0.5f, 10.5f, 9.5f;
  ASSERT_TRUE(kf.init(x0, TrackCov::Identity()).is_ok());
  MeasurementNoise noise;
  PreviousCentroid prev{10.0f, 0.0f, 0.0};
  double t = 0.0;
  int failures = 0;
  for (int k = 0; k < 100000; ++k) {
    const float dt = udt(rng);
    t += dt;
    ASSERT_TRUE(kf.predict(cv_transition(dt), cv_process_noise(dt, 2.0f, 0.05f)).is_ok());
    if (k % 7 != 3) {  // some misses
      const auto& x = kf.state();
      ClusterFeatures c;
      c.px_m = x(kPx) + 0.3f * n01(rng);
      c.py_m = x(kPy) + 0.3f * n01(rng);
      c.vr_mps = 0.5f * n01(rng);
      c.bx_max_m = c.px_m + 0.4f;
      c.bx_min_m = c.px_m - 0.4f;
      c.by_max_m = c.py_m + 0.4f;
      c.by_min_m = c.py_m - 0.4f;
      c.azimuth_rad = std::atan2(c.px_m, c.py_m);
      c.range_m = std::hypot(c.px_m, c.py_m);
      noise.xi = static_cast<float>(k % 3) * 0.5f;
      TrackState z;
      TrackCov R;
      cluster_measurement(c, prev, t, noise, &z, &R);
      if (!kf.update_identity(z, R).is_ok()) ++failures;
      prev = PreviousCentroid{c.range_m, c.azimuth_rad, t};
    }
    ASSERT_TRUE(symmetric_pd(kf.covariance())) << "step " << k;
    // Keep the random walk near the radar so the geometry stays sane.
    if (std::hypot(kf.state()(kPx), kf.state()(kPy)) > 60.0f) {
      ASSERT_TRUE(kf.init(x0, kf.covariance()).is_ok());
    }
  }
  EXPECT_EQ(failures, 0);
}

TEST(Kalman, FixedLdltSolvesLikeEigenAndRejectsIndefinite) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const TrackCov M = gaussian_matrix(rng), B = gaussian_matrix(rng);
    const TrackCov S = M * M.transpose() + 0.1f * TrackCov::Identity();
    FixedLdlt<8> f;
    ASSERT_TRUE(f.factor(S));
    FixedLdlt<8>::Rhs<8> X = B;
    f.solve_in_place(&X);
    const TrackCov ref = Eigen::LLT<TrackCov>(S).solve(B);
    const float scale = 1.0f + ref.cwiseAbs().maxCoeff();
    EXPECT_LT((TrackCov(X) - ref).cwiseAbs().maxCoeff(), 2e-3f * scale) << trial;
    // The pivots multiply to the determinant.
    EXPECT_NEAR(std::log(f.d().prod()), std::log(S.determinant()), 1e-2f);
  }
  TrackCov indefinite = TrackCov::Identity();
  indefinite(5, 5) = -1e-3f;
  FixedLdlt<8> f;
  EXPECT_FALSE(f.factor(indefinite));
  TrackCov singular = TrackCov::Identity();
  singular(2, 2) = 0.0f;
  EXPECT_FALSE(f.factor(singular));
  TrackCov nan = TrackCov::Identity();
  nan(7, 7) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(f.factor(nan));
  // Positive diagonal, but not positive-definite: caught by a later pivot.
  TrackCov offdiag = TrackCov::Identity();
  offdiag(0, 1) = offdiag(1, 0) = 1.5f;
  EXPECT_FALSE(f.factor(offdiag));
  EXPECT_FALSE(TrackFilter().init(TrackState::Zero(), offdiag).is_ok());
}

TEST(Measurement, CrossRangeNoiseAddsRSigmaAlongUt) {
  ClusterFeatures c;
  c.px_m = 6.0f;
  c.py_m = 8.0f;
  c.range_m = 10.0f;
  c.azimuth_rad = std::atan2(6.0f, 8.0f);
  c.bx_max_m = 6.3f;
  c.bx_min_m = 5.7f;
  c.by_max_m = 8.2f;
  c.by_min_m = 7.8f;
  const PreviousCentroid prev{10.0f, c.azimuth_rad - 0.01f, 1.0};
  MeasurementNoise off;
  MeasurementNoise on = off;
  on.azimuth_sigma_rad = 0.02f;
  TrackState z0, z1;
  TrackCov R0, R1;
  cluster_measurement(c, prev, 1.05, off, &z0, &R0);
  cluster_measurement(c, prev, 1.05, on, &z1, &R1);
  EXPECT_EQ(z0, z1);  // the measurement itself is unchanged
  const float s = 0.6f, co = 0.8f, vc = (10.0f * 0.02f) * (10.0f * 0.02f);
  const int xs[3] = {kPx, kBxMax, kBxMin}, ys[3] = {kPy, kByMax, kByMin};
  for (int i : xs)
    for (int j : xs) EXPECT_NEAR(R1(i, j) - R0(i, j), vc * co * co, 1e-6f);
  for (int i : ys)
    for (int j : ys) EXPECT_NEAR(R1(i, j) - R0(i, j), vc * s * s, 1e-6f);
  for (int i : xs)
    for (int j : ys) {
      EXPECT_NEAR(R1(i, j) - R0(i, j), -vc * co * s, 1e-6f);
      EXPECT_EQ(R1(i, j), R1(j, i));
    }
  // Along the line of sight nothing changes; along u_t the velocity noise grows.
  const Eigen::Vector2f ur(s, co), ut(co, -s);
  const Eigen::Matrix2f V0 = R0.block<2, 2>(kVx, kVx), V1 = R1.block<2, 2>(kVx, kVx);
  EXPECT_NEAR(ur.dot(V1 * ur), ur.dot(V0 * ur), 1e-4f);
  const float vp = off.pos_sigma_m * off.pos_sigma_m;
  EXPECT_NEAR(ut.dot(V1 * ut) / ut.dot(V0 * ut), (vp + vc) / vp, 1e-3f);
  EXPECT_TRUE(TrackFilter::is_positive_definite(R1));
  TrackerParams p;
  p.filter.meas_azimuth_sigma_rad = -0.1f;
  EXPECT_STREQ(p.validate().field(), "meas_azimuth_sigma_rad");
}

TEST(Kalman, FailedUpdateCommitsNothing) {
  TrackFilter kf;
  ASSERT_TRUE(kf.init(TrackState::Ones(), TrackCov::Identity()).is_ok());
  const TrackState x = kf.state();
  const TrackCov P = kf.covariance();
  TrackState z = TrackState::Zero();
  z(3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(kf.update(z, TrackCov::Identity(), TrackCov::Identity()).is_ok());
  TrackCov Rbad = -10.0f * TrackCov::Identity();  // S = P + R is negative definite
  EXPECT_FALSE(kf.update(TrackState::Zero(), TrackCov::Identity(), Rbad).is_ok());
  EXPECT_EQ(kf.state(), x);
  EXPECT_EQ(kf.covariance(), P);
}

TEST(Kalman, IdentityUpdateEqualsGeneralUpdate) {
  std::mt19937 rng(4);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  for (int trial = 0; trial < 50; ++trial) {
    const TrackCov M = gaussian_matrix(rng), N = gaussian_matrix(rng);
    const TrackCov P = M * M.transpose() + TrackCov::Identity();
    const TrackCov R = 0.1f * (N * N.transpose()) + 0.1f * TrackCov::Identity();
    TrackState x, z;
    for (int i = 0; i < 8; ++i) {
      x(i) = n01(rng);
      z(i) = n01(rng);
    }
    TrackFilter a, b;
    ASSERT_TRUE(a.init(x, P).is_ok());
    ASSERT_TRUE(b.init(x, P).is_ok());
    ASSERT_TRUE(a.update(z, TrackCov::Identity(), R).is_ok());
    ASSERT_TRUE(b.update_identity(z, R).is_ok());
    EXPECT_LT((a.state() - b.state()).cwiseAbs().maxCoeff(), 1e-4f);
    EXPECT_LT((a.covariance() - b.covariance()).cwiseAbs().maxCoeff(), 1e-4f);
  }
}

TEST(Kalman, MatchesClosedFormScalarUpdate) {
  // One axis, H = I: the posterior of a scalar Gaussian update, checked by hand.
  KalmanFilter<1, 1> kf;
  ASSERT_TRUE(kf.init(KalmanFilter<1, 1>::State(2.0f), KalmanFilter<1, 1>::StateCov(4.0f)).is_ok());
  ASSERT_TRUE(kf.update(KalmanFilter<1, 1>::Meas(4.0f), KalmanFilter<1, 1>::MeasMatrix(1.0f),
                        KalmanFilter<1, 1>::MeasCov(1.0f))
                  .is_ok());
  EXPECT_NEAR(kf.state()(0), 2.0f + 0.8f * 2.0f, 1e-6);
  EXPECT_NEAR(kf.covariance()(0, 0), 0.8f, 1e-6);
}

TEST(MotionModel, BoxEdgesMoveWithCentroid) {
  TrackState x;
  x << 1, 2, 3, -4, 1.5f, 0.5f, 2.5f, 1.5f;
  const TrackState y = cv_transition(0.5f) * x;
  EXPECT_FLOAT_EQ(y(kPx), 2.5f);
  EXPECT_FLOAT_EQ(y(kPy), 0.0f);
  EXPECT_FLOAT_EQ(y(kBxMax) - y(kPx), 0.5f);
  EXPECT_FLOAT_EQ(y(kByMin) - y(kPy), -0.5f);
  TrackState x2 = x;
  TrackCov P = TrackCov::Random();
  P = (P * P.transpose()).eval();
  TrackCov P2 = P;
  cv_apply(0.5f, &x2, &P2);
  EXPECT_LT((x2 - y).cwiseAbs().maxCoeff(), 1e-6f);
  const TrackCov A = cv_transition(0.5f);
  EXPECT_LT((P2 - A * P * A.transpose()).cwiseAbs().maxCoeff(), 1e-5f);
  const TrackCov Q = cv_process_noise(0.1f, 2.0f, 0.05f);
  EXPECT_TRUE(TrackFilter::is_positive_definite(Q));
  EXPECT_NEAR(Q(kPx, kPx), 2.0f * 0.001f / 3.0f, 1e-9);
  EXPECT_NEAR(Q(kVx, kVx), 0.2f, 1e-7);
}

TEST(Measurement, TangentialVelocityEquations8To10) {
  // A target at r = 10 m moving purely tangentially at 2 m/s toward +azimuth, starting at az 0.
  const float r = 10.0f, v = 2.0f, dt = 0.05f;
  const float az1 = 2.0f * std::asin(v * dt / (2.0f * r));  // chord of length v*dt
  PreviousCentroid prev{r, 0.0f, 1.0};
  ClusterFeatures c;
  c.azimuth_rad = az1;
  c.range_m = r;
  c.px_m = r * std::sin(az1);
  c.py_m = r * std::cos(az1);
  c.vr_mps = 0.0f;
  MeasurementNoise noise;
  noise.xi = 1.0f;
  TrackState z;
  TrackCov R;
  cluster_measurement(c, prev, 1.0 + dt, noise, &z, &R);
  // At az1 the tangential direction is (cos az1, -sin az1).
  EXPECT_NEAR(z(kVx), v * std::cos(az1), 2e-3);
  EXPECT_NEAR(z(kVy), -v * std::sin(az1), 2e-3);
  noise.xi = 0.5f;
  cluster_measurement(c, prev, 1.0 + dt, noise, &z, &R);
  EXPECT_NEAR(z(kVx), 0.5f * v * std::cos(az1), 2e-3);
  // R is symmetric PD, with the radial direction tighter than the tangential one.
  const Eigen::Vector2f ur(std::sin(az1), std::cos(az1)), ut(std::cos(az1), -std::sin(az1));
  const Eigen::Matrix2f Rv = R.block<2, 2>(kVx, kVx);
  EXPECT_NEAR(ur.dot(Rv * ur), noise.vr_sigma_mps * noise.vr_sigma_mps, 1e-5);
  EXPECT_GT(ut.dot(Rv * ut), 1.0f);
}

ClusterFeatures make_cluster(float x, float y, float vr, float amp = 15.0f, float half = 0.3f) {
  ClusterFeatures c;
  c.px_m = x;
  c.py_m = y;
  c.vr_mps = vr;
  c.amplitude_db = amp;
  c.bx_max_m = x + half;
  c.bx_min_m = x - half;
  c.by_max_m = y + half;
  c.by_min_m = y - half;
  c.area_m2 = 4 * half * half;
  c.count = 4;
  c.range_m = std::hypot(x, y);
  c.azimuth_rad = std::atan2(x, y);
  return c;
}

TEST(Similarity, TermsFollowEquations2To7AndClip) {
  SimilarityParams p;
  const ClusterFeatures a = make_cluster(0, 10, 1.0f, 20.0f, 0.5f);
  ClusterFeatures b = make_cluster(0.5f, 10, 1.3f, 15.0f, 0.5f);
  b.area_m2 = 1.5f;
  const SimilarityTerms s = similarity(a, b, p);
  EXPECT_NEAR(s.distance, 1.0f - 0.5f / p.d_thres_m, 1e-6);
  EXPECT_NEAR(s.velocity, 1.0f - 0.3f / p.v_thres_mps, 1e-6);
  EXPECT_NEAR(s.area, 1.0f - 0.5f / p.area_thres_m2, 1e-6);
  EXPECT_NEAR(s.overlap, 0.5f / 1.5f, 1e-6);  // 0.5x1 overlap over 1.5 union
  EXPECT_NEAR(s.amplitude, 1.0f - 5.0f / 20.0f, 1e-6);
  EXPECT_NEAR(s.total,
              p.w_distance * s.distance + p.w_velocity * s.velocity + p.w_area * s.area +
                  p.w_overlap * s.overlap + p.w_amplitude * s.amplitude,
              1e-6);
  const SimilarityTerms far = similarity(a, make_cluster(30, 10, -9.0f, 1.0f), p);
  EXPECT_EQ(far.distance, 0.0f);
  EXPECT_EQ(far.velocity, 0.0f);
  EXPECT_EQ(far.overlap, 0.0f);
  EXPECT_GE(far.amplitude, 0.0f);
}

TEST(Similarity, ContainedViewsScoreTheContainmentRatio) {
  // A 1 x 1 box inside a 2 x 4 box: IoU 1/8, containment 1; area terms 1 - 7/8 and 1.
  ClusterFeatures small = make_cluster(0, 10, 0.0f, 20.0f, 0.5f);
  ClusterFeatures big = make_cluster(0, 11, 0.0f, 20.0f, 1.0f);
  big.by_min_m = 9.0f;
  big.by_max_m = 13.0f;
  big.area_m2 = 8.0f;
  EXPECT_NEAR(box_containment(small, big), 1.0f, 1e-6);
  EXPECT_NEAR(box_containment(big, small), 1.0f, 1e-6);
  SimilarityParams p;
  const SimilarityTerms off = similarity(small, big, p);
  EXPECT_NEAR(off.overlap, 1.0f / 8.0f, 1e-6);
  EXPECT_NEAR(off.area, 1.0f - 7.0f / p.area_thres_m2, 1e-6);
  p.containment_weight = 0.5f;
  const SimilarityTerms half = similarity(small, big, p);
  EXPECT_NEAR(half.overlap, 0.5f * (1.0f / 8.0f) + 0.5f, 1e-6);
  EXPECT_NEAR(half.area, 0.5f * (1.0f - 7.0f / p.area_thres_m2) + 0.5f, 1e-6);
  EXPECT_NEAR(half.distance, off.distance, 1e-6);
  EXPECT_NEAR(half.total - off.total,
              p.w_area * (half.area - off.area) + p.w_overlap * (half.overlap - off.overlap), 1e-6);
  // Half of the small box outside the big one: containment 1/2; disjoint boxes: 0.
  ClusterFeatures shifted = small;
  shifted.bx_min_m = 0.5f;
  shifted.bx_max_m = 1.5f;
  EXPECT_NEAR(box_containment(shifted, big), 0.5f, 1e-6);
  EXPECT_EQ(box_containment(make_cluster(10, 10, 0.0f), big), 0.0f);
  ClusterFeatures empty = small;
  empty.bx_max_m = empty.bx_min_m;
  EXPECT_EQ(box_containment(empty, big), 0.0f);
  // Only for extended objects: below containment_min_area_m2 (larger box 8 m2) the paper's terms.
  p.containment_min_area_m2 = 8.5f;
  const SimilarityTerms small_objects = similarity(small, big, p);
  EXPECT_EQ(small_objects.overlap, off.overlap);
  EXPECT_EQ(small_objects.area, off.area);
  p.containment_min_area_m2 = 8.0f;
  EXPECT_EQ(similarity(small, big, p).overlap, half.overlap);
}

TEST(TrackerParams, FlatNamesReachEveryFieldOnce) {
  std::size_t n = 0;
  const TrackerParamField* fields = tracker_param_fields(&n);
  ASSERT_EQ(n, 81u);  // 67 values and 14 enabled flags
  TrackerParams p;
  std::vector<const void*> seen;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < i; ++j) EXPECT_STRNE(fields[i].name, fields[j].name);
    const void* ref = fields[i].ref(p);
    EXPECT_EQ(std::count(seen.begin(), seen.end(), ref), 0) << fields[i].name;
    seen.push_back(ref);
    EXPECT_GE(static_cast<const char*>(ref), reinterpret_cast<const char*>(&p));
    EXPECT_LT(static_cast<const char*>(ref), reinterpret_cast<const char*>(&p + 1));
  }
  // A bad value set through a flat name is reported under that name.
  for (std::size_t i = 0; i < n; ++i) {
    if (fields[i].kind != TrackerParamField::kFloat) continue;
    TrackerParams q;
    *static_cast<float*>(fields[i].ref(q)) = std::numeric_limits<float>::quiet_NaN();
    const Status s = q.validate();
    EXPECT_FALSE(s.is_ok()) << fields[i].name;
    const std::string field = s.field();
    EXPECT_NE(field.find(fields[i].name), std::string::npos) << fields[i].name << " -> " << field;
  }
}

TEST(TrackerParams, PaperDisablesEveryExtendedRuleOnly) {
  const TrackerParams p = TrackerParams::paper(), d;
  EXPECT_TRUE(p.validate().is_ok());
  for (bool on :
       {p.box_centre.enabled, p.extent_memory.enabled, p.extent_match.enabled, p.motion.enabled,
        p.containment.enabled, p.fragments.enabled, p.static_merge.enabled, p.static_extent.enabled,
        p.moving_merge.enabled, p.hold_out.enabled, p.duplicates.enabled, p.birth_exclusion.enabled,
        p.merged_coast.enabled})
    EXPECT_FALSE(on);
  EXPECT_EQ(p.association.w_distance, d.association.w_distance);
  EXPECT_EQ(p.management.confirm_hits, d.management.confirm_hits);
  EXPECT_EQ(p.filter.xi, d.filter.xi);
}

TEST(TrackerParams, RejectsBadWeightsAndFields) {
  TrackerParams p;
  EXPECT_TRUE(p.validate().is_ok());
  p.association.w_area = 0.2f;
  EXPECT_STREQ(p.validate().field(), "w_distance+w_velocity+w_area+w_overlap+w_amplitude");
  p = TrackerParams();
  p.association.w_overlap = -0.1f;
  p.association.w_amplitude = 0.4f;
  EXPECT_STREQ(p.validate().field(), "w_overlap");
  p = TrackerParams();
  p.filter.xi = 1.5f;
  EXPECT_STREQ(p.validate().field(), "xi");
  p = TrackerParams();
  p.management.confirm_window = 2;
  EXPECT_STREQ(p.validate().field(), "confirm_window");
  p = TrackerParams();
  p.box_centre.weight = 1.5f;
  EXPECT_STREQ(p.validate().field(), "box_centre_weight");
  p = TrackerParams();
  p.extent_memory.memory_s = -1.0f;
  EXPECT_STREQ(p.validate().field(), "extent_memory_s");
  p = TrackerParams{};
  p.containment.weight = 1.5f;
  EXPECT_STREQ(p.validate().field(), "containment_weight");
  p.containment.weight = -0.1f;
  EXPECT_STREQ(p.validate().field(), "containment_weight");
  p = TrackerParams{};
  p.containment.min_area_m2 = -1.0f;
  EXPECT_STREQ(p.validate().field(), "containment_min_area_m2");
  p = TrackerParams();
  p.static_merge.margin_m = -1.0f;
  EXPECT_STREQ(p.validate().field(), "static_merge_margin_m");
  p = TrackerParams();
  p.moving_merge.margin_m = -1.0f;
  EXPECT_STREQ(p.validate().field(), "moving_merge_margin_m");
  p = TrackerParams();
  p.moving_merge.speed_mps = std::numeric_limits<float>::quiet_NaN();
  EXPECT_STREQ(p.validate().field(), "moving_merge_speed_mps");
  p = TrackerParams();
  p.moving_merge.duplicate_max_hits = -1;
  EXPECT_STREQ(p.validate().field(), "moving_duplicate_max_hits");
  p = TrackerParams();
  p.extent_match.min_area_m2 = -1.0f;
  EXPECT_STREQ(p.validate().field(), "extent_match_min_area_m2");
  p = TrackerParams();
  p.management.confirm_window = 2;
  Tracker tr;
  EXPECT_FALSE(tr.configure(TrackerCapacity{}, p).is_ok());
}

struct Rig {
  Tracker tracker;
  TrackFrame frame;
  explicit Rig(TrackerParams p = TrackerParams(), TrackerCapacity cap = TrackerCapacity()) {
    EXPECT_TRUE(tracker.configure(cap, p).is_ok());
    frame.configure(cap);
  }
  Status step(const std::vector<ClusterFeatures>& c, double t, const EgoMotion* ego = nullptr) {
    return tracker.step(c.data(), c.size(), t, ego, &frame);
  }
};

TEST(Tracker, SingleTargetConfirmsWithinNAndKeepsOneId) {
  TrackerParams p;
  Rig rig(p);
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0.0f, 0.08f);
  std::uint64_t id = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.05 * k;
    const float x = -5.0f + 1.0f * static_cast<float>(t), y = 12.0f + 0.5f * static_cast<float>(t);
    const float az = std::atan2(x, y);
    const float vr = 1.0f * std::sin(az) + 0.5f * std::cos(az);
    ASSERT_TRUE(rig.step({make_cluster(x + n(rng), y + n(rng), vr + n(rng))}, t).is_ok());
    ASSERT_EQ(rig.frame.tracks.size(), 1u) << k;
    const TrackRecord& r = rig.frame.tracks[0];
    if (k == 0) id = r.id;
    EXPECT_EQ(r.id, id);
    if (k + 1 >= p.management.confirm_hits) {
      EXPECT_EQ(r.status, TrackStatus::kConfirmed) << k;
    }
  }
  const TrackRecord& r = rig.frame.tracks[0];
  EXPECT_NEAR(r.state[kVx], 1.0f, 0.1f);
  EXPECT_NEAR(r.state[kVy], 0.5f, 0.1f);
  EXPECT_TRUE(r.moving);
}

// Deletion counts seconds: the same max_coast_s deletes after 6 missed frames at 20 Hz and after
// 3 at 10 Hz (the first frame at which the track has been unmatched for max_coast_s).
TEST(Tracker, CoastsThenDeletesAfterMaxCoastSecondsAtAnyRate) {
  for (const double period : {0.05, 0.1}) {
    TrackerParams p = TrackerParams::paper();
    ASSERT_FLOAT_EQ(p.management.max_coast_s, 0.3f);
    const int frames_to_delete = static_cast<int>(std::lround(0.3 / period));
    Rig rig(p);
    double t = 0;
    for (int k = 0; k < 10; ++k, t += period)
      ASSERT_TRUE(rig.step({make_cluster(0, 10, 0)}, t).is_ok());
    const std::uint64_t id = rig.frame.tracks[0].id;
    for (int k = 1; k <= frames_to_delete; ++k, t += period) {
      ASSERT_TRUE(rig.step({}, t).is_ok());
      if (k < frames_to_delete) {
        ASSERT_EQ(rig.frame.tracks.size(), 1u) << period << " " << k;
        EXPECT_EQ(rig.frame.tracks[0].status, TrackStatus::kCoasting);
        EXPECT_EQ(rig.frame.tracks[0].misses, k);
      } else {
        EXPECT_EQ(rig.frame.tracks.size(), 0u) << period;
      }
    }
    ASSERT_TRUE(rig.step({make_cluster(0, 10, 0)}, t).is_ok());
    EXPECT_GT(rig.frame.tracks[0].id, id);  // ids never reused
  }
}

TEST(Tracker, DroppedFramesUseTimeStamps) {
  Rig rig;
  double t = 0;
  for (int k = 0; k < 40; ++k, t += 0.05)
    ASSERT_TRUE(rig.step({make_cluster(-4.0f + 2.0f * static_cast<float>(t), 10, 0)}, t).is_ok());
  // Three frames lost: the next cluster is 0.4 m further; the prediction over 0.2 s meets it.
  t += 0.15;
  ASSERT_TRUE(rig.step({make_cluster(-4.0f + 2.0f * static_cast<float>(t), 10, 0)}, t).is_ok());
  ASSERT_EQ(rig.frame.tracks.size(), 1u);
  EXPECT_EQ(rig.frame.tracks[0].misses, 0);
  EXPECT_EQ(rig.frame.tracks[0].hits, 41);
}

TEST(Tracker, BadInputIsRejectedAndChangesNothing) {
  Rig rig;
  ASSERT_TRUE(rig.step({make_cluster(0, 10, 0)}, 1.0).is_ok());
  const Status back = rig.step({make_cluster(0, 10, 0)}, 0.5);
  EXPECT_EQ(back.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(back.field(), "time_s");
  EXPECT_FALSE(rig.step({make_cluster(0, 10, 0)}, 1.0).is_ok());  // equal time
  ClusterFeatures bad = make_cluster(0, 10, 0);
  bad.vr_mps = std::numeric_limits<float>::quiet_NaN();
  const Status nan = rig.step({bad}, 1.05);
  EXPECT_STREQ(nan.field(), "clusters");
  EXPECT_EQ(rig.tracker.num_tracks(), 1u);
  ASSERT_TRUE(rig.step({make_cluster(0, 10, 0)}, 1.05).is_ok());
  EXPECT_EQ(rig.frame.tracks[0].hits, 2);
  TrackFrame small;
  TrackerCapacity c;
  c.max_tracks = 1;
  small.configure(c);
  EXPECT_EQ(rig.tracker.step(nullptr, 0, 2.0, nullptr, &small).code(), StatusCode::kIoError);
}

TEST(Tracker, CapacityPolicyWhenFull) {
  TrackerCapacity cap;
  cap.max_tracks = 3;
  cap.max_clusters = 4;
  Rig rig(TrackerParams(), cap);
  std::vector<ClusterFeatures> cs;
  for (int i = 0; i < 6; ++i)
    cs.push_back(make_cluster(-10.0f + 4.0f * static_cast<float>(i), 10, 0));
  ASSERT_TRUE(rig.step(cs, 0.0).is_ok());
  EXPECT_EQ(rig.frame.tracks.size(), 3u);
  EXPECT_EQ(rig.frame.stats.clusters_ignored, 2u);
  EXPECT_EQ(rig.frame.stats.births_dropped, 1u);
}

// 50 tracks x 100 clusters, the benchmark's scene, for the allocation test.
std::vector<ClusterFeatures> scene(std::mt19937& rng, int targets, int clutter, double t) {
  std::vector<ClusterFeatures> cs;
  std::normal_distribution<float> n(0.0f, 0.05f);
  std::uniform_real_distribution<float> ux(-30.0f, 30.0f), uy(2.0f, 60.0f), uv(-5.0f, 5.0f);
  for (int i = 0; i < targets; ++i) {
    const float x = -30.0f + 60.0f * static_cast<float>(i) / static_cast<float>(targets) +
                    0.5f * static_cast<float>(t);
    const float y = 5.0f + static_cast<float>((i * 37) % 50);
    cs.push_back(make_cluster(x + n(rng), y + n(rng), 0.5f * std::sin(std::atan2(x, y))));
  }
  for (int i = 0; i < clutter; ++i) cs.push_back(make_cluster(ux(rng), uy(rng), uv(rng), 8.0f));
  return cs;
}

TEST(Tracker, StepDoesNotAllocate) {
  for (int mode = 0; mode < 4; ++mode) {
    TrackerParams p;
    p.association.associator =
        mode & 1 ? Associator::kMahalanobisGnn : Associator::kWeightedSimilarity;
    p.association.solver = mode & 2 ? AssignmentSolver::kGreedy : AssignmentSolver::kOptimal;
    if (mode == 1) p.static_merge.margin_m = 2.5f;           // the optional static merging path too
    if (mode == 2) p.filter.meas_azimuth_sigma_rad = 0.02f;  // and the cross-range noise
    if (mode == 2) p.containment.weight = 1.0f;              // and the contained-views similarity
    if (mode == 3) p.merged_coast.coast_s = 1.0f;            // and the merged-coast rule
    TrackerCapacity cap;
    cap.diagnostics = mode == 0;
    Rig rig(p, cap);
    StageTimings tm;
    if (mode == 3) rig.tracker.set_timing(steady_stage_clock(), &tm);  // and the timing laps
    std::mt19937 rng(5);
    std::vector<std::vector<ClusterFeatures>> frames;
    for (int k = 0; k < 30; ++k) frames.push_back(scene(rng, 50, 50, 0.05 * k));
    fmcwtrack::test::AllocationScope scope;
    for (int k = 0; k < 30; ++k)
      ASSERT_TRUE(rig.tracker
                      .step(frames[static_cast<std::size_t>(k)].data(),
                            frames[static_cast<std::size_t>(k)].size(), 0.05 * k, nullptr,
                            &rig.frame)
                      .is_ok());
    EXPECT_EQ(scope.allocations(), 0u) << "mode " << mode;
    EXPECT_GE(rig.frame.tracks.size(), 50u);
  }
}

std::uint64_t fake_ticks(void* context) noexcept {
  return *static_cast<std::uint64_t*>(context) += 7;
}

TEST(Tracker, StageTimingLapsEveryStep) {
  Rig rig;
  std::uint64_t counter = 0;
  StageTimings tm;
  rig.tracker.set_timing(StageClock{&fake_ticks, &counter}, &tm);
  std::mt19937 rng(6);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(rig.step(scene(rng, 5, 5, 0.05 * k), 0.05 * k).is_ok());
  for (StageId id : {StageId::kPredict, StageId::kAssociate, StageId::kUpdate, StageId::kManage}) {
    EXPECT_EQ(tm.calls_of(id), 10u) << stage_name(id);
    EXPECT_EQ(tm.ticks_of(id), 70u) << stage_name(id);  // one 7-tick lap per step
  }
  EXPECT_EQ(tm.calls_of(StageId::kCluster), 0u);
  // A failed step laps nothing; switching off reads no clock.
  EXPECT_FALSE(rig.step({}, 0.0).is_ok());
  EXPECT_EQ(tm.calls_of(StageId::kPredict), 10u);
  rig.tracker.set_timing(StageClock{}, &tm);
  const std::uint64_t before = counter;
  ASSERT_TRUE(rig.step({}, 1.0).is_ok());
  EXPECT_EQ(counter, before);
}

TEST(Tracker, ExtremeClusterSpreadKeepsTheNearestCandidates) {
  // The x bucket index is coarse when one cluster lies far away: candidates must not change.
  Rig rig;
  const float vr = 0.0f;  // moving across the line of sight
  for (int k = 0; k < 10; ++k) {
    const double t = 0.05 * k;
    std::vector<ClusterFeatures> c = {make_cluster(-9.0e4f, 1.0e5f, 0.0f),
                                      make_cluster(0.02f * static_cast<float>(k), 10.0f, vr),
                                      make_cluster(9.0e4f, 1.0e5f, 0.0f)};
    ASSERT_TRUE(rig.step(c, t).is_ok());
  }
  std::size_t near = 0;
  for (std::size_t i = 0; i < rig.frame.tracks.size(); ++i) {
    const TrackRecord& r = rig.frame.tracks[i];
    if (std::fabs(r.state[kPy] - 10.0f) < 1.0f) {
      ++near;
      EXPECT_EQ(r.hits, 10);
    }
  }
  EXPECT_EQ(near, 1u);
}

TEST(Tracker, MergedCoastKeepsATrackHiddenInAnotherTracksCluster) {
  // Two targets 1.2 m apart in x, moving in +y at 1.0 and 1.6 m/s (level at frame 20); from
  // frame 20 on the clustering merges them into one cluster. With merged_coast_s = 1 s the
  // track left without a cluster coasts, hidden inside the other's cluster, past K = 6 misses
  // (and past max_coast_s = 0.5 s) until 1 s after its last hit; without the rule it goes after
  // K misses.
  for (const float merged_coast_s : {0.0f, 1.0f}) {
    TrackerParams p;
    p.merged_coast.coast_s = merged_coast_s;
    // Off here: 1.2 m apart with radial velocities 0.6 m/s apart, the two young tracks would be
    // one rigid object for the rigid-body duplicate rule (see RigidBody* below).
    p.moving_merge.margin_m = 0.0f;
    Rig rig(p);
    std::vector<std::uint64_t> ids_before, ids_after;
    for (int k = 0; k < 36; ++k) {
      const double t = 0.05 * k;
      const float xa = -0.6f, xb = 0.6f;
      const float ya = 11.0f + 1.0f * static_cast<float>(t);
      const float yb = 10.4f + 1.6f * static_cast<float>(t);
      const float vra = 1.0f * std::cos(std::atan2(xa, ya)),
                  vrb = 1.6f * std::cos(std::atan2(xb, yb));
      std::vector<ClusterFeatures> c;
      if (k >= 20) {
        ClusterFeatures m = make_cluster(0.0f, 0.5f * (ya + yb), 0.5f * (vra + vrb));
        m.bx_min_m = xa - 0.3f;
        m.bx_max_m = xb + 0.3f;
        m.by_min_m = std::min(ya, yb) - 0.3f;
        m.by_max_m = std::max(ya, yb) + 0.3f;
        m.area_m2 = (m.bx_max_m - m.bx_min_m) * (m.by_max_m - m.by_min_m);
        c.push_back(m);
      } else {
        c.push_back(make_cluster(xa, ya, vra));
        c.push_back(make_cluster(xb, yb, vrb));
      }
      ASSERT_TRUE(rig.step(c, t).is_ok());
      std::vector<std::uint64_t> ids;
      for (std::size_t i = 0; i < rig.frame.tracks.size(); ++i)
        if (rig.frame.tracks[i].status != TrackStatus::kTentative)
          ids.push_back(rig.frame.tracks[i].id);
      if (k == 19) ids_before = ids;
      if (k == 35) ids_after = ids;  // 16 misses, 0.8 s after the last hit
    }
    ASSERT_EQ(ids_before.size(), 2u);
    if (merged_coast_s > 0.0f) {
      EXPECT_EQ(ids_after, ids_before) << "the hidden track is still there";
    } else {
      EXPECT_EQ(ids_after.size(), 1u) << "the track without a cluster was deleted after K misses";
    }
  }
  TrackerParams bad;
  bad.merged_coast.coast_s = -1.0f;
  EXPECT_STREQ(bad.validate().field(), "merged_coast_s");
}

TEST(TrackManager, FieldOfViewMatchesAtan2) {
  TrackerParams p;
  p.management.fov_min_range_m = 1.0f;
  p.management.fov_max_range_m = 50.0f;
  p.management.fov_max_azimuth_rad = 1.0f;
  TrackManager m;
  m.configure(p);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-60.0f, 60.0f);
  for (int k = 0; k < 2000; ++k) {
    const float x = u(rng), y = u(rng);
    const float r = std::hypot(x, y);
    const bool expect = r >= 1.0f && r <= 50.0f && std::fabs(std::atan2(x, y)) <= 1.0f;
    if (std::fabs(std::fabs(std::atan2(x, y)) - 1.0f) < 1e-4f) continue;  // float ties
    EXPECT_EQ(m.in_fov(x, y), expect) << x << " " << y;
  }
}

TEST(TrackManager, MovingNeedsASignificantSpeedAndHasHysteresis) {
  TrackerParams p;  // defaults: 0.5 m/s, hysteresis 0.2 m/s, significance 3 sigma
  TrackManager m;
  m.configure(p);
  Track t;
  t.moving = false;
  // Velocity covariance: sigma_x, sigma_y and their correlation rho.
  auto set_sigma = [&t](float sx, float sy, float rho) {
    TrackFilter::StateCov P = TrackFilter::StateCov::Identity();
    P(kVx, kVx) = sx * sx;
    P(kVy, kVy) = sy * sy;
    P(kVx, kVy) = P(kVy, kVx) = rho * sx * sy;
    ASSERT_TRUE(t.kf.init(TrackFilter::State::Zero(), P).is_ok());
  };
  set_sigma(0.3f, 0.01f, 0.0f);
  m.update_moving(&t, 0.7f, 0.0f);  // 0.7 m/s but sigma 0.3 along it: 2.3 sigma
  EXPECT_FALSE(t.moving);
  m.update_moving(&t, 0.0f, 0.7f);  // the same speed along y, where sigma is 0.01
  EXPECT_TRUE(t.moving);
  t.moving = false;
  // Along the diagonal the projected variance is (sx^2 + sy^2)/2 + rho sx sy: with rho 0.9,
  // 0.09 + 0.081 -> sigma 0.41, so speed 0.707 is 1.7 sigma; with rho -0.9, 0.09 - 0.081 ->
  // sigma 0.095, 7.4 sigma.
  set_sigma(0.3f, 0.3f, 0.9f);
  m.update_moving(&t, 0.5f, 0.5f);
  EXPECT_FALSE(t.moving);
  set_sigma(0.3f, 0.3f, -0.9f);
  m.update_moving(&t, 0.5f, 0.5f);
  EXPECT_TRUE(t.moving);
  set_sigma(1.0f, 1.0f, 0.0f);
  m.update_moving(&t, 0.35f, 0.0f);  // above 0.5 - 0.2: stays moving, whatever its variance
  EXPECT_TRUE(t.moving);
  m.update_moving(&t, 0.29f, 0.0f);
  EXPECT_FALSE(t.moving);
  set_sigma(0.001f, 0.001f, 0.0f);
  m.update_moving(&t, 0.45f, 0.0f);  // below the threshold, however certain
  EXPECT_FALSE(t.moving);
  p.management.moving_significance = 0.0f;  // off: the speed alone decides
  m.configure(p);
  set_sigma(10.0f, 10.0f, 0.0f);
  m.update_moving(&t, 0.7f, 0.0f);
  EXPECT_TRUE(t.moving);
  TrackerParams bad;
  bad.management.moving_significance = -1.0f;
  EXPECT_STREQ(bad.validate().field(), "moving_significance");
}

TEST(Tracker, DiagnosticsExplainMatches) {
  TrackerCapacity cap;
  cap.diagnostics = true;
  Rig rig(TrackerParams(), cap);
  ASSERT_TRUE(rig.step({make_cluster(0, 10, 0)}, 0.0).is_ok());
  ASSERT_TRUE(rig.step({make_cluster(0.1f, 10, 0), make_cluster(20, 10, 3)}, 0.05).is_ok());
  const TrackDiagnostics& d = rig.frame.diagnostics;
  EXPECT_EQ(d.rows, 1u);
  EXPECT_EQ(d.cols, 2u);
  EXPECT_EQ(d.track_reason[0], MatchReason::kMatched);
  EXPECT_EQ(d.cluster_reason[0], MatchReason::kMatched);
  EXPECT_EQ(d.cluster_reason[1], MatchReason::kNoCandidate);
  EXPECT_NEAR(d.distance[0], 1.0f - 0.1f / TrackerParams().association.d_thres_m, 0.02f);
  EXPECT_EQ(d.gated[1], 0);
}

// Extent memory and the box-centre measurement point: a static object 4 m deep whose far part
// is seen only every other frame keeps its full box, and its centre, with the memory on.
TEST(Tracker, ExtentMemoryKeepsTheHiddenSide) {
  float depth[2] = {0.0f, 0.0f}, centre[2] = {0.0f, 0.0f};
  for (int m = 0; m < 2; ++m) {
    TrackerParams p;
    p.extent_memory.memory_s = m == 0 ? 0.0f : 0.5f;
    Rig rig(p);
    for (int k = 0; k < 40; ++k) {
      ClusterFeatures c = make_cluster(0.0f, 10.5f, 0.0f, 20.0f, 0.5f);
      // Even frames: the whole object, y 10 .. 14, plots mostly on the near face (mean 10.5);
      // odd frames: only the near part, y 10 .. 12.
      c.by_max_m = k % 2 == 0 ? 14.0f : 12.0f;
      c.area_m2 = (c.bx_max_m - c.bx_min_m) * (c.by_max_m - c.by_min_m);
      ASSERT_TRUE(rig.step({c}, 0.05 * k).is_ok());
    }
    ASSERT_EQ(rig.frame.tracks.size(), 1u);
    const float* x = rig.frame.tracks[0].state;
    depth[m] = x[state_index::kByMax] - x[state_index::kByMin];
    centre[m] = x[state_index::kPy];
  }
  // Without memory the box is the average of 4 m and 2 m; with it, nearer the 4 m seen.
  EXPECT_NEAR(depth[0], 3.0f, 0.2f);
  EXPECT_GT(depth[1], depth[0] + 0.15f);
  // The measured point is the box centre (box_centre_weight 1), not the plot mean 10.5, and
  // the memory moves it toward the hidden side.
  EXPECT_GT(centre[0], 10.8f);
  EXPECT_GT(centre[1], centre[0] + 0.07f);
}

TEST(Tracker, ContainedViewsMatchAFaceTrackToTheWholeObject) {
  // A track seen only by its front face (2 x 0.6 m at y 10 .. 10.6) then gets the cluster of the
  // whole car (2 x 4.5 m, y 10 .. 14.5): centres 1.95 m apart, IoU 0.13, area difference 7.8 m2.
  // The paper's similarity (~0.54) is below the 0.6 gate; the contained view (~0.77) is not.
  for (int m = 0; m < 2; ++m) {
    TrackerParams p;
    p.containment.weight = m == 0 ? 0.0f : 1.0f;
    p.extent_memory.memory_s = 0.0f;
    Rig rig(p);
    ClusterFeatures face = make_cluster(0.0f, 10.3f, 0.0f, 20.0f, 1.0f);
    face.by_min_m = 10.0f;
    face.by_max_m = 10.6f;
    face.area_m2 = 2.0f * 0.6f;
    int k = 0;
    for (; k < 10; ++k) ASSERT_TRUE(rig.step({face}, 0.05 * k).is_ok());
    ASSERT_EQ(rig.frame.tracks.size(), 1u);
    const std::uint64_t id = rig.frame.tracks[0].id;
    ClusterFeatures car = face;
    car.by_max_m = 14.5f;
    car.py_m = 12.25f;
    car.area_m2 = 2.0f * 4.5f;
    ASSERT_TRUE(rig.step({car}, 0.05 * k).is_ok());
    ASSERT_GE(rig.frame.tracks.size(), 1u);
    EXPECT_EQ(rig.frame.tracks[0].id, id);
    if (m == 0) {
      EXPECT_EQ(rig.frame.tracks[0].misses, 1) << "the paper's terms should not match";
      EXPECT_EQ(rig.frame.tracks[0].cluster, -1);
    } else {
      EXPECT_EQ(rig.frame.tracks[0].misses, 0) << "contained view should match";
      EXPECT_EQ(rig.frame.tracks[0].cluster, 0);
      EXPECT_EQ(rig.frame.tracks.size(), 1u);
    }
  }
  // containment_moving_only: the face track is static (vr 0, not moving): the paper's terms.
  TrackerParams p;
  p.containment.weight = 1.0f;
  p.containment.moving_only = true;
  p.extent_memory.memory_s = 0.0f;
  Rig rig(p);
  ClusterFeatures face = make_cluster(0.0f, 10.3f, 0.0f, 20.0f, 1.0f);
  face.by_min_m = 10.0f;
  face.by_max_m = 10.6f;
  face.area_m2 = 2.0f * 0.6f;
  int k = 0;
  for (; k < 10; ++k) ASSERT_TRUE(rig.step({face}, 0.05 * k).is_ok());
  ASSERT_FALSE(rig.frame.tracks[0].moving);
  ClusterFeatures car = face;
  car.by_max_m = 14.5f;
  car.py_m = 12.25f;
  car.area_m2 = 2.0f * 4.5f;
  ASSERT_TRUE(rig.step({car}, 0.05 * k).is_ok());
  EXPECT_EQ(rig.frame.tracks[0].misses, 1);
}

// Two pieces of one car crossing at y = 18 m from x = -14 m, +x at 5 m/s (2 s: never at
// broadside, so the pieces show Doppler): the rear (1.5 m wide) and, 2.6 m
// ahead, the front (1 m wide), with a 1.35 m gap between their boxes. Each piece's radial
// velocity is the car's velocity on its own line of sight, so the two differ by ~0.6 m/s.
ClusterFeatures car_piece(double t, float offset_m, float half_m, float vr_bias = 0.0f) {
  const float x = -14.0f + 5.0f * static_cast<float>(t) + offset_m, y = 18.0f;
  ClusterFeatures c =
      make_cluster(x, y, 5.0f * std::sin(std::atan2(x, y)) + vr_bias, 20.0f, half_m);
  c.by_min_m = y - 0.3f;
  c.by_max_m = y + 0.3f;
  c.area_m2 = 2.0f * half_m * 0.6f;
  return c;
}

std::size_t confirmed_tracks(const TrackFrame& f) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < f.tracks.size(); ++i)
    n += f.tracks[i].status != TrackStatus::kTentative ? 1u : 0u;
  return n;
}

TEST(Tracker, RigidBodyFragmentsJoinAMovingTrack) {
  // The front piece appears at frame 15, when the rear's track is confirmed and moving. With the
  // rule it is a fragment of that track (no new track; the box spans both pieces); with its
  // radial velocity 1.5 m/s off the car's, or with the rule off, it seeds a track of its own.
  for (int m = 0; m < 3; ++m) {
    TrackerParams p;
    if (m == 2) p.moving_merge.margin_m = 0.0f;
    TrackerCapacity cap;
    cap.diagnostics = true;
    Rig rig(p, cap);
    for (int k = 0; k < 40; ++k) {
      const double t = 0.05 * k;
      std::vector<ClusterFeatures> c = {car_piece(t, 0.0f, 0.75f)};
      if (k >= 15) c.push_back(car_piece(t, 2.6f, 0.5f, m == 1 ? 1.5f : 0.0f));
      ASSERT_TRUE(rig.step(c, t).is_ok());
      if (k == 14) {
        ASSERT_TRUE(rig.frame.tracks.size() == 1 && rig.frame.tracks[0].moving);
      }
      if (m == 0 && k >= 15) {  // one piece matched, the other merged into the same track
        const MatchReason r0 = rig.frame.diagnostics.cluster_reason[0],
                          r1 = rig.frame.diagnostics.cluster_reason[1];
        EXPECT_TRUE((r0 == MatchReason::kMatched && r1 == MatchReason::kMergedFragment) ||
                    (r1 == MatchReason::kMatched && r0 == MatchReason::kMergedFragment))
            << k;
      }
    }
    if (m == 0) {
      ASSERT_EQ(rig.frame.tracks.size(), 1u);
      const float* x = rig.frame.tracks[0].state;
      const float front = -14.0f + 5.0f * 0.05f * 39 + 2.6f + 0.5f;
      EXPECT_NEAR(x[state_index::kBxMax], front, 0.3f) << "the box reaches the front piece";
      // The centroid jumped forward when the front piece joined; the filter has absorbed most of
      // that step 25 frames later.
      EXPECT_NEAR(x[state_index::kVx], 5.0f, 0.75f);
    } else {
      EXPECT_EQ(confirmed_tracks(rig.frame), 2u) << m;
    }
  }
}

TEST(Tracker, RigidBodyDuplicatesAreRemovedWhileYoung) {
  // Both pieces from the first frame, the front one 3.2 m ahead (a 1.95 m gap: beyond the plain
  // duplicate rule's 2 x fragment_margin_m): two tracks are born together. While the younger has
  // fewer than moving_duplicate_max_hits hits, each one's velocity gives the other's radial
  // velocity, so it goes; with the limit at 0 both stay.
  for (int m = 0; m < 2; ++m) {
    TrackerParams p;
    if (m == 1) p.moving_merge.duplicate_max_hits = 0;
    Rig rig(p);
    std::size_t most = 0;
    for (int k = 0; k < 40; ++k) {
      const double t = 0.05 * k;
      ASSERT_TRUE(rig.step({car_piece(t, 0.0f, 0.75f), car_piece(t, 3.2f, 0.5f)}, t).is_ok());
      if (k >= 10) most = std::max(most, confirmed_tracks(rig.frame));
    }
    EXPECT_EQ(most, m == 0 ? 1u : 2u);
  }
}

TEST(Tracker, RigidBodyRuleKeepsTwoMaturePedestriansCrossing) {
  // Two pedestrians cross at broadside, 0.6 m apart in y, at 1.4 m/s in opposite directions:
  // near x = 0 both radial velocities are ~0 and the rigid-body test passes. Two guards keep
  // them apart, each enough on its own: both tracks are mature (> moving_duplicate_max_hits
  // hits), and neither shows Doppler of its own (< moving_merge_min_doppler_mps). With both
  // guards off the younger track goes as a duplicate.
  for (int m = 0; m < 4; ++m) {
    TrackerParams p;
    if (m & 1) p.moving_merge.duplicate_max_hits = 1000;
    if (m & 2) p.moving_merge.min_doppler_mps = 0.0f;
    Rig rig(p);
    std::size_t fewest = 99;
    for (int k = 0; k < 90; ++k) {
      const double t = 0.05 * k;
      const float xa = -3.0f + 1.4f * static_cast<float>(t), ya = 10.0f;
      const float xb = 3.0f - 1.4f * static_cast<float>(t), yb = 10.6f;
      ClusterFeatures a = make_cluster(xa, ya, 1.4f * std::sin(std::atan2(xa, ya)), 20.0f, 0.25f);
      ClusterFeatures b = make_cluster(xb, yb, -1.4f * std::sin(std::atan2(xb, yb)), 20.0f, 0.25f);
      ASSERT_TRUE(rig.step({a, b}, t).is_ok());
      if (k >= 20) fewest = std::min(fewest, confirmed_tracks(rig.frame));
    }
    if (m < 3) {
      EXPECT_EQ(fewest, 2u) << m;
    } else {
      EXPECT_LT(fewest, 2u);
    }
  }
}

// A cluster with the box [x0, x1] x [y0, y1], its point at the box centre.
ClusterFeatures box_cluster(float x0, float x1, float y0, float y1, float vr) {
  ClusterFeatures c = make_cluster(0.5f * (x0 + x1), 0.5f * (y0 + y1), vr, 20.0f);
  c.bx_min_m = x0;
  c.bx_max_m = x1;
  c.by_min_m = y0;
  c.by_max_m = y1;
  c.area_m2 = (x1 - x0) * (y1 - y0);
  return c;
}

// Tracks `view(t, false)` (the whole object) for `frames` frames, then gives `view(t, true)`
// (a partial view) and returns the cluster the track matched then (-1: none). The track must be
// alone and, if `moving`, flagged moving before the partial view.
int matched_after_partial_view(const TrackerParams& p,
                               const std::function<ClusterFeatures(double, bool)>& view, int frames,
                               bool moving) {
  Rig rig(p);
  int k = 0;
  for (; k < frames; ++k) EXPECT_TRUE(rig.step({view(0.05 * k, false)}, 0.05 * k).is_ok());
  EXPECT_EQ(rig.frame.tracks.size(), 1u);
  if (rig.frame.tracks.size() != 1) return -2;
  EXPECT_EQ(rig.frame.tracks[0].moving, moving);
  EXPECT_TRUE(rig.step({view(0.05 * k, true)}, 0.05 * k).is_ok());
  return rig.frame.tracks.size() >= 1 ? rig.frame.tracks[0].cluster : -2;
}

TEST(Tracker, ExtentMatchKeepsAFaceOnTheWholeCarTrack) {
  // A track of a static car (2 x 4.5 m, y 10 .. 14.5, 9 m2) gets the front face alone (y 10 ..
  // 10.6): centres 1.95 m apart, IoU 0.13; the paper's similarity is below the gate. Completed
  // with the remembered extent, the face reads as the car and matches.
  const auto view = [](double, bool part) {
    return box_cluster(-1.0f, 1.0f, 10.0f, part ? 10.6f : 14.5f, 0.0f);
  };
  TrackerParams p;
  EXPECT_EQ(matched_after_partial_view(p, view, 10, false), 0);
  p.extent_match.min_area_m2 = 0.0f;
  EXPECT_EQ(matched_after_partial_view(p, view, 10, false), -1);
}

TEST(Tracker, ExtentMatchAnchorsAFastTracksPieceOnThePrediction) {
  // A car (4.5 x 1.8 m) crossing +x at 5 m/s, tracked whole, reaches broadside (centre x = 0);
  // then only the rear 1.75 m of its near side is seen. Completed away from the radar (x < 0:
  // toward -x) the piece reads as a car centred 2.5 m behind the prediction and does not match;
  // completed toward the predicted box it reads as the car, and matches (anchor speed 2.5 m/s).
  const auto view = [](double t, bool part) {
    const float xc = -2.5f + 5.0f * static_cast<float>(t);
    ClusterFeatures c = part ? box_cluster(xc - 2.25f, xc - 0.5f, 17.0f, 17.6f, 0.0f)
                             : box_cluster(xc - 2.25f, xc + 2.25f, 17.0f, 18.8f, 0.0f);
    c.vr_mps = 5.0f * std::sin(std::atan2(c.px_m, c.py_m));
    return c;
  };
  TrackerParams p;
  EXPECT_EQ(matched_after_partial_view(p, view, 10, true), 0);
  p.extent_match.anchor_speed_mps = 0.0f;
  EXPECT_EQ(matched_after_partial_view(p, view, 10, true), -1);
}

TEST(Tracker, ExtentMatchSkipsSlowMovers) {
  // The case of ExtentMatchKeepsAFaceOnTheWholeCarTrack with the object moving away at 1 m/s
  // (flagged moving, slower than extent_match_min_speed_mps = 2): the paper's comparison, no
  // match; with the speed limit at 0 the extent match applies.
  const auto view = [](double t, bool part) {
    const float y0 = 10.0f + 1.0f * static_cast<float>(t);
    return box_cluster(-1.0f, 1.0f, y0, y0 + (part ? 0.6f : 4.5f), 1.0f);
  };
  TrackerParams p;
  EXPECT_EQ(matched_after_partial_view(p, view, 20, true), -1);
  p.extent_match.min_speed_mps = 0.0f;
  EXPECT_EQ(matched_after_partial_view(p, view, 20, true), 0);
}

TEST(Tracker, MovingTrackHoldsOutAStaticLookingNeighbour) {
  // A pedestrian walks +x at 1.4 m/s along y = 10 m; from frame 20 a post (vr 0) stands 0.6 m
  // beside it at (-2.5, 10.6), inside its box grown by fragment_margin_m. There the pedestrian's
  // velocity gives a radial velocity of -0.33 m/s, so the post is no piece of it: with
  // hold_out_max_speed_mps = 2 it is held out (no merge, no birth) while it is near, and gets a
  // track of its own once the pedestrian has passed.
  // With the rule off (the default) it is merged as a fragment.
  for (int m = 0; m < 2; ++m) {
    TrackerParams p;
    if (m == 0) p.hold_out.max_speed_mps = 2.0f;
    TrackerCapacity cap;
    cap.diagnostics = true;
    Rig rig(p, cap);
    int merged = 0, held = 0;
    for (int k = 0; k < 60; ++k) {
      const double t = 0.05 * k;
      const float x = -4.0f + 1.4f * static_cast<float>(t);
      std::vector<ClusterFeatures> c = {
          make_cluster(x, 10.0f, 1.4f * std::sin(std::atan2(x, 10.0f)), 20.0f, 0.25f)};
      if (k >= 20) c.push_back(make_cluster(-2.5f, 10.6f, 0.0f, 25.0f, 0.2f));
      ASSERT_TRUE(rig.step(c, t).is_ok());
      if (k >= 20 && k < 24) {
        const MatchReason r = rig.frame.diagnostics.cluster_reason[1];
        merged += r == MatchReason::kMergedFragment ? 1 : 0;
        held += r == MatchReason::kBirthSuppressed ? 1 : 0;
      }
    }
    if (m == 0) {
      EXPECT_EQ(held, 4);
      EXPECT_EQ(confirmed_tracks(rig.frame), 2u) << "the post has a track of its own";
    } else {
      EXPECT_EQ(merged, 4);
    }
  }
}

// --- Time constants in seconds and the motion state ---------------------------------------------

// The amplitude smoothing is a time constant: after the same time, a step in amplitude has
// decayed by the same factor exp(-t / tau) at 10 Hz and at 20 Hz.
TEST(Tracker, AmplitudeSmoothingIsATimeConstantAtAnyRate) {
  const TrackerParams p;
  float decayed[2] = {0.0f, 0.0f};
  for (int r = 0; r < 2; ++r) {
    const double period = r == 0 ? 0.05 : 0.1;
    Rig rig(p);
    double t = 0.0;
    ASSERT_TRUE(rig.step({make_cluster(0, 10, 0, 10.0f)}, t).is_ok());
    for (int k = 1; k <= static_cast<int>(std::lround(1.0 / period)); ++k) {
      t = period * k;
      ASSERT_TRUE(rig.step({make_cluster(0, 10, 0, 30.0f)}, t).is_ok());
    }
    ASSERT_EQ(rig.frame.tracks.size(), 1u);
    decayed[r] = (30.0f - rig.frame.tracks[0].amplitude_db) / 20.0f;  // exp(-1 s / tau)
  }
  const float expected = std::exp(-1.0f / p.filter.amplitude_tau_s);
  EXPECT_NEAR(decayed[0], expected, 1e-5f);
  EXPECT_NEAR(decayed[1], expected, 1e-5f);
  // At 20 Hz the default gives the weight 0.3 per frame exactly (the paper preset's output).
  const float w =
      static_cast<float>(1.0 - std::exp(-0.05 / static_cast<double>(p.filter.amplitude_tau_s)));
  EXPECT_EQ(w, 0.3f);
}

// M-of-N counts frames, bounded in seconds: at 1/0.6 Hz five frames last 2.4 s, but a tentative
// track is deleted once it is older than confirm_max_s (1 s) without being confirmed.
TEST(Tracker, ConfirmationWindowIsBoundedInSeconds) {
  TrackerParams p;
  p.management.confirm_hits = 4;
  p.management.confirm_window = 5;
  for (const double period : {0.05, 0.6}) {
    Rig rig(p);
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(rig.step({make_cluster(0, 10, 0)}, period * k).is_ok());
    // Three hits: still tentative at 20 Hz (0.1 s old); 1.2 s old at the slow rate: deleted.
    if (period < 0.1) {
      ASSERT_EQ(rig.frame.tracks.size(), 1u);
      EXPECT_EQ(rig.frame.tracks[0].status, TrackStatus::kTentative);
    } else {
      EXPECT_EQ(rig.frame.tracks.size(), 0u);
    }
  }
}

// A walker: born static, moving once the flag is on and it has travelled start_travel_m, stopped
// when it stands (flag off), moving again after walking start_travel_m from where it stopped.
TEST(MotionState, WalkerGoesStaticMovingStoppedMoving) {
  TrackerParams p;
  Rig rig(p);
  double t = 0.0;
  float x = -3.0f;
  const float y = 12.0f;
  std::vector<MotionState> seen;
  float x_moving = 0.0f;
  auto step = [&](float vx) {
    x += vx * 0.05f;
    const float vr = vx * std::sin(std::atan2(x, y));
    ASSERT_TRUE(rig.step({make_cluster(x, y, vr)}, t).is_ok());
    t += 0.05;
    ASSERT_EQ(rig.frame.tracks.size(), 1u);
    const MotionState m = rig.frame.tracks[0].motion;
    if (seen.empty() || seen.back() != m) {
      seen.push_back(m);
      if (m == MotionState::kMoving && x_moving == 0.0f) x_moving = x;
    }
  };
  for (int k = 0; k < 60; ++k) step(1.5f);  // 3 s walking
  for (int k = 0; k < 80; ++k) step(0.0f);  // 4 s standing
  for (int k = 0; k < 60; ++k) step(1.5f);  // walking on
  const std::vector<MotionState> expected = {MotionState::kStatic, MotionState::kMoving,
                                             MotionState::kStopped, MotionState::kMoving};
  EXPECT_EQ(seen, expected);
  EXPECT_GE(x_moving - (-3.0f), p.motion.start_travel_m);  // not before it travelled
  EXPECT_EQ(rig.frame.tracks[0].id, 1u);
}

// A static object whose centroid jitters enough for the moving flag to turn on now and then
// never becomes a moving track: it does not travel. The paper's flag is left as it is.
TEST(MotionState, JitteringStaticObjectStaysStatic) {
  TrackerParams p;
  p.management.moving_significance = 0.0f;  // the flag on from jitter alone
  p.filter.meas_pos_sigma_m = 0.05f;        // a filter that follows the jitter
  Rig rig(p);
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 0.2f);
  int flagged = 0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(rig.step({make_cluster(2.0f + n(rng), 10.0f + n(rng), 0.0f)}, 0.05 * k).is_ok());
    for (const TrackRecord& r : rig.frame.tracks) {
      flagged += r.moving ? 1 : 0;
      EXPECT_NE(r.motion, MotionState::kMoving) << k;
    }
  }
  EXPECT_GT(flagged, 0);  // the flag did turn on: the state's travel test is what held
}

// The coast of a confirmed track is its motion state's while its place is occupied: a stopped
// track beside another object's cluster (not its own: a different radial velocity) outlives its
// empty-place coast; a static track whose place is empty goes after max_coast_s. With the motion
// states off (paper) both use max_coast_s.
TEST(MotionState, CoastDependsOnTheStateAndAnOccupiedPlace) {
  for (const bool enabled : {true, false}) {
    TrackerParams p;
    p.motion.enabled = enabled;
    p.motion.stopped_coast_s = 2.0f;
    p.motion.static_coast_s = 2.0f;
    Rig rig(p);
    double t = 0.0;
    // Track 1 walks and stops (stopped); track 2 stands from its birth (static).
    float x = -4.0f;
    for (int k = 0; k < 120; ++k, t += 0.05) {
      if (k < 60) x += 1.5f * 0.05f;
      const float vr = (k < 60 ? 1.5f : 0.0f) * std::sin(std::atan2(x, 12.0f));
      ASSERT_TRUE(
          rig.step({make_cluster(x, 12.0f, vr), make_cluster(4.0f, 6.0f, 0.0f)}, t).is_ok());
    }
    ASSERT_EQ(rig.frame.tracks.size(), 2u);
    if (enabled) {
      EXPECT_EQ(rig.frame.tracks[0].motion, MotionState::kStopped);
      EXPECT_EQ(rig.frame.tracks[1].motion, MotionState::kStatic);
    } else {  // no states: the record's motion is the moving flag's (at rest: static)
      EXPECT_FALSE(rig.frame.tracks[0].moving);
      EXPECT_EQ(rig.frame.tracks[0].motion, MotionState::kStatic);
    }
    const double last_hit = t - 0.05;
    double gone[2] = {0.0, 0.0};
    // Only a cluster 0.8 m from track 1, receding at 2 m/s: another object, at its place.
    const ClusterFeatures other = make_cluster(x + 0.8f, 12.0f, 2.0f);
    for (; t < last_hit + 3.0; t += 0.05) {
      ASSERT_TRUE(rig.step({other}, t).is_ok());
      for (int i = 0; i < 2; ++i) {
        bool alive = false;
        for (const TrackRecord& r : rig.frame.tracks)
          alive = alive || r.id == static_cast<std::uint64_t>(i + 1);
        if (!alive && gone[i] == 0.0) gone[i] = t - last_hit;
      }
    }
    const double coast[2] = {enabled ? 2.0 : 0.3, 0.3};
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(gone[i], coast[i] - 1e-6) << enabled << i;
      EXPECT_LT(gone[i], coast[i] + 0.05) << enabled << i;
    }
  }
}

// The stop model: a walker stops beside a post and from then on the two give one cluster, which
// the post's track takes. The walker's constant-velocity prediction runs on past the stop; the
// merged cluster lies nearer the walker's last hit than its prediction, so the walker's track
// switches to the stop model (stopped, velocity 0, back at its last hit) and keeps its id
// through the stand on its stopped coast. With the stop model off it is deleted after
// max_coast_s.
TEST(MotionState, StopModelKeepsAWalkerThatStopsBesideAPost) {
  for (const bool enabled : {true, false}) {
    TrackerParams p;
    p.stop_model.enabled = enabled;
    Rig rig(p);
    double t = 0.0;
    const float y = 12.0f, post_y = 12.8f;
    float x = -4.0f;
    for (; x < 0.0f; x += 1.5f * 0.05f, t += 0.05) {
      const float vr = 1.5f * std::sin(std::atan2(x, y));
      ASSERT_TRUE(rig.step({make_cluster(x, y, vr), make_cluster(0.0f, post_y, 0.0f)}, t).is_ok());
    }
    ASSERT_EQ(rig.frame.tracks.size(), 2u);
    const int w =
        rig.frame.tracks[0].state[state_index::kPy] < rig.frame.tracks[1].state[state_index::kPy]
            ? 0
            : 1;
    const TrackRecord& walker = rig.frame.tracks[static_cast<std::size_t>(w)];
    const std::uint64_t walker_id = walker.id;
    const std::uint64_t post_id = rig.frame.tracks[static_cast<std::size_t>(1 - w)].id;
    EXPECT_EQ(walker.motion, MotionState::kMoving);
    const float stop_x = walker.state[state_index::kPx];
    // Standing 2 s: one cluster for both, nearer the post.
    const ClusterFeatures merged = make_cluster(0.0f, 12.5f, 0.0f, 15.0f, 0.5f);
    bool walker_alive = true;
    for (const double end = t + 2.0; t < end; t += 0.05) {
      ASSERT_TRUE(rig.step({merged}, t).is_ok());
      walker_alive = false;
      for (const TrackRecord& r : rig.frame.tracks) {
        if (r.id == post_id) {
          EXPECT_EQ(r.cluster, 0);
        }
        if (r.id != walker_id) continue;
        walker_alive = true;
        if (!enabled) continue;
        EXPECT_EQ(r.motion, MotionState::kStopped);
        EXPECT_FALSE(r.moving);
        EXPECT_NEAR(r.state[state_index::kPx], stop_x, 0.3f);
        EXPECT_NEAR(r.state[state_index::kPy], y, 0.3f);
        EXPECT_NEAR(r.state[state_index::kVx], 0.0f, 0.05f);
      }
      if (!enabled && !walker_alive) break;
    }
    EXPECT_EQ(walker_alive, enabled);
  }
}

}  // namespace
}  // namespace fmcwtrack
