#include "fmcwtrack/detect/pooling.hpp"

#include <algorithm>

namespace fmcwtrack {

Status validate_pooling_params(const PoolingParams& p, int range_bins, int doppler_bins) {
  if (p.pool_range < 1 || p.pool_range % 2 == 0)
    return Status::invalid("pool_range", "must be an odd number >= 1");
  if (p.pool_doppler < 1 || p.pool_doppler % 2 == 0)
    return Status::invalid("pool_doppler", "must be an odd number >= 1");
  if (p.pool_range > range_bins)
    return Status::invalid("pool_range", "is larger than the range axis");
  if (p.pool_doppler > doppler_bins)
    return Status::invalid("pool_doppler", "is larger than the Doppler axis");
  return Status::ok();
}

bool is_pooled_peak(const float* power, int N, int L, int k, int d,
                    const PoolingParams& p) noexcept {
  const int hr = p.pool_range / 2, hd = p.pool_doppler / 2;
  const float v = power[k * L + d];
  const int self = k * L + d;
  for (int i = std::max(0, k - hr); i <= std::min(N - 1, k + hr); ++i) {
    const float* row = power + i * L;
    for (int j = -hd; j <= hd; ++j) {
      int dd = d + j;
      dd = dd < 0 ? dd + L : (dd >= L ? dd - L : dd);
      const float u = row[dd];
      if (u > v) return false;
      if (u == v && i * L + dd < self) return false;
    }
  }
  return true;
}

}  // namespace fmcwtrack
