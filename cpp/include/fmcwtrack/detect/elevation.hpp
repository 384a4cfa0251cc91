// Elevation from the rows of a 2-D virtual array (boards whose TX sit at different heights).
//
// Given the compensated snapshot z of every virtual element of one range-Doppler cell and the
// azimuth spatial frequency u = sin(az) cos(el) measured on the azimuth row, each elevation row
// is beamformed toward u (b_row = sum over its used elements of z_n exp(-j pi a_n u)); the
// elevation is the peak of the Bartlett spectrum of the row outputs over w = sin(el),
// |sum_row b_row exp(-j pi e_row w)|^2, on a grid of `bins` points uniform in w over [-1, 1),
// refined by a parabola through the three points around the maximum. With two rows the spectrum
// is a sinusoid in w and its maximum has a closed form: w = arg(conj(b_0) b_1) / (pi e_1), the
// alias nearest w = 0 when the rows are more than half a wavelength apart (no grid).
#pragma once

#include <array>
#include <vector>

#include "fmcwtrack/config/antenna_geometry.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/detect/fft.hpp"

namespace fmcwtrack {

class ElevationEstimator {
 public:
  // Allocates the steering table (more than two rows); `va` must have elevation rows
  // (va.has_elevation()).
  Status configure(const VirtualArray& va, int bins = 256);
  // sin(elevation) of the snapshot z[0..va.count) at azimuth spatial frequency u.
  float estimate_sin(const cfloat* z, float u) noexcept;
  // Joint refinement on every used element: from (u, w) = (azimuth frequency, sin(el)), the
  // local maximum of |sum_n z_n exp(-j pi (a_n u + e_n w))|^2, by alternating parabolic steps
  // (at most 3 x 0.01 in u and 3 x 0.02 in w), so that the azimuth uses the whole array's SNR.
  void refine(const cfloat* z, float* u, float* w) const noexcept;
  int rows() const noexcept { return rows_; }

 private:
  int rows_ = 0, bins_ = 0, count_ = 0;
  std::array<int, kGeometryMaxElements> row_of_{};  // -1: element not used
  std::array<double, kGeometryMaxElements> az_{};   // relative to the smallest az
  std::array<double, kGeometryMaxElements> el_{};   // relative to the lowest row
  // p_n = exp(-j pi (a_n u + e_n w)) for every element (integer positions: by powers of two
  // phasors, no per-element sincos).
  void phasors(double u, double w, double* pr, double* pi) const noexcept;
  // The same for integer positions from exp(-j pi u) = eur + j eui and exp(-j pi w).
  void integer_phasors(double eur, double eui, double ewr, double ewi, double* pr,
                       double* pi) const noexcept;
  // Two rows: the maximum of the row spectrum in closed form, from the two row beams.
  float two_row_sin(double b0r, double b0i, double b1r, double b1i) const noexcept;
  double row1_el_ = 0.0;  // elevation of row 1 above row 0 [half wavelengths]
  bool integer_ = false;
  int max_a_ = 0, max_e_ = 0;
  std::array<int, kGeometryMaxElements> ai_{}, ei_{};
  // exp(-j pi a_n hu) and exp(-j pi e_n hw): the refinement's neighbour offsets.
  std::array<double, kGeometryMaxElements> qu_re_{}, qu_im_{}, qw_re_{}, qw_im_{};
  std::vector<double> steer_re_, steer_im_;         // [row][i] exp(-j pi e_row w_i), float values
  std::vector<double> beam_re_, beam_im_, beam_p_;  // [i] estimate_sin scratch
};

}  // namespace fmcwtrack
