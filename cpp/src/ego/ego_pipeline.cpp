#include "fmcwtrack/ego/ego_pipeline.hpp"

namespace fmcwtrack {

void EgoPipelineFrame::configure(const EgoPipelineConfig& config) {
  clusters.reserve(config.cluster);
  tracks.configure(config.track);
  moving.reset_capacity(config.cluster.max_plots);
  moving_doppler.reset_capacity(config.cluster.max_plots);
}

Status EgoPipeline::configure(const EgoPipelineConfig& config, const EgoParams& ego,
                              const ClusterParams& cluster, const TrackerParams& track) {
  EgoMotionStage::Config sc;
  sc.max_plots = config.cluster.max_plots;
  FMCWTRACK_RETURN_IF_ERROR(stage_.configure(sc, ego.motion));
  FMCWTRACK_RETURN_IF_ERROR(clusterer_.configure(config.cluster, cluster));
  FMCWTRACK_RETURN_IF_ERROR(tracker_.configure(config.track, track));
  EgoTracking::Config tc;
  tc.max_clusters = config.cluster.max_clusters;
  tc.max_tracks = config.track.max_tracks;
  FMCWTRACK_RETURN_IF_ERROR(tracking_.configure(tc, ego.tracking));
  config_ = config;
  configured_ = true;
  return Status::ok();
}

void EgoPipeline::reset() noexcept {
  stage_.reset();
  tracker_.reset();
  tracking_.reset();
}

Status EgoPipeline::step(Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
                         EgoPipelineFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "EgoPipeline", "not configured");
  if (out == nullptr || out->moving.capacity() < config_.cluster.max_plots ||
      out->moving_doppler.capacity() < config_.cluster.max_plots)
    return Status(StatusCode::kIoError, "out", "EgoPipelineFrame not configured");
  const std::size_t m = n < config_.cluster.max_plots ? n : config_.cluster.max_plots;
  out->moving.resize_within_capacity(m);
  out->moving_doppler.resize_within_capacity(m);
  FMCWTRACK_RETURN_IF_ERROR(
      stage_.process(time_s, ego, plots, m, out->moving_doppler.data(), &out->ego));
  for (std::size_t i = 0; i < m; ++i) out->moving[i] = out->moving_doppler[i];
  FMCWTRACK_RETURN_IF_ERROR(clusterer_.process(plots, m, &out->clusters));
  const std::size_t nc = out->clusters.features.size();
  const ClusterFeatures* in = nullptr;
  const EgoMotion* tracker_ego = nullptr;
  FMCWTRACK_RETURN_IF_ERROR(
      tracking_.prepare(out->ego, out->clusters.features.data(), nc, &in, &tracker_ego));
  FMCWTRACK_RETURN_IF_ERROR(tracker_.step(in, nc, time_s, tracker_ego, &out->tracks));
  return tracking_.finish(out->ego, plots, out->clusters.labels.data(), out->moving.data(),
                          out->clusters.labels.size(), nc, &out->tracks);
}

}  // namespace fmcwtrack
