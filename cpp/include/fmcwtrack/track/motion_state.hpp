// MotionStateStage: the motion state of each track, moving / stopped / static (docs/track.md),
// and what the state sets: the process noise, the tolerance of the velocity similarity and the
// coast of a confirmed track before deletion.
//
// Transitions, once per frame after the update and the moving flag (TrackManager):
//   born              -> static   (rest point = the birth position)
//   static  -> moving    the moving flag is on and the track is at least start_travel_m from
//                        its rest point (world frame)
//   moving  -> stopped   the moving flag is off (ground speed below moving_speed_mps -
//                        moving_hysteresis_mps); the rest point becomes the current position
//   stopped -> moving    as static -> moving, from the point where it stopped
// A stopped track never returns to static: it was seen moving. The moving flag (the paper's,
// eqs. 11-12) is unchanged; the travel test keeps the centroid jitter of a young static track
// (which can pass the flag's speed test for a few frames) from making it a moving object.
// With `enabled` false every track is static and uses the moving values (the paper).
#pragma once

#include <cstdint>

#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/association/cluster_index.hpp"
#include "fmcwtrack/track/motion_model.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

// Two tracks whose motion histories differ are two objects, whatever their velocities now: an
// older track never seen moving (static state, moving flag off) and a younger one seen moving
// (a person who walked up to a post and stands beside it), or an older stopped track and a
// younger one never seen moving (the post's track born again beside the standing person). A
// younger static track beside an older *moving* one stays a duplicate candidate: a fragment of
// a moving object seeds a track that is static until it has travelled. The duplicate rules use
// it. Always false with the motion states off (every track static).
inline bool distinct_motion(const Track& older, const Track& younger) noexcept {
  const auto never = [](const Track& t) { return t.motion == MotionState::kStatic && !t.moving; };
  return (never(older) && younger.motion != MotionState::kStatic) ||
         (older.motion == MotionState::kStopped && never(younger));
}

class MotionStateStage {
 public:
  void configure(const TrackerParams& p) noexcept;
  // Per frame, before the predictions: the process noise of each state for this dt.
  void begin_frame(float dt_s) noexcept;

  // A new track at world position (wx, wy).
  void on_birth(Track* t, float wx_m, float wy_m) const noexcept;
  // After the moving flag of this frame: the state's transition. (wx, wy): world position.
  void update(Track* t, float wx_m, float wy_m) const noexcept;

  // The process noise Q(dt) of the track's state (begin_frame's dt).
  const TrackCov& process_noise(const Track& t) const noexcept {
    if (!enabled_) return q_moving_;
    switch (t.motion) {
      case MotionState::kStopped:
        return q_stopped_;
      case MotionState::kStatic:
        return q_static_;
      default:
        return q_moving_;
    }
  }
  // Manage stage, for a track left unmatched this frame: is its place occupied, a cluster's
  // measurement point within occupied_radius_m of its prediction `predicted` (any cluster,
  // matched to another track or not)? Then its occupied time is this frame's.
  void mark_occupied(Track* t, const ClusterFeatures& predicted, const ClusterIndex& index,
                     double time_s) const noexcept;

  // Manage stage, for a confirmed track seen moving (moving or stopped), at least min_age_s
  // old at time_s, left unmatched this frame: the stop model, the second hypothesis beside the
  // constant-velocity prediction `predicted`: "it stopped where it was last seen, beside an object
  // at rest, and their plots merged into that object's cluster". It holds when a cluster matched to
  // a track whose moving flag is off (`owner`: the track of each cluster, an index into `tracks`)
  // has its measurement point within occupied_radius_m of the track's filtered centroid at its last
  // hit, nearer than any cluster lies to the prediction. Then the state becomes the stop model's
  // (centroid and box at the last hit, velocity 0 with velocity_sigma_mps), the moving flag goes
  // off and the motion state is stopped. Returns true then; the caller sets the rest point
  // (on_stop).
  bool stop_if_merged(Track* t, const ClusterFeatures& predicted, const ClusterIndex& index,
                      Span<const std::int32_t> owner, Span<const Track> tracks,
                      double time_s) const noexcept;
  // The rest point of a track the stop model stopped: world position (wx, wy).
  void on_stop(Track* t, float wx_m, float wy_m) const noexcept;

  // The coast of a confirmed track in its state: deleted when unmatched this long [s]. A
  // stopped or static track keeps its state's coast while its place is occupied, and goes
  // max_coast_s after its place was last occupied.
  float coast_s(const Track& t) const noexcept {
    if (!enabled_) return moving_coast_s_;
    float coast = moving_coast_s_;
    if (t.motion == MotionState::kStopped) coast = p_.stopped_coast_s;
    if (t.motion == MotionState::kStatic) coast = p_.static_coast_s;
    if (t.motion == MotionState::kMoving || coast <= moving_coast_s_) return coast;
    const double occupied = t.occupied_time_s - t.last_centroid.time_s + moving_coast_s_;
    return occupied < static_cast<double>(coast) ? static_cast<float>(occupied) : coast;
  }

 private:
  MotionStateParams p_;
  bool enabled_ = false, stop_model_ = false;
  float stop_velocity_var_ = 0.0f, stop_min_age_s_ = 0.0f;
  float moving_coast_s_ = 0.0f, accel_psd_ = 0.0f, shape_psd_ = 0.0f;
  TrackCov q_moving_ = TrackCov::Zero(), q_stopped_ = TrackCov::Zero(),
           q_static_ = TrackCov::Zero();
};

}  // namespace fmcwtrack
