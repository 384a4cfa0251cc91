// FilterStage: the Kalman side of Algorithm 2. Predicts every track to the frame time (A(dt),
// Q(dt) from the time stamps, so dropped frames are handled; steps 1-2), gives each track's
// predicted feature vector for the similarity, updates a matched track with the measurement of
// eqs. (8)-(10) (steps 5-10), and starts a new track's filter from a cluster.
#pragma once

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/measurement.hpp"
#include "fmcwtrack/track/motion_state.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/track_frame.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class FilterStage {
 public:
  void configure(const TrackerParams& p) noexcept;

  // Per frame, dt the time since the previous frame (0 on the first): the amplitude weight
  // 1 - exp(-dt / amplitude_tau_s) of this frame's updates.
  void begin_frame(double dt_s) noexcept;
  // Predicts every track by dt > 0 seconds with the process noise of its motion state;
  // failures are counted (the track keeps its state).
  void predict(Span<Track> tracks, float dt_s, const MotionStateStage& motion,
               TrackerStats* stats) const noexcept;
  // The predicted features of a track: its centroid, box, area, the predicted radial velocity
  // (velocity on the line of sight) and its smoothed amplitude.
  static ClusterFeatures predicted_features(const Track& t) noexcept;
  // Updates `t` with the measurement `m` (Cartesian, its polar form is derived) at time_s.
  // Returns false (and counts a filter failure) when the filter rejects it.
  bool update(const ClusterFeatures& m, double time_s, Track* t,
              TrackerStats* stats) const noexcept;
  // A new track's filter and life-cycle fields from cluster `c` (false: the filter rejects it).
  bool init(const ClusterFeatures& c, double time_s, Track* t) const noexcept;

 private:
  float amplitude_tau_s_ = 1.0f, amplitude_weight_ = 0.0f;
  float init_pos_sigma_ = 0.0f, init_box_sigma_ = 0.0f;
  int confirm_hits_ = 1;
  MeasurementNoise noise_;
};

}  // namespace fmcwtrack
