// Tracker: the paper's tracking stage for one stream of cluster frames.
//
// Per step: predict every track to the frame time (A(dt), Q(dt) from the time stamps, so dropped
// frames are handled), associate the clusters to the predicted tracks (weighted similarity or the
// Mahalanobis GNN baseline, resolved globally by an optimal assignment on each independent
// component of the gated pairs), update matched tracks with the measurement of eqs. (8)-(10),
// coast or delete the others, and seed a tentative track from every unassigned cluster that is
// not next to an unmatched track (birth_exclusion_m). Extended objects split by the clustering are
// handled on the track side: an unassigned cluster inside a matched track's predicted box (+
// fragment_margin_m) is merged into that track's measurement, and a track inside an older
// confirmed track's box moving alike is removed as its duplicate.
// configure() allocates everything; step() is noexcept and allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/stage_timing.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/track/assignment.hpp"
#include "fmcwtrack/track/similarity.hpp"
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

  // Optional per-step timing (off by default): step() adds the ticks of its predict (steps 1-2),
  // associate (similarity, gating, assignment, fragments), update (Kalman updates, moving flag)
  // and manage (birth exclusion, duplicates, deletions, births, output) parts to *timings, one
  // call each per successful step. A null timings or a clock without a tick source switches it
  // off. (Pipeline::set_timing times the whole Tracker::step as kTracking instead.)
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
  struct Pair {
    std::int32_t track;
    std::int32_t cluster;
    float score;  // > 0: higher is better
  };

  struct KeyIndex {
    float key;
    std::int32_t index;
  };

  ClusterFeatures predicted_features(const Track& t) const noexcept;
  void apply_extent_memory(const ClusterFeatures& predicted, float keep, ClusterFeatures* measured,
                           bool toward_prediction = false) const noexcept;
  void find_candidates(std::size_t nc, TrackFrame* out) noexcept;
  void assign_optimal(std::size_t nt, std::size_t nc, TrackFrame* out) noexcept;
  void assign_greedy() noexcept;
  bool init_track(const ClusterFeatures& c, double time_s, Track* t) noexcept;
  void fill_diagnostics(std::size_t nt, std::size_t nc, TrackFrame* out) noexcept;
  // First position in order_ whose cluster has px >= x (equal to std::lower_bound on sorted_px_).
  std::ptrdiff_t first_cluster_at(float x, std::size_t nc) const noexcept;
  std::size_t bucket_of(float x) const noexcept;  // bucket index of a px, in [0, n_buckets_]
  SimilarityParams track_sim(std::size_t t) const noexcept;  // sim_ for track t
  float pair_score(std::size_t t, const ClusterFeatures& c, bool* gated) const noexcept;
  float extent_keep_ = 0.0f;  // exp(-dt / extent_memory_s) of the current frame
  std::int32_t find_root(std::int32_t v) noexcept;

  TrackerCapacity capacity_;
  TrackerParams params_;
  SimilarityParams sim_;
  MeasurementNoise noise_;
  TrackManager manager_;
  LinearAssignment solver_;
  bool configured_ = false;
  bool have_time_ = false;
  double last_time_s_ = 0.0;
  std::uint64_t next_id_ = 1;
  // Radar pose in the world frame (integrated from ego motion).
  double pose_x_ = 0.0, pose_y_ = 0.0, pose_yaw_ = 0.0;

  StageClock clock_;
  StageTimings* timings_ = nullptr;

  BoundedVector<Track> tracks_;
  const ClusterFeatures* clusters_ = nullptr;
  // Per-frame workspaces.
  std::vector<ClusterFeatures> predicted_;
  std::vector<float> gnn_s_;          // per track: inverse innovation covariance (xx, xy, yy)
  std::vector<float> search_radius_;  // per track
  std::vector<std::int32_t> order_;   // clusters sorted by px
  BoundedVector<Pair> pairs_;
  std::vector<std::int32_t> uf_parent_;  // union-find over tracks then clusters
  std::vector<std::int32_t> comp_start_, comp_nodes_, comp_count_, local_index_;
  std::vector<std::int32_t> comp_rows_, comp_cols_, comp_assign_, track_first_pair_;
  std::vector<double> cost_;
  std::vector<std::int32_t> track_match_, cluster_match_;
  std::vector<std::uint8_t> cluster_gated_, track_gated_, cluster_suppressed_;
  std::vector<std::int32_t> births_;
  std::vector<ClusterFeatures> merged_;  // per track: its cluster plus merged fragments
  std::vector<std::int32_t> fragment_of_;
  std::vector<float> fragment_d2_;
  std::vector<std::uint8_t> duplicate_;
  std::vector<std::uint8_t> hidden_;       // per track: unmatched inside another track's cluster
  std::vector<ClusterFeatures> adjusted_;  // per cluster: measurement point (box_centre_weight)
  std::vector<std::uint8_t> track_static_, has_fragment_;  // per track
  std::vector<std::uint8_t> extent_reads_;  // per track: extent-match readings (0, 1 or 2)
  std::vector<std::int32_t> track_order_;
  std::vector<KeyIndex> track_keys_;        // per track: (px, index), sorted
  std::vector<float> sorted_track_px_;      // track px in track_order_
  std::vector<float> sorted_py_;            // cluster py in order_
  std::vector<float> sorted_px_;            // cluster px in order_ (contiguous search)
  std::vector<KeyIndex> sort_keys_;         // per cluster: (px, index), sorted
  std::vector<std::int32_t> bucket_start_;  // first position in order_ of each px bucket
  std::size_t n_buckets_ = 0;
  float bucket_x0_ = 0.0f, bucket_inv_cell_ = 0.0f;
};

}  // namespace fmcwtrack
