// Step 9: one detection (a plot p = (x, y, A, V) of the paper, with its bins), and the output
// of one frame: a bounded list plus the frame's stats.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/core/bounded_vector.hpp"

namespace fmcwtrack {

struct Detection {
  float range_m = 0.0f;       // interpolated on the range peak
  float azimuth_rad = 0.0f;   // from +y toward +x, azimuth_sign applied; 0 when not measured
  float x_m = 0.0f;           // r sin(az)
  float y_m = 0.0f;           // r cos(az)
  float velocity_mps = 0.0f;  // radial, positive receding; interpolated, in [-vmax, vmax)
  float amplitude_db = 0.0f;  // 10 log10 of the cell's integrated power (sum over elements of
                              // |range-Doppler spectrum|^2, unscaled FFTs), plus the angle
                              // peak's level relative to the cell's strongest angle
  float snr_db = 0.0f;        // cell power over the CFAR noise estimate [dB]
  std::int32_t range_bin = 0;
  std::int32_t doppler_bin = 0;  // signed, in [-loops/2, loops/2)
  // Angle grid bin (angle_bins/2 = boresight); -1 (kNoAngleBin) = azimuth not measured (a
  // single virtual element): azimuth 0, x = 0, y = range.
  std::int32_t angle_bin = 0;
  // Boards with an elevated row: elevation (up positive) and height z = r sin(el); x and y are
  // then r cos(el) sin(az) and r cos(el) cos(az). 0 on single-row arrays.
  float elevation_rad = 0.0f;
  float z_m = 0.0f;
};

struct DetectionStats {
  std::uint32_t cfar_hits = 0;          // cells passing CFAR
  std::uint32_t peaks = 0;              // hits surviving pooling (before capacity)
  std::uint32_t suppressed = 0;         // kept peaks then dropped: sidelobes, range edges, limits
  std::uint32_t peaks_kept = 0;         // peaks given to the angle stage (<= max_peaks)
  std::uint32_t detections = 0;         // detections written (<= max_detections)
  std::uint32_t nonfinite_samples = 0;  // NaN/Inf input samples (replaced by 0)
  std::uint32_t capon_failures = 0;     // cells whose covariance was not positive definite
  std::uint32_t nonfinite_cells = 0;    // detections dropped: their power overflowed float
  bool overflow = false;                // peaks or detections exceeded a capacity
};

struct DetectionFrame {
  BoundedVector<Detection> detections;
  DetectionStats stats;
};

}  // namespace fmcwtrack
