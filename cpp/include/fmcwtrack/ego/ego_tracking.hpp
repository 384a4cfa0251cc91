// EgoTracking: what the pipeline does around the tracker when the radar moves.
//
// Order per frame:
//   EgoMotionStage::process   ego motion (given / estimated), pose, compensated plot velocities,
//                             per-plot moving mask (eq. 12)
//   Clusterer::process        on the compensated plots: V_thres compares velocities over ground
//   EgoTracking::prepare      the tracker's input clusters and ego (below)
//   Tracker::step
//   EgoTracking::finish       radar-frame and world-frame outputs, the moving flags
//
// Where the Kalman filter lives (`filter_frame`):
// - kWorld (default): clusters are moved to the world frame (centroid and box; vr stays the
//   compensated radial velocity over the ground) and the tracker runs as for a static radar
//   (ego = null). A static post is then a static target, a pedestrian moves with its own
//   constant velocity, and the constant-velocity model holds whatever the radar does (turns
//   included). Approximation: the tracker takes the line of sight of eqs. (8)-(10) and of its
//   predicted radial velocity from the world origin, not from the radar's current position;
//   both agree for targets ahead and differ for targets far to the side of a radar that has
//   travelled.
// - kRadar: the tracker runs in the radar frame with relative velocities (its state is what the
//   radar sees), given the ego motion; the clusters' vr are turned back into relative radial
//   velocities (vr + V_static at the centroid) so that its measurement model stays consistent.
//   Its velocity then carries the ego motion (-5 m/s for every post at 5 m/s), the ego error
//   and, in turns, a rotation the constant-velocity model does not describe.
// docs/ego.md gives the measurements of both on scenario C.
//
// Outputs (finish), in both modes: the track's x, y and box in the radar frame at this frame;
// vx, vy its velocity over the ground in the radar frame's axes (for a static radar: the
// tracker's velocity); world_x, world_y its centroid in the world frame from the exact pose
// (pose.hpp). Covariance: the position and velocity blocks are rotated with the frame.
//
// Moving flag: from a moving radar (|v_ego| >= moving_min_ego_speed_mps) the flag of
// MovingTrackFlags (moving_flag.hpp): evidence from the track's plots (eq. 12 and their
// compensated Doppler) and its velocity over the ground, smoothed with hysteresis. A static or
// slow radar keeps the tracker's own flag (the ground-speed rule of the tracking issue).
// Per-plot output mask (stage 2 of the plot classification; eq. (12) alone is stage 1): eq. (12),
// OR the plot's cluster feeds a confirmed moving track, OR no confirmed track claims the plot and
// it lies within claim_margin_m of a confirmed moving track's box (radar frame).
//
// Static radar (ego all zeros): prepare() copies the clusters unchanged, the tracker sees
// ego = null and finish() changes nothing: the tracks are bit-identical to the tracker's
// without ego.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion.hpp"
#include "fmcwtrack/ego/ego_params.hpp"
#include "fmcwtrack/ego/moving_flag.hpp"
#include "fmcwtrack/track/track_frame.hpp"

namespace fmcwtrack {

class EgoTracking {
 public:
  struct Config {
    std::size_t max_clusters = 512;
    std::size_t max_tracks = 256;
  };
  using Params = EgoTrackingParams;

  [[nodiscard]] Status configure(const Config& config, const Params& params);
  void reset() noexcept;

  // The tracker's input: `*clusters_out` (n entries, owned by this object until the next call)
  // and `*ego_out` (nullptr or &ef.ego).
  [[nodiscard]] Status prepare(const EgoFrame& ef, const ClusterFeatures* clusters, std::size_t n,
                               const ClusterFeatures** clusters_out,
                               const EgoMotion** ego_out) noexcept;

  // After Tracker::step: rewrites `tracks` (see above). plots[0..n_plots) are the compensated
  // plots (radar frame) and labels[0..n_plots) the clustering's labels; plot_moving[0..n_plots)
  // is eq. (12)'s mask on input and the final per-plot mask on output.
  [[nodiscard]] Status finish(const EgoFrame& ef, const Plot* plots, const std::int32_t* labels,
                              std::uint8_t* plot_moving, std::size_t n_plots,
                              std::size_t n_clusters, TrackFrame* tracks) noexcept;

  const Params& params() const noexcept { return params_; }

 private:
  Params params_{};
  bool configured_ = false;
  bool world_ = true;  // this frame's clusters went to the world frame
  BoundedVector<ClusterFeatures> clusters_;
  BoundedVector<float> fraction_;
  BoundedVector<std::int32_t> counts_;
  BoundedVector<MovingEvidence> moments_;  // per cluster
  BoundedVector<std::uint8_t> cluster_moving_;
  BoundedVector<std::uint64_t> ids_;
  BoundedVector<MovingEvidence> evidence_;
  BoundedVector<std::uint8_t> flags_;
  MovingTrackFlags doppler_;
};

}  // namespace fmcwtrack
