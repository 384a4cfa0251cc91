// Step 6: peak pooling, the paper's max pooling (Sec. III.A): a CFAR hit is kept only if it is
// the maximum of the power map over its range x Doppler neighbourhood. Comparing against every
// cell (not only hits) removes the sidelobe cells of a strong target, whose sampled values fall
// monotonically away from the peak. Doppler wraps, range does not. Ties go to the lower index.
#pragma once

#include <cstdint>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

struct PoolingParams {
  // 1: local maximum along Doppler only. An extended target's range profile is continuous
  // (contour scatterers 2-3 bins apart under a +-2-bin Hann main lobe); a 3-bin test along
  // range kept ~1 plot per metre of contour (docs/detect.md).
  int pool_range = 1;    // neighbourhood size along range [bins, odd, >= 1]
  int pool_doppler = 3;  // neighbourhood size along Doppler [bins, odd, >= 1]
};

Status validate_pooling_params(const PoolingParams& p, int range_bins, int doppler_bins);

// True if cell (k, d) of the [N][L] map `power` is the maximum of its neighbourhood.
bool is_pooled_peak(const float* power, int N, int L, int k, int d,
                    const PoolingParams& p) noexcept;

}  // namespace fmcwtrack
