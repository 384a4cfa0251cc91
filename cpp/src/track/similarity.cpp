#include "fmcwtrack/track/similarity.hpp"

#include <algorithm>
#include <cmath>

namespace fmcwtrack {

namespace {
float clip01(float v) noexcept { return v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v); }
}  // namespace

namespace {
struct BoxOverlap {
  float inter, area_a, area_b;
};
BoxOverlap box_overlap(const ClusterFeatures& a, const ClusterFeatures& b) noexcept {
  const float ix = std::min(a.bx_max_m, b.bx_max_m) - std::max(a.bx_min_m, b.bx_min_m);
  const float iy = std::min(a.by_max_m, b.by_max_m) - std::max(a.by_min_m, b.by_min_m);
  return {(ix > 0.0f && iy > 0.0f) ? ix * iy : 0.0f,
          std::max(0.0f, a.bx_max_m - a.bx_min_m) * std::max(0.0f, a.by_max_m - a.by_min_m),
          std::max(0.0f, b.bx_max_m - b.bx_min_m) * std::max(0.0f, b.by_max_m - b.by_min_m)};
}
}  // namespace

float box_iou(const ClusterFeatures& a, const ClusterFeatures& b) noexcept {
  const BoxOverlap o = box_overlap(a, b);
  const float uni = o.area_a + o.area_b - o.inter;
  return uni > 0.0f ? clip01(o.inter / uni) : 0.0f;
}

float box_containment(const ClusterFeatures& a, const ClusterFeatures& b) noexcept {
  const BoxOverlap o = box_overlap(a, b);
  const float small = std::min(o.area_a, o.area_b);
  return small > 0.0f ? clip01(o.inter / small) : 0.0f;
}

SimilarityTerms similarity(const ClusterFeatures& predicted, const ClusterFeatures& cluster,
                           const SimilarityParams& p) noexcept {
  SimilarityTerms t;
  const float dx = predicted.px_m - cluster.px_m, dy = predicted.py_m - cluster.py_m;
  const float dist = std::sqrt(dx * dx + dy * dy);  // (no overflow at radar scales)
  t.distance = clip01(1.0f - dist / p.d_thres_m);   // (3)
  t.velocity = clip01(1.0f - std::fabs(predicted.vr_mps - cluster.vr_mps) / p.v_thres_mps);  // (4)
  t.area = clip01(1.0f - std::fabs(predicted.area_m2 - cluster.area_m2) / p.area_thres_m2);  // (5)
  t.overlap = box_iou(predicted, cluster);                                                   // (6)
  if (p.containment_weight > 0.0f && std::max(predicted.area_m2, cluster.area_m2) >=
                                         p.containment_min_area_m2) {  // similarity.hpp
    const float cw = p.containment_weight;
    const float cont = box_containment(predicted, cluster);
    t.area = (1.0f - cw) * t.area + cw * cont;
    t.overlap = (1.0f - cw) * t.overlap + cw * cont;
  }
  const float amax = std::max(predicted.amplitude_db, cluster.amplitude_db);
  const float damp = std::fabs(predicted.amplitude_db - cluster.amplitude_db);
  if (amax > 0.0f) {
    t.amplitude = clip01(1.0f - damp / amax);  // (7)
  } else {
    t.amplitude = damp == 0.0f ? 1.0f : 0.0f;
  }
  t.total = p.w_distance * t.distance + p.w_velocity * t.velocity + p.w_area * t.area +
            p.w_overlap * t.overlap + p.w_amplitude * t.amplitude;  // (2)
  return t;
}

}  // namespace fmcwtrack
