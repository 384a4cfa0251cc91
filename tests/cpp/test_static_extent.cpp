// Static extent (StaticExtentRule, DuplicatePruner): a parked car whose strong corner and weaker
// sides arrive as two clusters is one track; two parked cars 1 m apart and a pedestrian standing
// 1 m beside a post stay two.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "alloc_counter.hpp"
#include "fmcwtrack/track/extended/duplicate_pruner.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack {
namespace {

using namespace state_index;

// A static cluster with the box [x0, x1] x [y0, y1] and its centroid at the box centre.
ClusterFeatures box_cluster(float x0, float x1, float y0, float y1, float amp, int count) {
  ClusterFeatures c;
  c.px_m = 0.5f * (x0 + x1);
  c.py_m = 0.5f * (y0 + y1);
  c.vr_mps = 0.0f;
  c.amplitude_db = amp;
  c.bx_min_m = x0;
  c.bx_max_m = x1;
  c.by_min_m = y0;
  c.by_max_m = y1;
  c.area_m2 = (x1 - x0) * (y1 - y0);
  c.count = count;
  c.range_m = std::hypot(c.px_m, c.py_m);
  c.azimuth_rad = std::atan2(c.px_m, c.py_m);
  return c;
}

// Jitters a cluster's position (centroid and box together) by n.
ClusterFeatures jitter(ClusterFeatures c, std::mt19937& rng) {
  std::normal_distribution<float> n(0.0f, 0.05f);
  const float dx = n(rng), dy = n(rng);
  c.px_m += dx;
  c.bx_min_m += dx;
  c.bx_max_m += dx;
  c.py_m += dy;
  c.by_min_m += dy;
  c.by_max_m += dy;
  c.range_m = std::hypot(c.px_m, c.py_m);
  c.azimuth_rad = std::atan2(c.px_m, c.py_m);
  return c;
}

struct Outcome {
  std::size_t min_confirmed = 1000, max_confirmed = 0;  // from frame 10 on
  std::set<std::uint64_t> ids;                          // confirmed ids from frame 10 on
  float last_box[4] = {0, 0, 0, 0};                     // the last confirmed track's box
};

// 60 frames at 20 Hz of the given static clusters (all in every frame), with position jitter.
Outcome run_scene(const TrackerParams& p, const std::vector<ClusterFeatures>& scene) {
  Tracker tracker;
  TrackFrame frame;
  TrackerCapacity cap;
  EXPECT_TRUE(tracker.configure(cap, p).is_ok());
  frame.configure(cap);
  std::mt19937 rng(5);
  Outcome r;
  for (int k = 0; k < 60; ++k) {
    std::vector<ClusterFeatures> c;
    for (const ClusterFeatures& f : scene) c.push_back(jitter(f, rng));
    EXPECT_TRUE(tracker.step(c.data(), c.size(), 0.05 * k, nullptr, &frame).is_ok());
    if (k < 10) continue;
    std::size_t n = 0;
    for (std::size_t i = 0; i < frame.tracks.size(); ++i) {
      const TrackRecord& t = frame.tracks[i];
      if (t.status == TrackStatus::kTentative) continue;
      ++n;
      r.ids.insert(t.id);
      for (int e = 0; e < 4; ++e) r.last_box[e] = t.state[kBxMax + e];
    }
    r.min_confirmed = std::min(r.min_confirmed, n);
    r.max_confirmed = std::max(r.max_confirmed, n);
  }
  return r;
}

TrackerParams without_rule() {
  TrackerParams p;
  p.static_extent.enabled = false;
  return p;
}

// A sedan parked at 45 degrees, seen from its corner at ~13 m: the weak sides as one cluster
// (3.2 x 3.1 m), the strong corner as another just beyond it (the clustering's amplitude gate
// cuts them apart). Both seed a track in the first frame.
std::vector<ClusterFeatures> parked_car() {
  return {box_cluster(1.6f, 4.8f, 9.7f, 12.8f, 15.0f, 14),
          box_cluster(1.2f, 1.6f, 13.0f, 13.2f, 32.0f, 3)};
}

TEST(StaticExtent, ParkedCarSeenFromItsCornerIsOneTrack) {
  const Outcome r = run_scene(TrackerParams(), parked_car());
  EXPECT_EQ(r.min_confirmed, 1u);
  EXPECT_EQ(r.max_confirmed, 1u);
  EXPECT_EQ(r.ids.size(), 1u);
  // The track is the whole car: its box spans the sides and the corner.
  EXPECT_LT(r.last_box[1], 1.7f);   // x min
  EXPECT_GT(r.last_box[0], 4.4f);   // x max
  EXPECT_GT(r.last_box[2], 12.9f);  // y max
  EXPECT_LT(r.last_box[3], 10.1f);  // y min
  // Without the rule the plain duplicate rule keeps the older track, the corner's, and deletes
  // the car's; the car's cluster then seeds a new track again and again.
  const Outcome off = run_scene(without_rule(), parked_car());
  EXPECT_TRUE(off.ids.size() > 1 || off.last_box[0] < 4.4f);
}

TEST(StaticExtent, TwoParkedCarsOneMetreApartStayTwo) {
  // Nose to tail along y at x = 4 m, 1 m apart: each seen as its rear face and left side.
  const std::vector<ClusterFeatures> cars = {box_cluster(3.1f, 4.9f, 7.75f, 12.25f, 18.0f, 12),
                                             box_cluster(3.1f, 4.9f, 13.25f, 17.75f, 18.0f, 12)};
  const Outcome r = run_scene(TrackerParams(), cars);
  EXPECT_EQ(r.min_confirmed, 2u);
  EXPECT_EQ(r.ids.size(), 2u);
  // The plain duplicate rule (boxes within 2 x fragment_margin_m, same velocity) merges them.
  EXPECT_EQ(run_scene(without_rule(), cars).min_confirmed, 1u);
  // Side by side, 1 m apart across x: the union (4.6 m x 4.5 m) exceeds one car.
  const std::vector<ClusterFeatures> side = {box_cluster(-2.3f, -0.5f, 12.75f, 17.25f, 18.0f, 12),
                                             box_cluster(0.5f, 2.3f, 12.75f, 17.25f, 18.0f, 12)};
  TrackerParams tight;
  tight.static_extent.max_length_m = 4.8f;
  tight.static_extent.max_width_m = 2.0f;
  EXPECT_EQ(run_scene(tight, side).min_confirmed, 2u);
}

TEST(StaticExtent, PedestrianBesidePostStaysTwo) {
  // A standing pedestrian (0.5 m box) 1 m beside a post (0.3 m box): neither is extended.
  const std::vector<ClusterFeatures> pair = {box_cluster(4.75f, 5.25f, 8.75f, 9.25f, 20.0f, 3),
                                             box_cluster(5.85f, 6.15f, 8.85f, 9.15f, 30.0f, 2)};
  const Outcome r = run_scene(TrackerParams(), pair);
  EXPECT_EQ(r.min_confirmed, 2u);
  EXPECT_EQ(r.ids.size(), 2u);
  EXPECT_EQ(run_scene(without_rule(), pair).min_confirmed, 1u);
}

TEST(StaticExtent, SizePriorAtEveryHeading) {
  TrackerParams p;
  DuplicatePruner d;
  d.configure(4, p);
  EXPECT_TRUE(d.fits_prior(2.2f, 5.0f));  // along y
  EXPECT_TRUE(d.fits_prior(5.0f, 2.2f));  // along x
  EXPECT_TRUE(d.fits_prior(4.9f, 4.9f));  // at 45 degrees: (5 + 2.2) / sqrt(2) = 5.09 each way
  EXPECT_FALSE(d.fits_prior(5.3f, 5.3f));
  EXPECT_FALSE(d.fits_prior(2.0f, 10.0f));  // two cars nose to tail
  EXPECT_TRUE(d.fits_prior(5.1f, 1.0f));    // tilted: the diagonal is 5.46 m
  EXPECT_FALSE(d.fits_prior(5.6f, 0.5f));   // longer than the diagonal
}

TEST(StaticExtent, NoAllocationInStep) {
  Tracker tracker;
  TrackFrame frame;
  TrackerCapacity cap;
  ASSERT_TRUE(tracker.configure(cap, TrackerParams()).is_ok());
  frame.configure(cap);
  std::vector<ClusterFeatures> c = parked_car();
  c.push_back(box_cluster(4.75f, 5.25f, 20.75f, 21.25f, 20.0f, 3));
  c.push_back(box_cluster(5.85f, 6.15f, 20.85f, 21.15f, 30.0f, 2));
  ASSERT_TRUE(tracker.step(c.data(), c.size(), 0.0, nullptr, &frame).is_ok());
  const test::AllocationScope scope;
  for (int k = 1; k < 30; ++k)
    ASSERT_TRUE(tracker.step(c.data(), c.size(), 0.05 * k, nullptr, &frame).is_ok());
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace fmcwtrack
