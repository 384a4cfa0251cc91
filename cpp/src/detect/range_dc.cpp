#include "fmcwtrack/detect/range_dc.hpp"

#include <algorithm>
#include <cstring>

namespace fmcwtrack {

Status parse_dc_removal(const char* name, DcRemoval* out) {
  if (std::strcmp(name, "off") == 0) {
    *out = DcRemoval::kOff;
  } else if (std::strcmp(name, "frame") == 0) {
    *out = DcRemoval::kFrame;
  } else if (std::strcmp(name, "calibration") == 0) {
    *out = DcRemoval::kCalibration;
  } else {
    return Status::invalid("dc_removal", "must be off, frame or calibration");
  }
  return Status::ok();
}

const char* dc_removal_name(DcRemoval m) {
  switch (m) {
    case DcRemoval::kOff:
      return "off";
    case DcRemoval::kFrame:
      return "frame";
    case DcRemoval::kCalibration:
      return "calibration";
  }
  return "?";
}

Status validate_range_dc_params(const RangeDcParams& p, int range_bins) {
  if (p.dc_near_bins < 0) return Status::invalid("dc_near_bins", "must be >= 0");
  if (p.dc_far_bins < 0) return Status::invalid("dc_far_bins", "must be >= 0");
  if (p.dc_removal != DcRemoval::kOff && p.dc_near_bins + p.dc_far_bins > range_bins / 2)
    return Status::invalid("dc_near_bins", "dc_near_bins + dc_far_bins must be <= range bins / 2");
  if (p.dc_calibration_chirps < 1) return Status::invalid("dc_calibration_chirps", "must be >= 1");
  return Status::ok();
}

Status RangeDc::configure(int range_bins, int loops, int elements, const RangeDcParams& params) {
  FMCWTRACK_RETURN_IF_ERROR(validate_range_dc_params(params, range_bins));
  N_ = range_bins;
  L_ = loops;
  V_ = elements;
  params_ = params;
  bin_.clear();
  if (params.dc_removal != DcRemoval::kOff) {
    for (int k = 0; k < params.dc_near_bins; ++k) bin_.push_back(k);
    for (int k = range_bins - params.dc_far_bins; k < range_bins; ++k) bin_.push_back(k);
  }
  const std::size_t n = static_cast<std::size_t>(V_) * bin_.size();
  sum_.assign(n, cfloat(0.0f, 0.0f));
  mean_.assign(n, cfloat(0.0f, 0.0f));
  chirps_seen_ = 0;
  return Status::ok();
}

void RangeDc::reset() noexcept {
  std::fill(sum_.begin(), sum_.end(), cfloat(0.0f, 0.0f));
  chirps_seen_ = 0;
}

void RangeDc::apply(cfloat* y, std::size_t pitch, const float* w) noexcept {
  if (bin_.empty()) return;
  const std::size_t B = bin_.size();
  const bool frozen = params_.dc_removal == DcRemoval::kCalibration && calibrated();
  if (!frozen) {
    float wsum = 0.0f;
    for (int l = 0; l < L_; ++l) wsum += w[l];
    const float inv = wsum != 0.0f ? 1.0f / wsum : 0.0f;
    for (int n = 0; n < V_; ++n)
      for (std::size_t b = 0; b < B; ++b) {
        const std::size_t off = static_cast<std::size_t>(n) * static_cast<std::size_t>(N_) +
                                static_cast<std::size_t>(bin_[b]);
        cfloat s(0.0f, 0.0f);
        for (int l = 0; l < L_; ++l) s += y[static_cast<std::size_t>(l) * pitch + off];
        mean_[static_cast<std::size_t>(n) * B + b] = s * inv;
      }
    if (params_.dc_removal == DcRemoval::kCalibration) {
      // Running mean over the chirps seen so far: sum of frame means weighted by their chirps.
      chirps_seen_ += L_;
      const float inv_seen = 1.0f / static_cast<float>(chirps_seen_ / L_);
      for (std::size_t i = 0; i < mean_.size(); ++i) {
        sum_[i] += mean_[i];
        mean_[i] = sum_[i] * inv_seen;
      }
    }
  }
  for (int l = 0; l < L_; ++l) {
    cfloat* row = y + static_cast<std::size_t>(l) * pitch;
    const float wl = w[l];
    for (int n = 0; n < V_; ++n)
      for (std::size_t b = 0; b < B; ++b)
        row[static_cast<std::size_t>(n) * static_cast<std::size_t>(N_) +
            static_cast<std::size_t>(bin_[b])] -= wl * mean_[static_cast<std::size_t>(n) * B + b];
  }
}

}  // namespace fmcwtrack
