// EgoPipeline: clustering and tracking of one radar's plots, frame by frame, for a radar that may
// move: EgoMotionStage (ego motion, pose, compensation, eq. 12) -> Clusterer (on compensated
// velocities) -> EgoTracking::prepare -> Tracker -> EgoTracking::finish (ego_tracking.hpp).
// With no ego motion (nullptr, zeros, or no estimate requested) it gives exactly the tracker's
// static-radar result. configure() allocates; step() is noexcept and allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/cluster/dbscan.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion.hpp"
#include "fmcwtrack/ego/ego_params.hpp"
#include "fmcwtrack/ego/ego_tracking.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack {

struct EgoPipelineConfig {
  ClusterCapacity cluster{};  // cluster.max_plots also sizes the ego fit
  TrackerCapacity track{};
};

struct EgoPipelineFrame {
  EgoFrame ego{};           // ego motion used, fit, pose, separation stats
  ClusterFrame clusters{};  // labels per plot, features (radar frame, compensated)
  TrackFrame tracks{};      // tracks (radar frame + world_x/y; ego_tracking.hpp)
  // Per plot, two classifications (docs/ego.md, "Two-stage plot classification"):
  BoundedVector<std::uint8_t> moving_doppler;  // stage 1: eq. (12) alone (the plot's Doppler)
  BoundedVector<std::uint8_t> moving;          // stage 2: eq. (12) OR fed back from the tracks

  void configure(const EgoPipelineConfig& config);  // allocates
};

class EgoPipeline {
 public:
  [[nodiscard]] Status configure(const EgoPipelineConfig& config, const EgoParams& ego,
                                 const ClusterParams& cluster, const TrackerParams& track);
  void reset() noexcept;

  // One frame: plots[0..n) are compensated in place (radar frame). `ego` may be nullptr.
  // Plots beyond cluster.max_plots are ignored (the clustering's overflow policy).
  [[nodiscard]] Status step(Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
                            EgoPipelineFrame* out) noexcept;

 private:
  bool configured_ = false;
  EgoPipelineConfig config_{};
  EgoMotionStage stage_{};
  Clusterer clusterer_{};
  Tracker tracker_{};
  EgoTracking tracking_{};
};

}  // namespace fmcwtrack
