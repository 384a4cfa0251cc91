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

// The motion state (motion_state.hpp): values as in tracks.csv's `motion` column order.
enum class MotionState : std::uint8_t {
  kStatic = 0,   // never seen moving (every track is born static)
  kMoving = 1,   // moving over the ground
  kStopped = 2,  // was moving, now at rest
};

using TrackFilter = KalmanFilter<state_index::kSize, state_index::kSize>;

struct Track {
  std::uint64_t id = 0;
  TrackStatus status = TrackStatus::kTentative;
  bool moving = false;
  MotionState motion = MotionState::kStatic;
  TrackFilter kf;
  float amplitude_db = 0.0f;       // last matched amplitude, smoothed
  PreviousCentroid last_centroid;  // for eq. (8)
  std::uint32_t hit_history = 0;   // bit k: matched k frames ago
  std::int32_t age = 0;            // frames since birth, counting the birth frame
  std::int32_t hits = 0;           // total matched frames
  std::int32_t misses = 0;         // consecutive unmatched frames
  std::int32_t cluster = -1;       // cluster matched this frame, or -1
  double birth_time_s = 0.0;       // time of the birth frame
  double occupied_time_s = 0.0;    // last frame with a hit or a cluster at its place
  float rest_x_m = 0.0f;           // world position where the track was last at rest (its
  float rest_y_m = 0.0f;           // birth, or where it stopped): the travel test's origin
  float hit_px_m = 0.0f;           // filtered centroid at the last hit (the stop model's place)
  float hit_py_m = 0.0f;
};

}  // namespace fmcwtrack
