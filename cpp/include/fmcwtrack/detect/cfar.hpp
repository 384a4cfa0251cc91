// Step 5: CFAR on the linear range-Doppler power map (a square-law detector summed over the
// V virtual elements, so a noise-only cell is Gamma(V)-distributed).
//
// Windows: along each axis a cell has `guard` guard cells and `window - guard` training cells
// on each side. The Doppler axis wraps (the spectrum is periodic); the range axis does not:
// near the first and last range bins the window is cut, the training count shrinks, and the
// Pfa threshold is recomputed for the cells actually used.
//
// Modes: kTwoD uses the rectangular annulus (window box minus guard box). kCross (TI style,
// the default) requires a cell to pass a 1D CFAR along range and a 1D CFAR along Doppler,
// which keeps the sidelobe ridges of strong targets (which lie along the axes) from passing.
// Types: CA (mean of the training cells), GO/SO (greater/smaller of the leading and lagging
// half means; in 2D the halves are the rows nearer and farther in range, the CUT's own row
// split evenly), OS (the k-th smallest training cell, k = os_rank * count).
// Threshold: kPfa sets threshold = scale * noise with `scale` solved so that CA-CFAR on iid
// Gamma(V) noise has false-alarm probability `pfa` exactly (for V = 1 this is the textbook
// alpha = N (Pfa^(-1/N) - 1)); GO and SO use the CA scale of one half window and OS the CA
// scale of the full window (approximations: only CA is calibrated). kOffsetDb uses a fixed
// scale of `threshold_offset_db` above the noise estimate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

enum class CfarType { kCa, kGo, kSo, kOs };
enum class CfarMode { kTwoD, kCross };
enum class CfarThreshold { kPfa, kOffsetDb };

Status parse_cfar_type(const char* name, CfarType* out);            // "ca", "go", "so", "os"
Status parse_cfar_mode(const char* name, CfarMode* out);            // "2d", "cross"
Status parse_cfar_threshold(const char* name, CfarThreshold* out);  // "pfa", "offset"
const char* cfar_type_name(CfarType t);
const char* cfar_mode_name(CfarMode m);
const char* cfar_threshold_name(CfarThreshold t);

struct CfarParams {
  CfarType cfar_type = CfarType::kSo;  // smallest-of: extended targets and neighbours (docs)
  // 2D annulus: the Doppler half of the annulus is noise for a rigid or static extended target
  // (one Doppler), so a car's own contour along range masks far less than in kCross (docs).
  CfarMode cfar_mode = CfarMode::kTwoD;
  int cfar_window_range = 10;   // half window along range, guard cells included [bins]
  int cfar_guard_range = 2;     // guard cells each side along range [bins]
  int cfar_window_doppler = 8;  // half window along Doppler, guard cells included [bins]
  int cfar_guard_doppler = 2;   // guard cells each side along Doppler [bins]
  // "pfa" (the scale from cfar_pfa) or "offset" (cfar_threshold_db above the noise).
  CfarThreshold cfar_threshold = CfarThreshold::kPfa;
  double cfar_pfa = 1e-5;           // false-alarm probability per cell (per axis in kCross)
  double cfar_threshold_db = 12.0;  // threshold above the noise estimate when kOffsetDb [dB]
  double cfar_os_rank = 0.75;       // OS-CFAR order statistic, fraction of the training cells
};

Status validate_cfar_params(const CfarParams& p, int range_bins, int doppler_bins);

// The exact CA-CFAR scale: threshold = scale * (mean of `cells` training cells) for iid
// Gamma(shape) cells and false-alarm probability `pfa`. Solved by bisection (deterministic).
double ca_cfar_scale(double pfa, int cells, int shape);
// False-alarm probability of that detector for a given scale (the closed form it inverts).
double ca_cfar_pfa(double scale, int cells, int shape);

class Cfar {
 public:
  // `elements`: the number of non-coherently summed elements (the Gamma shape).
  Status configure(int range_bins, int doppler_bins, int elements, const CfarParams& params);

  // power: [range][doppler] linear. Writes hit[k*L+d] (0/1) and noise[k*L+d] (the noise
  // estimate, linear; in kCross mode the range-axis estimate) for every cell. Returns the
  // number of hits.
  std::size_t process(const float* power, std::uint8_t* hit, float* noise) noexcept {
    return process(power, hit, noise, nullptr);
  }
  // The same, also writing the flat index k*L+d of every hit, in increasing order, into
  // hit_index (room for range_bins * doppler_bins entries; nullptr = not wanted), so that the
  // caller visits the hits without scanning the mask.
  std::size_t process(const float* power, std::uint8_t* hit, float* noise,
                      std::uint32_t* hit_index) noexcept;

  const CfarParams& params() const noexcept { return params_; }

 private:
  struct Interval {
    int lo = 0, hi = 0;  // inclusive-exclusive [lo, hi)
  };
  void range_intervals(int k, int window, int guard, Interval* lead, Interval* lag) const noexcept;
  std::size_t process_2d(const float* power, std::uint8_t* hit, float* noise,
                         std::uint32_t* hit_index) noexcept;
  std::size_t process_cross(const float* power, std::uint8_t* hit, float* noise,
                            std::uint32_t* hit_index) noexcept;
  float os_value(float* buf, int count) const noexcept;
  double scale_for(int cells) const noexcept;

  int N_ = 0, L_ = 0, K_ = 1;
  CfarParams params_;
  std::vector<double> scale_by_cells_;  // index: training cell count (Pfa mode)
  // 2-D mode rings of ring_rows_ range rows (process_2d): the Doppler-window sums per row and
  // the range prefixes of those sums.
  int ring_rows_ = 0;
  std::vector<double> row_out_;
  std::vector<double> row_guard_;
  std::vector<double> prefix_out_;
  std::vector<double> prefix_guard_;
  std::vector<double> row_prefix_;  // extended Doppler row prefixes (wrap), a few rows interleaved
  std::vector<double> row_est_, row_scale_;  // 2-D mode: one row's estimates and scales
  std::vector<float> lead_, lag_;            // cross mode scratch rows
  std::vector<float> os_buf_;
  std::vector<float> noise_range_;  // [k][d] cross mode: range-axis noise
};

}  // namespace fmcwtrack
