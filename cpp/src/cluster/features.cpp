#include "fmcwtrack/cluster/features.hpp"

#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

void apply_min_box_extent(const FeatureParams& params, ClusterFeatures* f) noexcept {
  const double dr = params.min_box_range_m;
  const double cross = static_cast<double>(f->range_m) * params.min_box_azimuth_rad;
  const double s = std::fabs(std::sin(static_cast<double>(f->azimuth_rad)));
  const double c = std::fabs(std::cos(static_cast<double>(f->azimuth_rad)));
  const double need_x = dr * s + cross * c;
  const double need_y = dr * c + cross * s;
  if (static_cast<double>(f->bx_max_m) - f->bx_min_m < need_x) {
    const double mid = 0.5 * (static_cast<double>(f->bx_max_m) + f->bx_min_m);
    f->bx_min_m = static_cast<float>(mid - 0.5 * need_x);
    f->bx_max_m = static_cast<float>(mid + 0.5 * need_x);
  }
  if (static_cast<double>(f->by_max_m) - f->by_min_m < need_y) {
    const double mid = 0.5 * (static_cast<double>(f->by_max_m) + f->by_min_m);
    f->by_min_m = static_cast<float>(mid - 0.5 * need_y);
    f->by_max_m = static_cast<float>(mid + 0.5 * need_y);
  }
  f->area_m2 = static_cast<float>((static_cast<double>(f->bx_max_m) - f->bx_min_m) *
                                  (static_cast<double>(f->by_max_m) - f->by_min_m));
}

ClusterFeatures FeatureAccumulator::finish(const FeatureParams& params) const noexcept {
  ClusterFeatures f;
  if (count == 0) return f;
  const double inv = 1.0 / count;
  f.px_m = static_cast<float>(sum_x * inv);  // eq. (1): means of x, y, V and A
  f.py_m = static_cast<float>(sum_y * inv);
  f.vr_mps = static_cast<float>(sum_v * inv);
  f.amplitude_db = static_cast<float>(sum_a * inv);
  f.bx_max_m = max_x;
  f.bx_min_m = min_x;
  f.by_max_m = max_y;
  f.by_min_m = min_y;
  f.count = count;
  xy_to_polar(f.px_m, f.py_m, &f.range_m, &f.azimuth_rad);
  apply_min_box_extent(params, &f);
  return f;
}

ClusterFeatures compute_features(const Plot* plots, std::size_t n,
                                 const FeatureParams& params) noexcept {
  FeatureAccumulator acc;
  for (std::size_t i = 0; i < n; ++i) acc.add(plots[i]);
  return acc.finish(params);
}

void compute_features(const Plot* plots, const std::int32_t* labels, std::size_t n,
                      std::size_t num_clusters, const FeatureParams& params,
                      FeatureAccumulator* scratch, ClusterFeatures* out) noexcept {
  for (std::size_t k = 0; k < num_clusters; ++k) scratch[k].clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t k = labels[i];
    if (k < 0 || static_cast<std::size_t>(k) >= num_clusters) continue;
    scratch[k].add(plots[i]);
  }
  for (std::size_t k = 0; k < num_clusters; ++k) out[k] = scratch[k].finish(params);
}

}  // namespace fmcwtrack
