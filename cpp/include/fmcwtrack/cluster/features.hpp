// Cluster feature vector, eq. (1): F = [Px, Py, Vr, S, A, BXmax, BXmin, BYmax, BYmin], plus the
// point count and the centroid's range and azimuth, which the tracker needs.
//
// Px, Py, Vr and A are arithmetic means over the cluster's plots (A is the mean of the dB values,
// as in the paper). The B terms are the axis-aligned bounding box of the plots and S its area.
//
// Box rule (minimum extent). A 1-plot cluster has a zero-area box and a 2-plot one usually a
// degenerate line, so S and the box overlap of eq. (6) would be 0 for them in every frame. Each
// plot stands for a resolution cell of about `min_box_range_m` along the line of sight and
// `range * min_box_azimuth_rad` across it. The box of every cluster is therefore widened,
// symmetrically about its own centre, until each axis is at least as long as the axis-aligned
// extent of that cell rotated to the centroid's azimuth az:
//   ex = dr*|sin az| + r*da*|cos az|,   ey = dr*|cos az| + r*da*|sin az|.
// Clusters that are already larger than one cell (all but 1-2 plot or collinear clusters) are
// unchanged. Setting both minimums to 0 gives the plain eq. (1) box.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/cluster/plot.hpp"

namespace fmcwtrack {

struct ClusterFeatures {
  float px_m = 0.0f;          // mean x of the cluster's plots
  float py_m = 0.0f;          // mean y
  float vr_mps = 0.0f;        // mean radial velocity
  float area_m2 = 0.0f;       // S, area of the bounding box
  float amplitude_db = 0.0f;  // A, mean amplitude
  float bx_max_m = 0.0f;      // bounding box
  float bx_min_m = 0.0f;
  float by_max_m = 0.0f;
  float by_min_m = 0.0f;
  std::int32_t count = 0;    // number of plots
  float range_m = 0.0f;      // range of (px, py)
  float azimuth_rad = 0.0f;  // azimuth of (px, py)
};

// The minimum-extent box rule above. Defaults: range resolution of the default radar is 0.12 m,
// a plot's range is uncertain by about one bin either way (0.24 m); 0.03 rad (1.7 deg) is a
// typical azimuth accuracy of the 8-element virtual array at tracking SNRs (its 3 dB resolution,
// about 14 deg, would give single-plot boxes wider than a car at 20 m).
struct FeatureParams {
  float min_box_range_m = 0.24f;      // >= 0; 0 disables the radial part of the rule
  float min_box_azimuth_rad = 0.03f;  // >= 0; 0 disables the cross-range part
};

// Running sums of one cluster (double sums: float sums of thousands of plots lose digits).
struct FeatureAccumulator {
  double sum_x = 0.0;
  double sum_y = 0.0;
  double sum_v = 0.0;
  double sum_a = 0.0;
  float min_x = 0.0f;
  float max_x = 0.0f;
  float min_y = 0.0f;
  float max_y = 0.0f;
  std::int32_t count = 0;

  void clear() noexcept { *this = FeatureAccumulator(); }
  void add(const Plot& p) noexcept {  // inline: called once per plot per frame
    if (count == 0) {
      min_x = max_x = p.x_m;
      min_y = max_y = p.y_m;
    } else {
      min_x = p.x_m < min_x ? p.x_m : min_x;
      max_x = p.x_m > max_x ? p.x_m : max_x;
      min_y = p.y_m < min_y ? p.y_m : min_y;
      max_y = p.y_m > max_y ? p.y_m : max_y;
    }
    sum_x += p.x_m;
    sum_y += p.y_m;
    sum_v += p.velocity_mps;
    sum_a += p.amplitude_db;
    ++count;
  }
  // Features of the plots added so far (count 0 gives all-zero features).
  ClusterFeatures finish(const FeatureParams& params) const noexcept;
};

// Applies the minimum-extent rule to f's box and recomputes f.area_m2 (uses f.range_m and
// f.azimuth_rad).
void apply_min_box_extent(const FeatureParams& params, ClusterFeatures* f) noexcept;

// Features of the n plots, taken as one cluster.
ClusterFeatures compute_features(const Plot* plots, std::size_t n,
                                 const FeatureParams& params) noexcept;

// Features of every cluster of a labelled frame: out[k] describes the plots with labels[i] == k,
// for k < num_clusters; labels outside [0, num_clusters) (noise, -1) are ignored. `scratch`
// holds num_clusters accumulators. No allocation.
void compute_features(const Plot* plots, const std::int32_t* labels, std::size_t n,
                      std::size_t num_clusters, const FeatureParams& params,
                      FeatureAccumulator* scratch, ClusterFeatures* out) noexcept;

}  // namespace fmcwtrack
