// Cluster feature vector, eq. (1): F = [Px, Py, Vr, S, A, BXmax, BXmin, BYmax, BYmin], plus the
// point count and the centroid's range and azimuth, which the tracker needs.
#pragma once

#include <cstdint>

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

}  // namespace fmcwtrack
