// Cluster features and boxes between the radar frame and the world frame (pose.hpp).
//
// A box is axis-aligned in the frame it is expressed in; moved to the other frame it becomes the
// axis-aligned bound of its four rotated corners, so it grows when yaw is not a multiple of
// 90 deg (exact for yaw = 0, as in a straight drive). The area S of eq. (1) is kept: it is the
// object's size and should not change with the radar's heading.
#pragma once

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/ego/pose.hpp"

namespace fmcwtrack {

struct Box {
  float x_min_m = 0.0f;
  float x_max_m = 0.0f;
  float y_min_m = 0.0f;
  float y_max_m = 0.0f;
};

Box box_to_world(const Pose2& pose, const Box& box) noexcept;
Box box_to_radar(const Pose2& pose, const Box& box) noexcept;

// Centroid and box to the world frame. vr (a compensated, i.e. over-the-ground, radial velocity),
// area, amplitude and count are unchanged; range and azimuth stay those seen from the radar.
void cluster_to_world(const Pose2& pose, ClusterFeatures* c) noexcept;

}  // namespace fmcwtrack
