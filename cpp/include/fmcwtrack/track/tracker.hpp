// Tracker: the paper's tracking stage (Algorithm 2) for one stream of cluster frames, composed of
// stages that each own their parameters and workspace (docs/track.md):
//   predict   FilterStage (A(dt), Q(dt) from the time stamps) and each track's predicted
//             features; the per-track state the later stages need
//   associate Association: candidate search (ClusterIndex), a scorer (weighted similarity,
//             eqs. 2-7, or the Mahalanobis GNN baseline), optimal or greedy assignment
//   refine    FragmentMerger: the matched tracks' measurements (extended objects split by the
//             clustering), ExtentModel (box centre, extent memory)
//   update    FilterStage, eqs. (8)-(10); hit/miss bookkeeping, the moving flag and the
//             motion state (MotionStateStage: process noise, velocity tolerance, coast)
//   manage    MergedCoast, BirthExclusion, DuplicatePruner, TrackManager (M/N/K, FOV),
//             TrackInitiator (births)
//   emit      the TrackFrame
// configure() allocates everything; step() is noexcept and allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/motion.hpp"
#include "fmcwtrack/core/stage_timing.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/track/association/association.hpp"
#include "fmcwtrack/track/association/cluster_index.hpp"
#include "fmcwtrack/track/extended/duplicate_pruner.hpp"
#include "fmcwtrack/track/extended/extent_model.hpp"
#include "fmcwtrack/track/extended/fragment_merger.hpp"
#include "fmcwtrack/track/extended/occlusion.hpp"
#include "fmcwtrack/track/filter_stage.hpp"
#include "fmcwtrack/track/frame_output.hpp"
#include "fmcwtrack/track/initiator.hpp"
#include "fmcwtrack/track/motion_state.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/track_frame.hpp"
#include "fmcwtrack/track/track_manager.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

class Tracker {
 public:
  // Validates params (the Status names the first bad field) and allocates. Resets all tracks;
  // track ids keep counting up across configure() calls of the same Tracker.
  Status configure(const TrackerCapacity& capacity, const TrackerParams& params);

  // Processes one frame of `n` clusters at `time_s` (strictly after the previous frame's time;
  // otherwise kInvalidArgument "time_s" and nothing changes). `ego` may be null (static radar).
  // Clusters with a non-finite feature are rejected (kInvalidArgument "clusters", nothing
  // changes). `out` must be configured for at least this tracker's capacity.
  Status step(const ClusterFeatures* clusters, std::size_t n, double time_s, const EgoMotion* ego,
              TrackFrame* out) noexcept;

  // Optional per-step timing (off by default): step() adds the ticks of its predict, associate
  // (with refine), update and manage (with emit) parts to *timings, one call each per successful
  // step. A null timings or a clock without a tick source switches it off.
  // (Pipeline::set_timing times the whole Tracker::step as kTracking instead.)
  void set_timing(const StageClock& clock, StageTimings* timings) noexcept {
    clock_ = clock;
    timings_ = timings;
  }

  // Drops every track and the time base (ids keep counting).
  void reset() noexcept;

  const TrackerParams& params() const noexcept { return params_; }
  const TrackerCapacity& capacity() const noexcept { return capacity_; }
  std::size_t num_tracks() const noexcept { return tracks_.size(); }
  std::uint64_t next_id() const noexcept { return next_id_; }

 private:
  Status check_input(const ClusterFeatures* clusters, std::size_t n, double time_s,
                     const EgoMotion* ego, const TrackFrame* out) const noexcept;
  void predict(double dt_s, const EgoMotion* ego, TrackerStats* stats) noexcept;
  void associate(std::size_t nc, TrackFrame* out) noexcept;
  void refine(const EgoMotion* ego, TrackerStats* stats) noexcept;
  void update(double time_s, const EgoMotion* ego, TrackerStats* stats) noexcept;
  void manage(double time_s, const EgoMotion* ego, TrackFrame* out) noexcept;
  void emit_diagnostics(TrackDiagnostics* d) const noexcept;
  void world_xy(const Track& t, float* wx, float* wy) const noexcept;
  Span<const Track> tracks() const noexcept { return {tracks_.data(), tracks_.size()}; }
  Span<const ClusterFeatures> predicted() const noexcept { return {predicted_.data(), nt_}; }

  TrackerCapacity capacity_;
  TrackerParams params_;
  bool configured_ = false;
  bool have_time_ = false;
  double last_time_s_ = 0.0;
  std::uint64_t next_id_ = 1;
  Pose2 pose_;  // radar pose in the world frame (integrated from the ego motion)
  double pose_cos_ = 1.0, pose_sin_ = 0.0;  // of pose_.yaw_rad, once per frame
  StageClock clock_;
  StageTimings* timings_ = nullptr;

  // The stages.
  FilterStage filter_;
  MotionStateStage motion_;
  ExtentModel extent_;
  ClusterIndex index_;
  Association association_;
  FragmentMerger fragments_;
  MergedCoast merged_coast_;
  BirthExclusion birth_exclusion_;
  DuplicatePruner duplicates_;
  TrackManager manager_;
  TrackInitiator initiator_;

  // The frame: tracks (id order), their predictions, the clusters at their measurement point.
  BoundedVector<Track> tracks_;
  std::vector<ClusterFeatures> predicted_;  // per track present before births
  std::vector<ClusterFeatures> clusters_;   // per cluster (box centre rule applied)
  std::size_t nt_ = 0, nc_ = 0;
};

}  // namespace fmcwtrack
