// Step 1b: DC / antenna-coupling removal on the near and far range bins, as TI's
// calibDcRangeSig. The TX->RX coupling and the receiver's DC offset put a static return at
// range bin 0 that spreads over the first bins and, the range FFT being periodic, wraps to the
// last ones. On those bins only, per virtual element, a DC signature is subtracted from every
// chirp's range-FFT output:
//   kFrame       the mean over the chirps of this frame (static clutter removal restricted to
//                the DC bins: a mover there keeps its Doppler line, a static object is removed);
//   kCalibration the mean over the first `dc_calibration_chirps` chirps seen by the detector
//                (running mean until then, frozen after), like TI's calibration at sensor start
//                or a calibration capture processed first;
//   kOff         nothing.
// The chain applies the Doppler window before the range FFT, so the stage works on windowed
// chirps y_l = w_l Y_l: the chirp mean is sum_l y_l / sum_l w_l, and w_l * mean is removed.
// With static clutter removal on, the mean over chirps is already removed from every bin and
// this stage does nothing.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

using cfloat = std::complex<float>;

enum class DcRemoval { kOff, kFrame, kCalibration };

Status parse_dc_removal(const char* name, DcRemoval* out);  // "off", "frame", "calibration"
const char* dc_removal_name(DcRemoval m);

struct RangeDcParams {
  // "off", "frame" (per-bin mean over the frame's chirps) or "calibration" (a mean measured
  // once over dc_calibration_chirps); off by default, since it also removes a static object
  // within the DC bins.
  DcRemoval dc_removal = DcRemoval::kOff;
  int dc_near_bins = 9;             // bins [0, n) (TI calibDcRangeSig positiveBinIdx + 1)
  int dc_far_bins = 5;              // bins [N - n, N) (TI calibDcRangeSig -negativeBinIdx)
  int dc_calibration_chirps = 256;  // kCalibration: chirps averaged (TI numAvg), whole frames
};

Status validate_range_dc_params(const RangeDcParams& p, int range_bins);

class RangeDc {
 public:
  Status configure(int range_bins, int loops, int elements, const RangeDcParams& params);

  // `y`: the windowed range-FFT output, loop l, element n, bin k at y[l * pitch + n * N + k];
  // `w`: the Doppler window (L values). Removes the signature in place. No allocation.
  void apply(cfloat* y, std::size_t pitch, const float* w) noexcept;

  // kCalibration: forgets the signature (the next frames measure it again).
  void reset() noexcept;
  bool calibrated() const noexcept { return chirps_seen_ >= params_.dc_calibration_chirps; }
  const RangeDcParams& params() const noexcept { return params_; }
  int bins() const noexcept { return static_cast<int>(bin_.size()); }

 private:
  int N_ = 0, L_ = 0, V_ = 0;
  RangeDcParams params_;
  std::vector<int> bin_;      // the DC bins, near then far
  std::vector<cfloat> sum_;   // [n][b]: kCalibration, sum of the chirp means * chirps
  std::vector<cfloat> mean_;  // [n][b]: the signature applied this frame
  long chirps_seen_ = 0;
};

}  // namespace fmcwtrack
