#include "fmcwtrack/radar_pipeline.hpp"

namespace fmcwtrack {

Status RadarPipeline::configure(const RadarPipelineConfig& config) {
  configured_ = false;
  FMCWTRACK_RETURN_IF_ERROR(
      detector_.configure(config.radar, config.detect, config.detect_capacity));
  FMCWTRACK_RETURN_IF_ERROR(pipeline_.configure(config.cluster_capacity, config.cluster,
                                                config.track_capacity, config.track));
  if (config.plot_amplitude != PlotAmplitude::kSnr &&
      config.plot_amplitude != PlotAmplitude::kPower)
    return Status::invalid("plot_amplitude", "must be kSnr or kPower");
  detector_.make_frame(&detections_);
  plots_.assign(config.detect_capacity.max_detections, Plot{});
  config_ = config;
  stats_ = RadarFrameStats{};
  timings_.clear();
  pipeline_.set_timing(config_.clock, &timings_);
  configured_ = true;
  return Status::ok();
}

void RadarPipeline::make_frame(TrackFrame* frame) const {
  frame->configure(config_.track_capacity);
}

Status RadarPipeline::process(const cfloat* cube, std::size_t count, double time_s,
                              const EgoMotion* ego, TrackFrame* out) noexcept {
  if (!configured_)
    return Status(StatusCode::kNotConfigured, "radar_pipeline", "configure() first");
  if (cube == nullptr) return Status::invalid("cube", "null pointer");
  if (out == nullptr) return Status::invalid("out", "null pointer");
  timings_.clear();
  stats_ = RadarFrameStats{};
  {
    ScopedStageTimer t(config_.clock, &timings_, StageId::kDetection);
    FMCWTRACK_RETURN_IF_ERROR(detector_.process(cube, count, &detections_));
  }
  stats_.detection = detections_.stats;
  const std::size_t n = detections_.detections.size();  // <= max_detections = plots_.size()
  const bool snr = config_.plot_amplitude == PlotAmplitude::kSnr;
  for (std::size_t i = 0; i < n; ++i) {
    const Detection& d = detections_.detections[i];
    plots_[i] = Plot{d.x_m, d.y_m, snr ? d.snr_db : d.amplitude_db, d.velocity_mps};
  }
  stats_.plots = n;
  const Status status = pipeline_.step(plots_.data(), n, time_s, ego, out);
  stats_.cluster = pipeline_.clusters().stats;
  return status;
}

}  // namespace fmcwtrack
