#include "fmcwtrack/ego/world_frame.hpp"

#include <algorithm>

namespace fmcwtrack {

namespace {

template <typename F>
Box bound(const Box& b, F map) {
  const float xs[2] = {b.x_min_m, b.x_max_m};
  const float ys[2] = {b.y_min_m, b.y_max_m};
  Box out;
  bool first = true;
  for (float x : xs) {
    for (float y : ys) {
      float u = 0.0f;
      float v = 0.0f;
      map(x, y, &u, &v);
      if (first) {
        out = Box{u, u, v, v};
        first = false;
      } else {
        out.x_min_m = std::min(out.x_min_m, u);
        out.x_max_m = std::max(out.x_max_m, u);
        out.y_min_m = std::min(out.y_min_m, v);
        out.y_max_m = std::max(out.y_max_m, v);
      }
    }
  }
  return out;
}

}  // namespace

Box box_to_world(const Pose2& pose, const Box& box) noexcept {
  return bound(box, [&](float x, float y, float* u, float* v) { to_world(pose, x, y, u, v); });
}

Box box_to_radar(const Pose2& pose, const Box& box) noexcept {
  return bound(box, [&](float x, float y, float* u, float* v) { to_radar(pose, x, y, u, v); });
}

void cluster_to_world(const Pose2& pose, ClusterFeatures* c) noexcept {
  float wx = 0.0f;
  float wy = 0.0f;
  to_world(pose, c->px_m, c->py_m, &wx, &wy);
  const Box b = box_to_world(pose, Box{c->bx_min_m, c->bx_max_m, c->by_min_m, c->by_max_m});
  c->px_m = wx;
  c->py_m = wy;
  c->bx_min_m = b.x_min_m;
  c->bx_max_m = b.x_max_m;
  c->by_min_m = b.y_min_m;
  c->by_max_m = b.y_max_m;
}

}  // namespace fmcwtrack
