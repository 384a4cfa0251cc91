#include "fmcwtrack/pipeline.hpp"

namespace fmcwtrack {

Status Pipeline::configure(const ClusterCapacity& cluster_capacity,
                           const ClusterParams& cluster_params,
                           const TrackerCapacity& track_capacity,
                           const TrackerParams& track_params) {
  configured_ = false;
  FMCWTRACK_RETURN_IF_ERROR(clusterer_.configure(cluster_capacity, cluster_params));
  FMCWTRACK_RETURN_IF_ERROR(tracker_.configure(track_capacity, track_params));
  cluster_frame_.reserve(cluster_capacity);
  configured_ = true;
  return Status::ok();
}

Status Pipeline::resize_clusterer(const ClusterCapacity& cluster_capacity) {
  FMCWTRACK_RETURN_IF_ERROR(clusterer_.configure(cluster_capacity, clusterer_.params()));
  cluster_frame_.reserve(cluster_capacity);
  return Status::ok();
}

Status Pipeline::step(const Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
                      TrackFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "pipeline", "configure() first");
  {
    ScopedStageTimer t(clock_, timings_, StageId::kCluster);
    FMCWTRACK_RETURN_IF_ERROR(clusterer_.process(plots, n, &cluster_frame_));
  }
  const BoundedVector<ClusterFeatures>& f = cluster_frame_.features;
  ScopedStageTimer t(clock_, timings_, StageId::kTracking);
  return tracker_.step(f.data(), f.size(), time_s, ego, out);
}

}  // namespace fmcwtrack
