// Spectral windows for the range and Doppler FFTs. Symmetric definitions (w[0] = w[n-1]), the
// same as numpy's hanning/hamming/blackman, so tests can rebuild them independently.
#pragma once

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

enum class WindowKind { kRectangular, kHann, kHamming, kBlackman };

// "rectangular", "hann", "hamming", "blackman" <-> WindowKind. Parsing names `field` on error.
Status parse_window(const char* name, const char* field, WindowKind* out);
const char* window_name(WindowKind kind);

// Writes the n coefficients of `kind` to out[0..n).
void make_window(WindowKind kind, int n, float* out);

}  // namespace fmcwtrack
