#include "fmcwtrack/chain.hpp"

namespace fmcwtrack {

namespace {

std::size_t plot_capacity(const ChainConfig& c) noexcept {
  const std::size_t d = c.use_detection ? c.detect_capacity.max_detections : 0;
  return d > c.cluster_capacity.max_plots ? d : c.cluster_capacity.max_plots;
}

}  // namespace

Status PerceptionChain::configure(const ChainConfig& config) {
  configured_ = false;
  if (config.use_detection) {
    FMCWTRACK_RETURN_IF_ERROR(
        detector_.configure(config.radar, config.detect, config.detect_capacity));
    if (config.plot_amplitude != PlotAmplitude::kSnr &&
        config.plot_amplitude != PlotAmplitude::kPower)
      return Status::invalid("plot_amplitude", "must be kSnr or kPower");
  }
  if (config.use_ego_motion) {
    EgoMotionStage::Config sc;
    sc.max_plots = config.cluster_capacity.max_plots;
    FMCWTRACK_RETURN_IF_ERROR(ego_stage_.configure(sc, config.ego.motion));
  }
  FMCWTRACK_RETURN_IF_ERROR(clusterer_.configure(config.cluster_capacity, config.cluster));
  FMCWTRACK_RETURN_IF_ERROR(tracker_.configure(config.track_capacity, config.track));
  if (config.use_ego_motion) {
    EgoTracking::Config tc;
    tc.max_clusters = config.cluster_capacity.max_clusters;
    tc.max_tracks = config.track_capacity.max_tracks;
    FMCWTRACK_RETURN_IF_ERROR(ego_tracking_.configure(tc, config.ego.tracking));
  }
  if (config.use_detection) detector_.make_frame(&detections_);
  plots_.reset_capacity(plot_capacity(config));
  moving_.reset_capacity(config.use_ego_motion ? config.cluster_capacity.max_plots : 0);
  moving_doppler_.reset_capacity(config.use_ego_motion ? config.cluster_capacity.max_plots : 0);
  clusters_.reserve(config.cluster_capacity);
  ego_frame_ = EgoFrame{};
  config_ = config;
  stats_ = ChainStats{};
  timings_.clear();
  configured_ = true;
  return Status::ok();
}

Status PerceptionChain::reserve_plots(std::size_t max_plots) {
  if (!configured_) return Status(StatusCode::kNotConfigured, "chain", "configure() first");
  if (config_.use_ego_motion)
    return Status::invalid("max_plots", "fixed at configure() with the ego-motion stage");
  ClusterCapacity capacity = config_.cluster_capacity;
  capacity.max_plots = max_plots;
  FMCWTRACK_RETURN_IF_ERROR(clusterer_.configure(capacity, config_.cluster));
  config_.cluster_capacity = capacity;
  clusters_.reserve(capacity);
  plots_.reset_capacity(plot_capacity(config_));
  return Status::ok();
}

void PerceptionChain::make_frame(TrackFrame* frame) const {
  frame->configure(config_.track_capacity);
}

void PerceptionChain::reset() noexcept {
  tracker_.reset();
  if (config_.use_ego_motion) {
    ego_stage_.reset();
    ego_tracking_.reset();
  }
}

Status PerceptionChain::process(const cfloat* cube, std::size_t count, double time_s,
                                const EgoMotion* ego, TrackFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "chain", "configure() first");
  if (!config_.use_detection)
    return Status::invalid("cube", "this chain has no detection stage (use_detection)");
  if (cube == nullptr) return Status::invalid("cube", "null pointer");
  if (out == nullptr) return Status::invalid("out", "null pointer");
  timings_.clear();
  stats_ = ChainStats{};
  {
    ScopedStageTimer t(config_.clock, &timings_, StageId::kDetection);
    FMCWTRACK_RETURN_IF_ERROR(detector_.process(cube, count, &detections_));
  }
  stats_.detection = detections_.stats;
  const std::size_t n = detections_.detections.size();  // <= max_detections <= plots_ capacity
  const bool snr = config_.plot_amplitude == PlotAmplitude::kSnr;
  plots_.resize_within_capacity(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Detection& d = detections_.detections[i];
    plots_[i] = Plot{d.x_m, d.y_m, snr ? d.snr_db : d.amplitude_db, d.velocity_mps};
  }
  if (config_.use_ego_motion) {
    const std::size_t m =
        n < config_.cluster_capacity.max_plots ? n : config_.cluster_capacity.max_plots;
    plots_.resize_within_capacity(m);
    return ego_cluster_and_track(m, time_s, ego, out);
  }
  return cluster_and_track(plots_.data(), n, time_s, ego, out);
}

Status PerceptionChain::step(const Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
                             TrackFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "chain", "configure() first");
  if (plots == nullptr && n > 0) return Status::invalid("plots", "null pointer");
  if (out == nullptr) return Status::invalid("out", "null pointer");
  timings_.clear();
  stats_ = ChainStats{};
  if (config_.use_ego_motion) {
    const std::size_t m =
        n < config_.cluster_capacity.max_plots ? n : config_.cluster_capacity.max_plots;
    plots_.resize_within_capacity(m);
    for (std::size_t i = 0; i < m; ++i) plots_[i] = plots[i];
    return ego_cluster_and_track(m, time_s, ego, out);
  }
  plots_.clear();
  return cluster_and_track(plots, n, time_s, ego, out);
}

Status PerceptionChain::step_clusters(const ClusterFeatures* clusters, std::size_t n, double time_s,
                                      const EgoMotion* ego, TrackFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "chain", "configure() first");
  ScopedStageTimer t(config_.clock, &timings_, StageId::kTracking);
  return tracker_.step(clusters, n, time_s, ego, out);
}

Status PerceptionChain::cluster_and_track(const Plot* plots, std::size_t n, double time_s,
                                          const EgoMotion* ego, TrackFrame* out) noexcept {
  stats_.plots = n;
  {
    ScopedStageTimer t(config_.clock, &timings_, StageId::kCluster);
    const Status s = clusterer_.process(plots, n, &clusters_);
    stats_.cluster = clusters_.stats;
    FMCWTRACK_RETURN_IF_ERROR(s);
  }
  const BoundedVector<ClusterFeatures>& f = clusters_.features;
  ScopedStageTimer t(config_.clock, &timings_, StageId::kTracking);
  return tracker_.step(f.data(), f.size(), time_s, ego, out);
}

// The ego stage around the clustering and the tracker, on plots_[0..n), n <= max_plots.
Status PerceptionChain::ego_cluster_and_track(std::size_t n, double time_s, const EgoMotion* ego,
                                              TrackFrame* out) noexcept {
  stats_.plots = n;
  moving_.resize_within_capacity(n);
  moving_doppler_.resize_within_capacity(n);
  FMCWTRACK_RETURN_IF_ERROR(
      ego_stage_.process(time_s, ego, plots_.data(), n, moving_doppler_.data(), &ego_frame_));
  for (std::size_t i = 0; i < n; ++i) moving_[i] = moving_doppler_[i];
  {
    ScopedStageTimer t(config_.clock, &timings_, StageId::kCluster);
    const Status s = clusterer_.process(plots_.data(), n, &clusters_);
    stats_.cluster = clusters_.stats;
    FMCWTRACK_RETURN_IF_ERROR(s);
  }
  ScopedStageTimer t(config_.clock, &timings_, StageId::kTracking);
  const std::size_t nc = clusters_.features.size();
  const ClusterFeatures* in = nullptr;
  const EgoMotion* tracker_ego = nullptr;
  FMCWTRACK_RETURN_IF_ERROR(
      ego_tracking_.prepare(ego_frame_, clusters_.features.data(), nc, &in, &tracker_ego));
  FMCWTRACK_RETURN_IF_ERROR(tracker_.step(in, nc, time_s, tracker_ego, out));
  return ego_tracking_.finish(ego_frame_, plots_.data(), clusters_.labels.data(), moving_.data(),
                              clusters_.labels.size(), nc, out);
}

}  // namespace fmcwtrack
