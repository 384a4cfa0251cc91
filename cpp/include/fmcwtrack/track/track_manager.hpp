// Track management: confirmation after M hits in N frames, coasting on a miss, deletion of a
// confirmed track unmatched for its coast (max_coast_s, or its motion state's: MotionStateStage),
// or when the track leaves the field of view. A tentative track that can no longer reach M hits
// within its first N frames, or is older than confirm_max_s, is deleted.
#pragma once

#include <cmath>

#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class TrackManager {
 public:
  void configure(const TrackerParams& p) noexcept {
    p_ = p.management;
    merged_coast_s_ = p.merged_coast.coast_s;
    cos_max_azimuth_ = std::cos(p_.fov_max_azimuth_rad);
  }

  // Bookkeeping for a frame in which the track was matched (hit) or not (miss).
  void on_hit(Track* t) const noexcept;
  void on_miss(Track* t) const noexcept;

  // After on_hit/on_miss: should the track be removed? `time_s` is the frame time, `coast_s` the
  // track's coast: a confirmed track is deleted at the first frame at which it has been
  // unmatched for coast_s (time stamps within 1 us of it count as equal).
  // `hidden`: the track is unmatched inside another track's matched cluster this frame
  // (merged_coast_s > 0); it then survives until merged_coast_s after its last hit instead.
  bool should_delete(const Track& t, double time_s, float coast_s,
                     bool hidden = false) const noexcept;

  bool in_fov(float x_m, float y_m) const noexcept;

  // Ground speed |(vx, vy)| with hysteresis and the significance test against t->kf's velocity
  // covariance (tracker_params.hpp): updates t->moving. (vx, vy): ground velocity [m/s].
  void update_moving(Track* t, float vx_mps, float vy_mps) const noexcept;

 private:
  int window_hits(const Track& t) const noexcept;
  ManagementParams p_;
  float merged_coast_s_ = 0.0f;
  float cos_max_azimuth_ = 0.0f;
};

}  // namespace fmcwtrack
