// ExtentModel: what the tracker knows of an extended object's extent beyond the cluster of one
// frame. Three rules (tracker_params.hpp), each off when disabled:
//  - box centre (BoxCentreRule): the measured position is (1 - w) plot mean + w box centre;
//  - extent memory (ExtentMemoryRule): a measured box smaller than the predicted one times
//    keep = exp(-dt / memory_s) is completed on its hidden side (away from the radar);
//  - extent match (ExtentMatchRule): per track, how many completed readings of a cluster the
//    similarity also tries (0, 1 = the radar-side completion, 2 = also toward the prediction).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/motion.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

// A static track for the static extent rule: confirmed (it has had M hits to show motion), never
// seen moving (motion state static, and not flagged moving: with the motion states off every
// track is static), and with the radial velocity of a static point at its position within
// doppler_mps (a walker is born static and stays so until it has travelled
// motion_start_travel_m; its Doppler tells it apart before that, unless it walks at broadside).
inline bool static_track(const Track& track, const EgoMotion* ego, float doppler_mps) noexcept {
  if (track.motion != MotionState::kStatic || track.moving ||
      track.status == TrackStatus::kTentative)
    return false;
  const auto& x = track.kf.state();
  using namespace state_index;
  const float vr = radial_velocity(x(kVx), x(kVy), x(kPx), x(kPy));
  return std::fabs(vr - static_radial_velocity(ego, x(kPx), x(kPy))) < doppler_mps;
}

class ExtentModel {
 public:
  void configure(std::size_t max_tracks, const TrackerParams& p);  // allocates

  // The measurement point of a cluster, in place (box centre rule).
  void centre(ClusterFeatures* c) const noexcept {
    if (box_weight_ <= 0.0f) return;
    const float bx = 0.5f * (c->bx_max_m + c->bx_min_m), by = 0.5f * (c->by_max_m + c->by_min_m);
    c->px_m += box_weight_ * (bx - c->px_m);
    c->py_m += box_weight_ * (by - c->py_m);
  }

  // Once per frame, before the tracks: the memory factor keep of this frame's dt.
  void begin_frame(float dt_s) noexcept;
  // Predict stage, per track: its extent-match readings.
  void prepare_track(std::size_t t, const Track& track, const ClusterFeatures& predicted) noexcept;
  std::uint8_t reads(std::size_t t) const noexcept { return reads_[t]; }

  // A completed reading of `m` against the predicted box `p` (extent match), then centred.
  // toward_prediction: along x toward the predicted box instead of away from the radar.
  void complete(const ClusterFeatures& p, ClusterFeatures* m,
                bool toward_prediction = false) const noexcept;
  // The update's measurement: completed when the memory rule is on.
  void remember(const ClusterFeatures& p, ClusterFeatures* m) const noexcept {
    if (memory_s_ > 0.0f) complete(p, m);
  }

 private:
  float box_weight_ = 0.0f, memory_s_ = 0.0f;
  float match_min_area_ = 0.0f, match_min_speed_ = 0.0f, match_anchor_speed_ = 0.0f;
  float keep_ = 0.0f;
  std::vector<std::uint8_t> reads_;  // per track
};

}  // namespace fmcwtrack
