// A total order on cluster contents, so that births, merges and greedy ties do not depend on
// the order in which the clusters arrive.
#pragma once

#include "fmcwtrack/cluster/features.hpp"

namespace fmcwtrack {

inline bool feature_less(const ClusterFeatures& a, const ClusterFeatures& b) noexcept {
  if (a.px_m != b.px_m) return a.px_m < b.px_m;
  if (a.py_m != b.py_m) return a.py_m < b.py_m;
  if (a.vr_mps != b.vr_mps) return a.vr_mps < b.vr_mps;
  if (a.amplitude_db != b.amplitude_db) return a.amplitude_db < b.amplitude_db;
  if (a.area_m2 != b.area_m2) return a.area_m2 < b.area_m2;
  if (a.bx_max_m != b.bx_max_m) return a.bx_max_m < b.bx_max_m;
  if (a.bx_min_m != b.bx_min_m) return a.bx_min_m < b.bx_min_m;
  if (a.by_max_m != b.by_max_m) return a.by_max_m < b.by_max_m;
  if (a.by_min_m != b.by_min_m) return a.by_min_m < b.by_min_m;
  return a.count < b.count;
}

}  // namespace fmcwtrack
