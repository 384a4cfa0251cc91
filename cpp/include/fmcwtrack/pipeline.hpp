// Pipeline: clustering (Algorithm 1) then tracking (Algorithm 2) for one frame of plots, the
// stages the `fmcwtrack track` command and `fmcwtrack.Tracker.step` run. It owns a Clusterer and
// a Tracker; configure() allocates both, step() is noexcept and allocation-free.
#pragma once

#include <cstddef>

#include "fmcwtrack/cluster/dbscan.hpp"
#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/stage_timing.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack {

class Pipeline {
 public:
  // The clusterer's max_clusters should not exceed the tracker's; clusters beyond the tracker's
  // max_clusters are ignored by it (counted in TrackFrame::stats.clusters_ignored).
  Status configure(const ClusterCapacity& cluster_capacity, const ClusterParams& cluster_params,
                   const TrackerCapacity& track_capacity, const TrackerParams& track_params);

  // Re-sizes the clusterer only (allocates); the tracks are kept.
  Status resize_clusterer(const ClusterCapacity& cluster_capacity);

  // Clusters `n` plots and tracks the clusters at `time_s` (see Tracker::step for the rules).
  // On a tracking error nothing changes in the tracker; clusters() holds this frame's clusters.
  Status step(const Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
              TrackFrame* out) noexcept;

  // Optional timing (off by default): step() adds the ticks of Clusterer::process (kCluster)
  // and Tracker::step (kTracking) to *timings. A null timings or a clock without a tick source
  // switches it off.
  void set_timing(const StageClock& clock, StageTimings* timings) noexcept {
    clock_ = clock;
    timings_ = timings;
  }

  const ClusterFrame& clusters() const noexcept { return cluster_frame_; }
  Tracker& tracker() noexcept { return tracker_; }
  const Tracker& tracker() const noexcept { return tracker_; }
  const Clusterer& clusterer() const noexcept { return clusterer_; }

 private:
  Clusterer clusterer_;
  ClusterFrame cluster_frame_;
  Tracker tracker_;
  bool configured_ = false;
  StageClock clock_;
  StageTimings* timings_ = nullptr;
};

}  // namespace fmcwtrack
