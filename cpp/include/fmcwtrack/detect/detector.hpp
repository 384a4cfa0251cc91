// The detection front end (the paper's Sec. II and III.A): raw cube -> range-Doppler map ->
// CFAR -> max pooling -> TDM-MIMO phase compensation -> azimuth -> detections.
//
//   Detector det;
//   FMCWTRACK_RETURN_IF_ERROR(det.configure(radar, DetectorParams{}, DetectorCapacity{}));
//   DetectionFrame frame;  det.make_frame(&frame);   // sized once
//   det.process(cube, count, &frame);                // per frame, no allocation
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/detect/angle.hpp"
#include "fmcwtrack/detect/cfar.hpp"
#include "fmcwtrack/detect/detection.hpp"
#include "fmcwtrack/detect/elevation.hpp"
#include "fmcwtrack/detect/peak_selection.hpp"
#include "fmcwtrack/detect/pooling.hpp"
#include "fmcwtrack/detect/range_doppler.hpp"

namespace fmcwtrack {

struct DetectorParams {
  RangeDopplerParams range_doppler;
  CfarParams cfar;
  PoolingParams pooling;
  PeakSelectionParams peak;  // step 6b: sidelobe-aware selection, range-edge bins
  AngleParams angle;
  bool tdm_compensation = true;  // TDM-MIMO Doppler phase compensation (step 7)
  double min_range_m = 0.0;      // detections nearer than this are dropped [m]
  double max_range_m = 0.0;      // detections farther than this are dropped (0: none) [m]
  // A pooled peak must also be this far above its CFAR noise estimate. It removes the weak
  // range/Doppler sidelobe ridges of strong targets that smallest-of CFAR lets through (they sit
  // 40+ dB below the target, a few dB above the noise) and matches the point simulator's
  // detection knee (Pd 50 % at 12 dB). 0 = off [dB]
  double min_snr_db = 9.0;
};

struct DetectorCapacity {
  std::size_t max_peaks = 4096;       // pooled peaks kept per frame (strongest first)
  std::size_t max_detections = 2048;  // detections per frame (strongest cells first)
};

Status validate_detector_params(const DetectorParams& p, const RadarConfig& radar);

class Detector {
 public:
  Status configure(const RadarConfig& radar, const DetectorParams& params,
                   const DetectorCapacity& capacity);

  // Sizes `frame` for this detector's capacity (allocates; call once).
  void make_frame(DetectionFrame* frame) const;

  // One frame: `cube` of `count` complex samples in (chirp, rx, sample) order. Detections come
  // strongest cell first. A wrong size returns an error and leaves `out` empty (an unsized
  // frame is an error too); non-finite samples are replaced by 0 and counted in the stats.
  Status process(const cfloat* cube, std::size_t count, DetectionFrame* out) noexcept;

  const RangeDoppler& range_doppler() const noexcept { return rd_; }
  RangeDoppler& range_doppler() noexcept { return rd_; }
  const std::uint8_t* cfar_mask() const noexcept { return hit_.data(); }  // [k][d], last frame
  const float* noise() const noexcept { return noise_.data(); }           // [k][d], linear
  const DetectorParams& params() const noexcept { return params_; }
  const PeakSelection& peak_selection() const noexcept { return select_; }
  const float* angle_envelope() const noexcept { return env_a_.data(); }  // [0, angle_bins/2]
  const RadarConfig& radar() const noexcept { return radar_; }
  AngleEstimator& angle() noexcept { return angle_; }
  const VirtualArray& virtual_array() const noexcept { return va_; }
  std::size_t cube_size() const noexcept { return rd_.shape().cube_size(); }

 private:
  struct Peak {
    float power = 0.0f;
    float noise = 0.0f;
    std::int32_t k = 0, d = 0;
  };
  static bool stronger(const Peak& a, const Peak& b) noexcept;
  Status configure_array(const RadarConfig& radar, const AngleParams& angle);
  const cfloat* covariance(int k) noexcept;  // [V][V] of range bin k (cached per frame)
  // [V][V] over Doppler bins d-span..d+span of range bin k, into out.
  void local_covariance(int k, int d, int span, cfloat* out) const noexcept;

  RadarConfig radar_;
  DetectorParams params_;
  DetectorCapacity capacity_;
  RangeDoppler rd_;
  Cfar cfar_;
  AngleEstimator angle_;
  ElevationEstimator elevation_;
  // Virtual array (configure): the angle stage's elements, each element's slot and calibration.
  VirtualArray va_;
  int az_count_ = 0;
  std::array<int, kMaxElements> az_elem_{};  // cube element of azimuth-row element j
  std::array<int, kMaxElements> slot_of_{};  // TDM slot of cube element n
  std::array<cfloat, kMaxElements> gain_{};  // calibration gain of cube element n
  bool calibrate_ = false;                   // apply gain_ (not all unity)
  bool has_elevation_ = false;
  float range_bias_ = 0.0f;  // compRangeBiasAndRxChanPhase range bias [m]
  std::vector<std::uint8_t> hit_;
  std::vector<float> noise_;
  std::vector<std::uint32_t> hit_index_;  // flat indices of this frame's CFAR hits, in order
  std::vector<Peak> peaks_;               // heap of the strongest, capacity max_peaks
  PeakSelection select_;
  std::vector<PeakSelection::Candidate> cand_;  // peaks_ as selection candidates
  std::vector<std::uint8_t> keep_;
  std::vector<float> env_a_;             // FFT beamformer's sidelobe envelope over angle-grid bins
  std::vector<cfloat> cov_;              // [k][V][V]
  std::vector<std::uint8_t> cov_ready_;  // per range bin, this frame
  double range_res_ = 0.0, vel_res_ = 0.0;
  int min_bin_ = 0, max_bin_ = 0;
  float min_snr_ratio_ = 0.0f;  // 10^(min_snr_db / 10)
  bool configured_ = false;
};

}  // namespace fmcwtrack
