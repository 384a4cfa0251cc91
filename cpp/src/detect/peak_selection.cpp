#include "fmcwtrack/detect/peak_selection.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

Status parse_peak_selection(const char* name, PeakSelectionMode* out) {
  if (std::strcmp(name, "pooling") == 0) {
    *out = PeakSelectionMode::kPooling;
  } else if (std::strcmp(name, "sidelobe") == 0) {
    *out = PeakSelectionMode::kSidelobe;
  } else {
    return Status::invalid("peak_selection", "must be pooling or sidelobe");
  }
  return Status::ok();
}

const char* peak_selection_name(PeakSelectionMode m) {
  return m == PeakSelectionMode::kPooling ? "pooling" : "sidelobe";
}

Status validate_peak_selection_params(const PeakSelectionParams& p, int range_bins) {
  if (!(p.sidelobe_margin_db >= 0.0) || !(p.sidelobe_margin_db <= 60.0))
    return Status::invalid("sidelobe_margin_db", "must be in [0, 60] dB");
  if (p.range_edge_near_bins < 0) return Status::invalid("range_edge_near_bins", "must be >= 0");
  if (p.range_edge_far_bins < 0) return Status::invalid("range_edge_far_bins", "must be >= 0");
  if (p.range_edge_near_bins + p.range_edge_far_bins >= range_bins)
    return Status::invalid("range_edge_near_bins",
                           "range_edge_near_bins + range_edge_far_bins must leave range bins");
  return Status::ok();
}

// |sum_i w[i] exp(-j 2 pi i x / n)|^2, in double, by a rotating phasor.
static double dtft_power(const float* w, int taper, int n, double x) {
  const double step = -2.0 * kPi * x / n;
  const std::complex<double> rot(std::cos(step), std::sin(step));
  std::complex<double> ph(1.0, 0.0), acc(0.0, 0.0);
  for (int i = 0; i < taper; ++i) {
    acc += static_cast<double>(w[i]) * ph;
    ph *= rot;
    if ((i & 63) == 63) ph /= std::abs(ph);  // keep the phasor on the unit circle
  }
  return std::norm(acc);
}

void window_envelope(const float* w, int taper_length, int n, float* env) {
  const int half = n / 2;
  constexpr int kSteps = 32;  // delta = j / (2 * kSteps), j = 0..kSteps
  std::vector<double> e(static_cast<std::size_t>(half) + 1, 0.0);
  for (int j = 0; j <= kSteps; ++j) {
    const double delta = 0.5 * j / kSteps;
    const double peak = dtft_power(w, taper_length, n, delta);
    if (!(peak > 0.0)) continue;
    for (int m = 0; m <= half; ++m) {
      const double a = dtft_power(w, taper_length, n, m - delta);
      const double b = dtft_power(w, taper_length, n, m + delta);
      e[static_cast<std::size_t>(m)] =
          std::max(e[static_cast<std::size_t>(m)], std::max(a, b) / peak);
    }
  }
  e[0] = 1.0;
  double run = 0.0;
  for (int m = half; m >= 0; --m) {
    run = std::max(run, e[static_cast<std::size_t>(m)]);
    env[m] = static_cast<float>(std::min(1.0, run));
  }
}

int main_lobe_half_width(const float* w, int taper_length, int n) {
  // First minimum of the continuous response |W(x)|^2, x > 0, on a 1/64-bin grid.
  double prev = dtft_power(w, taper_length, n, 0.0);
  double x_null = 0.5 * n;
  for (int i = 1; i <= 32 * n; ++i) {
    const double x = i / 64.0;
    const double v = dtft_power(w, taper_length, n, x);
    if (v > prev) {
      x_null = (i - 1) / 64.0;
      break;
    }
    prev = v;
  }
  return std::max(0, static_cast<int>(std::floor(x_null - 0.5)));
}

Status PeakSelection::configure(int range_bins, int doppler_bins, const float* range_window,
                                const float* doppler_window, const PeakSelectionParams& params,
                                std::size_t max_candidates) {
  FMCWTRACK_RETURN_IF_ERROR(validate_peak_selection_params(params, range_bins));
  N_ = range_bins;
  L_ = doppler_bins;
  near_ = params.range_edge_near_bins;
  far_ = params.range_edge_far_bins;
  params_ = params;
  margin_ = static_cast<float>(std::pow(10.0, params.sidelobe_margin_db / 10.0));
  env_r_.assign(static_cast<std::size_t>(N_ / 2) + 1, 0.0f);
  env_d_.assign(static_cast<std::size_t>(L_ / 2) + 1, 0.0f);
  sel_r_ = env_r_;
  if (params.peak_selection == PeakSelectionMode::kSidelobe) {
    window_envelope(range_window, N_, N_, env_r_.data());
    window_envelope(doppler_window, L_, L_, env_d_.data());
    // Range main lobe: cells strictly inside it are the return itself (a point target's +-1
    // bins under a Hann window) and, on a contour, the neighbouring scatterers; they are left
    // to CFAR, the SNR floor and pooling as before, so a run of cells keeps every bin.
    main_lobe_ = main_lobe_half_width(range_window, N_, N_);
    sel_r_ = env_r_;
    for (int m = 1; m <= main_lobe_ && m <= N_ / 2; ++m) sel_r_[static_cast<std::size_t>(m)] = 0.0f;
  }
  head_.assign(static_cast<std::size_t>(N_), -1);
  next_.assign(max_candidates, -1);
  return Status::ok();
}

std::size_t PeakSelection::select(const Candidate* c, std::size_t n, std::uint8_t* keep) noexcept {
  n = std::min(n, next_.size());
  if (params_.peak_selection == PeakSelectionMode::kPooling) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < n; ++i) {
      keep[i] = in_edge(c[i].k) ? 0 : 1;
      kept += keep[i];
    }
    return kept;
  }
  std::fill(head_.begin(), head_.end(), -1);
  const int N = N_, L = L_, halfN = N_ / 2;
  const float* reach = env_r_.data();  // non-increasing: bounds the search
  const float* er = sel_r_.data();
  const float* ed = env_d_.data();
  float pmax = 0.0f;  // strongest anchor
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float p = c[i].power;
    const int k = c[i].k, d = c[i].d;
    bool explained = false;
    // Anchors m range bins away, nearest first; er is non-increasing, so once the strongest
    // anchor's envelope at distance m is below p no farther anchor can explain the cell.
    for (int m = 0; m <= halfN && !explained; ++m) {
      if (pmax * reach[m] * margin_ < p) break;
      for (int side = 0; side < 2 && !explained; ++side) {
        if (side == 1 && (m == 0 || 2 * m == N)) break;
        int kk = side == 0 ? k - m : k + m;
        kk = kk < 0 ? kk + N : (kk >= N ? kk - N : kk);
        for (std::int32_t a = head_[static_cast<std::size_t>(kk)]; a >= 0;
             a = next_[static_cast<std::size_t>(a)]) {
          int dd = d - c[a].d;
          dd = dd < 0 ? -dd : dd;
          dd = std::min(dd, L - dd);
          if (c[a].power * er[m] * ed[dd] * margin_ >= p) {
            explained = true;
            break;
          }
        }
      }
    }
    if (explained) {
      keep[i] = 0;
      continue;
    }
    if (pmax < p) pmax = p;
    next_[i] = head_[static_cast<std::size_t>(k)];
    head_[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
    keep[i] = in_edge(k) ? 0 : 1;
    kept += keep[i];
  }
  return kept;
}

}  // namespace fmcwtrack
