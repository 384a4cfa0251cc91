#include "fmcwtrack/detect/window.hpp"

#include <cmath>
#include <cstring>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

Status parse_window(const char* name, const char* field, WindowKind* out) {
  if (std::strcmp(name, "rectangular") == 0) {
    *out = WindowKind::kRectangular;
  } else if (std::strcmp(name, "hann") == 0) {
    *out = WindowKind::kHann;
  } else if (std::strcmp(name, "hamming") == 0) {
    *out = WindowKind::kHamming;
  } else if (std::strcmp(name, "blackman") == 0) {
    *out = WindowKind::kBlackman;
  } else {
    return Status::invalid(field, "must be one of rectangular, hann, hamming, blackman");
  }
  return Status::ok();
}

const char* window_name(WindowKind kind) {
  switch (kind) {
    case WindowKind::kRectangular:
      return "rectangular";
    case WindowKind::kHann:
      return "hann";
    case WindowKind::kHamming:
      return "hamming";
    case WindowKind::kBlackman:
      return "blackman";
  }
  return "unknown";
}

void make_window(WindowKind kind, int n, float* out) {
  if (n == 1 || kind == WindowKind::kRectangular) {
    for (int i = 0; i < n; ++i) out[i] = 1.0f;
    return;
  }
  // Computed in double, rounded once, so both FFT backends and numpy see the same values.
  for (int i = 0; i < n; ++i) {
    const double x = 2.0 * kPi * i / (n - 1);
    double w = 1.0;
    switch (kind) {
      case WindowKind::kHann:
        w = 0.5 - 0.5 * std::cos(x);
        break;
      case WindowKind::kHamming:
        w = 0.54 - 0.46 * std::cos(x);
        break;
      case WindowKind::kBlackman:
        w = 0.42 - 0.5 * std::cos(x) + 0.08 * std::cos(2.0 * x);
        break;
      case WindowKind::kRectangular:
        break;
    }
    out[i] = static_cast<float>(w);
  }
}

}  // namespace fmcwtrack
