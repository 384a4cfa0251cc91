// RadarPipeline: the whole chain for one radar, raw cube in, tracks out:
//   cube -> Detector (range-Doppler, CFAR, pooling, angle) -> plots -> Pipeline (Clusterer +
//   Tracker), with the radar's ego motion optional per frame.
//
// configure() validates every stage (the Status names the first bad field) and allocates all the
// working memory; process() is noexcept and allocation-free, bounded by the capacities in the
// config. Detections become plots (x, y, A, V) with A = the detection's SNR [dB] by default, as
// `fmcwtrack detect` writes them and `fmcwtrack track` reads them, so the C++ chain and the CLI
// chain agree. Destruction frees everything (the C API's destroy()).
//
//   RadarPipeline chain;
//   RadarPipelineConfig cfg;  cfg.radar = radar;            // defaults elsewhere
//   FMCWTRACK_RETURN_IF_ERROR(chain.configure(cfg));        // allocates
//   TrackFrame out;  chain.make_frame(&out);                // allocates, once
//   chain.process(cube, chain.cube_size(), t, nullptr, &out);  // per frame, no allocation
//
// Timing: with cfg.clock set, every process() fills timings() with the ticks of detection
// (StageId::kDetection), clustering with its features (kCluster) and tracking (kTracking).
// Not thread-safe: one chain per thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/dbscan.hpp"
#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/stage_timing.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/detect/detector.hpp"
#include "fmcwtrack/pipeline.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack {

// Which detection amplitude becomes the plot amplitude A.
enum class PlotAmplitude : std::uint8_t {
  kSnr = 0,    // Detection::snr_db (default; what the CLI writes)
  kPower = 1,  // Detection::amplitude_db (integrated power)
};

struct RadarPipelineConfig {
  RadarConfig radar;
  DetectorParams detect;
  DetectorCapacity detect_capacity;
  ClusterParams cluster;
  ClusterCapacity cluster_capacity;
  TrackerParams track;
  TrackerCapacity track_capacity;
  PlotAmplitude plot_amplitude = PlotAmplitude::kSnr;
  StageClock clock;  // off by default (no tick source)
};

// What happened in the last frame, stage by stage.
struct RadarFrameStats {
  DetectionStats detection;
  ClusterStats cluster;
  std::size_t plots = 0;  // plots given to the clustering (= detections)
};

class RadarPipeline {
 public:
  RadarPipeline() = default;
  RadarPipeline(const RadarPipeline&) = delete;  // holds pointers into itself
  RadarPipeline& operator=(const RadarPipeline&) = delete;

  // Validates and allocates every stage. On error the chain is unconfigured.
  [[nodiscard]] Status configure(const RadarPipelineConfig& config);

  // Sizes `frame` for this chain's tracker capacity (allocates; call once after configure()).
  void make_frame(TrackFrame* frame) const;

  // One frame: `cube` of `count` complex samples in (chirp, rx, sample) order, taken at `time_s`
  // (strictly increasing), `ego` may be null (static radar). Errors: kNotConfigured, a wrong
  // cube size or a null pointer (kInvalidArgument, nothing changes in the tracker), or the
  // tracker's errors (time not increasing, non-finite ego motion; see Tracker::step).
  [[nodiscard]] Status process(const cfloat* cube, std::size_t count, double time_s,
                               const EgoMotion* ego, TrackFrame* out) noexcept;

  // Drops every track and the time base (track ids keep counting).
  void reset() noexcept { pipeline_.tracker().reset(); }

  bool configured() const noexcept { return configured_; }
  std::size_t cube_size() const noexcept { return detector_.cube_size(); }
  const RadarPipelineConfig& config() const noexcept { return config_; }
  const DetectionFrame& detections() const noexcept { return detections_; }
  const Plot* plots() const noexcept { return plots_.data(); }
  const ClusterFrame& clusters() const noexcept { return pipeline_.clusters(); }
  const RadarFrameStats& stats() const noexcept { return stats_; }
  const StageTimings& timings() const noexcept { return timings_; }
  const Detector& detector() const noexcept { return detector_; }
  const Pipeline& pipeline() const noexcept { return pipeline_; }

 private:
  RadarPipelineConfig config_;
  Detector detector_;
  DetectionFrame detections_;
  std::vector<Plot> plots_;  // capacity detect_capacity.max_detections
  Pipeline pipeline_;
  RadarFrameStats stats_;
  StageTimings timings_;
  bool configured_ = false;
};

}  // namespace fmcwtrack
