// PerceptionChain: the one chain of stages for one radar, frame by frame, behind the C API, the
// Python Tracker and the CLI:
//
//   [Detector]  cube -> detections -> plots (x, y, A, V)           optional (use_detection)
//   [EgoMotion] ego motion, pose, compensation, eq. (12)           optional (use_ego_motion)
//   Clusterer   plots -> clusters and their features (Algorithm 1)
//   Tracker     features -> tracks (Algorithm 2), wrapped by EgoTracking when the ego stage is on
//
// Entry points, by what the caller has: process() a raw cube (needs the detector), step() one
// frame of plots, step_clusters() one frame of cluster features (tracking alone).
//
// Without the ego stage the caller's ego motion (or none: a static radar) goes straight to the
// tracker, whose filter then lives in the radar frame. With it, the ego motion is given or
// estimated from the plots, radial velocities are compensated before the clustering, the filter
// lives in the world frame (or the radar frame, EgoParams filter_frame) and the tracks carry the
// moving flags of the two-stage plot classification (ego_tracking.hpp, docs/ego.md); with no ego
// motion given or estimated it gives the tracker's static-radar result.
//
// configure() validates every stage (the Status names the first bad field) and allocates all the
// working memory; process(), step() and step_clusters() are noexcept and allocation-free, bounded
// by the capacities in the config. Detections become plots with A = the detection's SNR [dB] by
// default, as `fmcwtrack detect` writes them and `fmcwtrack track` reads them.
//
//   PerceptionChain chain;
//   ChainConfig cfg;  cfg.use_detection = true;  cfg.radar = radar;  // defaults elsewhere
//   FMCWTRACK_RETURN_IF_ERROR(chain.configure(cfg));              // allocates
//   TrackFrame out;  chain.make_frame(&out);                      // allocates, once
//   chain.process(cube, chain.cube_size(), t, nullptr, &out);     // per frame, no allocation
//
// Timing: with cfg.clock set, every frame fills timings() with the ticks of detection
// (StageId::kDetection), clustering with its features (kCluster) and tracking (kTracking, with
// the ego stage's work around the tracker). Not thread-safe: one chain per thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/dbscan.hpp"
#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/stage_timing.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/detect/detector.hpp"
#include "fmcwtrack/ego/ego_motion.hpp"
#include "fmcwtrack/ego/ego_params.hpp"
#include "fmcwtrack/ego/ego_tracking.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack {

// Which detection amplitude becomes the plot amplitude A.
enum class PlotAmplitude : std::uint8_t {
  kSnr = 0,    // Detection::snr_db (default; what the CLI writes)
  kPower = 1,  // Detection::amplitude_db (integrated power)
};

struct ChainConfig {
  // Detection stage (process()): off, the chain starts at plots.
  bool use_detection = false;
  RadarConfig radar;
  DetectorParams detect;
  DetectorCapacity detect_capacity;
  PlotAmplitude plot_amplitude = PlotAmplitude::kSnr;
  // Ego-motion stage: off, the caller's ego motion goes straight to the tracker.
  bool use_ego_motion = false;
  EgoParams ego;
  // Clustering and tracking (always on). cluster_capacity.max_plots also sizes the ego fit; with
  // the detector, plots beyond it are the clustering's overflow.
  ClusterParams cluster;
  ClusterCapacity cluster_capacity;
  TrackerParams track;
  TrackerCapacity track_capacity;
  StageClock clock;  // off by default (no tick source)
};

// What happened in the last frame, stage by stage.
struct ChainStats {
  DetectionStats detection;  // zero without the detector
  ClusterStats cluster;
  std::size_t plots = 0;  // plots given to the clustering
};

class PerceptionChain {
 public:
  PerceptionChain() = default;
  PerceptionChain(const PerceptionChain&) = delete;  // stages hold pointers into their buffers
  PerceptionChain& operator=(const PerceptionChain&) = delete;

  // Validates and allocates every enabled stage. On error the chain is unconfigured. Track ids
  // keep counting across configure() calls of the same chain.
  [[nodiscard]] Status configure(const ChainConfig& config);

  // Re-sizes the clustering for frames of up to max_plots plots (allocates; the tracks, the ego
  // state and the time base are kept). Not with the ego stage, whose fit is sized at configure().
  [[nodiscard]] Status reserve_plots(std::size_t max_plots);

  // Sizes `frame` for this chain's tracker capacity (allocates; call once after configure()).
  void make_frame(TrackFrame* frame) const;

  // One frame from the radar: `cube` of `count` complex samples in (chirp, rx, sample) order,
  // taken at `time_s` (strictly increasing), `ego` may be null. Needs the detector. Errors:
  // kNotConfigured, a wrong cube size or a null pointer (kInvalidArgument, nothing changes in the
  // tracker), or the tracker's errors (time not increasing, non-finite ego motion).
  [[nodiscard]] Status process(const cfloat* cube, std::size_t count, double time_s,
                               const EgoMotion* ego, TrackFrame* out) noexcept;

  // One frame of `n` plots. Without the ego stage plots beyond cluster_capacity.max_plots are the
  // clustering's overflow (label -1, stats.plot_overflow); with it they are ignored, and plots()
  // holds the compensated plots.
  [[nodiscard]] Status step(const Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
                            TrackFrame* out) noexcept;

  // Tracking alone: one frame of cluster features (the tracker's rules, Tracker::step).
  [[nodiscard]] Status step_clusters(const ClusterFeatures* clusters, std::size_t n, double time_s,
                                     const EgoMotion* ego, TrackFrame* out) noexcept;

  // Drops every track, the ego state and the time base (track ids keep counting).
  void reset() noexcept;

  bool configured() const noexcept { return configured_; }
  const ChainConfig& config() const noexcept { return config_; }
  std::size_t cube_size() const noexcept { return detector_.cube_size(); }
  const DetectionFrame& detections() const noexcept { return detections_; }
  // The plots the clustering saw in the last step()/process() (plots().size() of them; with the
  // ego stage, radial velocities compensated).
  const BoundedVector<Plot>& plots() const noexcept { return plots_; }
  const ClusterFrame& clusters() const noexcept { return clusters_; }
  // Ego stage: the ego motion used, fit, pose and separation stats; per plot of plots(), the
  // moving mask of eq. (12) alone and after the feedback from the tracks (docs/ego.md).
  const EgoFrame& ego_frame() const noexcept { return ego_frame_; }
  const BoundedVector<std::uint8_t>& plot_moving_doppler() const noexcept {
    return moving_doppler_;
  }
  const BoundedVector<std::uint8_t>& plot_moving() const noexcept { return moving_; }
  const ChainStats& stats() const noexcept { return stats_; }
  const StageTimings& timings() const noexcept { return timings_; }
  const Detector& detector() const noexcept { return detector_; }
  const Clusterer& clusterer() const noexcept { return clusterer_; }
  const Tracker& tracker() const noexcept { return tracker_; }

 private:
  Status cluster_and_track(const Plot* plots, std::size_t n, double time_s, const EgoMotion* ego,
                           TrackFrame* out) noexcept;
  Status ego_cluster_and_track(std::size_t n, double time_s, const EgoMotion* ego,
                               TrackFrame* out) noexcept;

  ChainConfig config_;
  bool configured_ = false;
  Detector detector_;
  DetectionFrame detections_;
  BoundedVector<Plot> plots_;
  EgoMotionStage ego_stage_;
  EgoTracking ego_tracking_;
  EgoFrame ego_frame_{};
  BoundedVector<std::uint8_t> moving_doppler_;
  BoundedVector<std::uint8_t> moving_;
  Clusterer clusterer_;
  ClusterFrame clusters_;
  Tracker tracker_;
  ChainStats stats_;
  StageTimings timings_;
};

}  // namespace fmcwtrack
