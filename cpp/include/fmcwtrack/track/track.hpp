// One track: its Kalman filter, life-cycle counters and the features similarity needs.
#pragma once

#include <cstdint>

#include "fmcwtrack/track/kalman.hpp"
#include "fmcwtrack/track/measurement.hpp"
#include "fmcwtrack/track/motion_model.hpp"

namespace fmcwtrack {

enum class TrackStatus : std::uint8_t {
  kTentative = 0,  // born, not yet M hits in N frames
  kConfirmed = 1,  // confirmed and matched this frame
  kCoasting = 2,   // confirmed, unmatched this frame: reported on its prediction
};

using TrackFilter = KalmanFilter<state_index::kSize, state_index::kSize>;

struct Track {
  std::uint64_t id = 0;
  TrackStatus status = TrackStatus::kTentative;
  bool moving = false;
  TrackFilter kf;
  float amplitude_db = 0.0f;       // last matched amplitude, smoothed
  PreviousCentroid last_centroid;  // for eq. (8)
  std::uint32_t hit_history = 0;   // bit k: matched k frames ago
  std::int32_t age = 0;            // frames since birth, counting the birth frame
  std::int32_t hits = 0;           // total matched frames
  std::int32_t misses = 0;         // consecutive unmatched frames
  std::int32_t cluster = -1;       // cluster matched this frame, or -1
};

}  // namespace fmcwtrack
