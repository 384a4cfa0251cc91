// Step 6b: sidelobe-aware peak selection. A strong point return leaves, through the spectral
// windows, a sampled sidelobe pattern along range and Doppler that rises tens of dB above the
// noise; max pooling along Doppler alone lets every range sidelobe row through. This stage takes
// the pooled peaks strongest first and keeps a peak only if its power exceeds, by
// `sidelobe_margin_db`, the sidelobe envelope of every stronger kept peak:
//
//   keep (k, d)  iff  P(k, d) > max over kept stronger (k', d') of
//                     P(k', d') * Er(|k - k'|) * Ed(|d - d'|) * 10^(margin / 10)
//
// Er and Ed are the windows' worst-case sampled envelopes (window_envelope): for each bin offset
// m, the largest level, relative to the peak sample, that a single point return can leave m bins
// away, over every sub-bin position of the return. They are computed at configure time from the
// window coefficients in use (FFT length = window length), made non-increasing in |m|, and are
// circular on both axes (the range FFT is periodic: the skirt of a DC/coupling return at bin 0
// wraps to the last bins). The windows are separable, so the 2D envelope is the product.
//
// A second object at another range or Doppler is a separate peak above that envelope and is
// kept; a car's contour (scatterers a few bins apart, each far above the sidelobes of the
// others) keeps one peak per scatterer. Peaks in the excluded range-edge bins are never
// reported but still explain their own sidelobes (DC leakage and its skirt).
//
// Mode kPooling reports every pooled peak (the plain max pooling of the paper).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

enum class PeakSelectionMode { kPooling, kSidelobe };

Status parse_peak_selection(const char* name, PeakSelectionMode* out);  // "pooling", "sidelobe"
const char* peak_selection_name(PeakSelectionMode m);

struct PeakSelectionParams {
  // kSidelobe: pooled peaks explained by the window sidelobes of a stronger peak are dropped.
  PeakSelectionMode peak_selection = PeakSelectionMode::kSidelobe;
  // A peak must exceed the sidelobe envelope of every stronger kept peak by this much [dB].
  double sidelobe_margin_db = 0.0;
  // Range bins never reported at either end of the range axis: bins [0, near) hold the DC and
  // antenna-coupling return, bins [N - far, N) its wrapped skirt and the IF filter's edge.
  int range_edge_near_bins = 2;
  int range_edge_far_bins = 2;  // range bins never reported at the far end of the range axis
};

Status validate_peak_selection_params(const PeakSelectionParams& p, int range_bins);

// Worst-case sampled envelope of window w[0..n) with an n-point FFT: env[m], m = 0..n/2, is the
// largest |W(m +- delta)|^2 / |W(delta)|^2 over sub-bin offsets delta in [0, 1/2] (33 steps),
// then the running maximum from the outside in (non-increasing). Linear power ratios; env[0] = 1.
// `taper_length` < n zero-pads the window (angle FFTs): w has taper_length values.
void window_envelope(const float* w, int taper_length, int n, float* env);

// Cells strictly inside the main lobe of window w (n-point FFT): floor(first null - 1/2) bins.
// Rectangular 0, Hann and Hamming 1, Blackman 2.
int main_lobe_half_width(const float* w, int taper_length, int n);

class PeakSelection {
 public:
  struct Candidate {
    float power = 0.0f;
    std::int32_t k = 0, d = 0;
  };

  Status configure(int range_bins, int doppler_bins, const float* range_window,
                   const float* doppler_window, const PeakSelectionParams& params,
                   std::size_t max_candidates);

  // `c`: n <= max_candidates candidates sorted strongest first. Sets keep[i] = 1 for the kept
  // ones (kSidelobe: above the envelope of the stronger kept peaks; kPooling: all). Range-edge
  // bins get keep 0 in both modes (in kSidelobe they still act as stronger peaks). Returns the
  // number kept. No allocation.
  std::size_t select(const Candidate* c, std::size_t n, std::uint8_t* keep) noexcept;

  bool in_edge(int k) const noexcept { return k < near_ || k >= N_ - far_; }
  const PeakSelectionParams& params() const noexcept { return params_; }
  const float* range_envelope() const noexcept { return env_r_.data(); }    // [0, N/2]
  const float* doppler_envelope() const noexcept { return env_d_.data(); }  // [0, L/2]
  int range_main_lobe() const noexcept { return main_lobe_; }

 private:
  int N_ = 0, L_ = 0, near_ = 0, far_ = 0, main_lobe_ = 0;
  PeakSelectionParams params_;
  float margin_ = 1.0f;
  std::vector<float> env_r_, env_d_;
  std::vector<float> sel_r_;        // env_r_ with the main-lobe cells 1..main_lobe_ set to 0
  std::vector<std::int32_t> head_;  // [k]: first kept peak of range bin k, -1 = none
  std::vector<std::int32_t> next_;  // [i]: next kept peak of the same range bin
};

}  // namespace fmcwtrack
