// The C API (c_api.h) over PerceptionChain (detection on, ego-motion stage off). Every entry point
// is noexcept: a C++ exception can only come from allocation in fmcw_create/fmcw_configure, and is
// turned into FMCW_OUT_OF_MEMORY there when exceptions are enabled (with -fno-exceptions an
// allocation failure ends in the application's std::__throw_bad_alloc / abort, as everywhere in
// the core).
#include "fmcwtrack/c_api.h"

#include <cstddef>
#include <new>

#include "fmcwtrack/chain.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"

struct fmcw_pipeline {
  fmcwtrack::PerceptionChain chain;
  fmcwtrack::TrackFrame frame;
  fmcwtrack::Status last;
  fmcw_clock_fn clock_fn = nullptr;
  void* clock_context = nullptr;
  bool configured = false;
};

namespace {

using fmcwtrack::Status;
using fmcwtrack::StatusCode;

static_assert(sizeof(fmcw_complex) == sizeof(fmcwtrack::cfloat), "fmcw_complex layout");
static_assert(offsetof(fmcw_complex, im) == sizeof(float), "fmcw_complex layout");
static_assert(sizeof(fmcw_track) == 336, "fmcw_track has no padding");
static_assert(sizeof(fmcw_frame_stats) == 72, "fmcw_frame_stats has no padding");
static_assert(sizeof(fmcw_track::state) == sizeof(fmcwtrack::TrackRecord::state), "state size");
static_assert(sizeof(fmcw_track::covariance) == sizeof(fmcwtrack::TrackRecord::covariance),
              "covariance size");

fmcw_status to_c(StatusCode code) noexcept {
  switch (code) {
    case StatusCode::kOk:
      return FMCW_OK;
    case StatusCode::kInvalidArgument:
      return FMCW_INVALID_ARGUMENT;
    case StatusCode::kParseError:
      return FMCW_PARSE_ERROR;
    case StatusCode::kCapacityExceeded:
      return FMCW_CAPACITY_EXCEEDED;
    case StatusCode::kNotConfigured:
      return FMCW_NOT_CONFIGURED;
    case StatusCode::kNumericalError:
      return FMCW_NUMERICAL_ERROR;
    case StatusCode::kIoError:
      return FMCW_IO_ERROR;
  }
  return FMCW_INVALID_ARGUMENT;
}

fmcw_status record(fmcw_pipeline* p, const Status& s) noexcept {
  p->last = s;
  return to_c(s.code());
}

// The C clock adapter: StageClock passes its context, which is the handle.
std::uint64_t call_clock(void* context) noexcept {
  const auto* p = static_cast<const fmcw_pipeline*>(context);
  return p->clock_fn != nullptr ? p->clock_fn(p->clock_context) : 0;
}

void radar_to_c(const fmcwtrack::RadarConfig& r, fmcw_radar_config* c) noexcept {
  c->start_freq_hz = r.start_freq_hz;
  c->slope_hz_per_s = r.slope_hz_per_s;
  c->idle_time_s = r.idle_time_s;
  c->adc_start_time_s = r.adc_start_time_s;
  c->ramp_end_time_s = r.ramp_end_time_s;
  c->samples_per_chirp = r.samples_per_chirp;
  c->sample_rate_hz = r.sample_rate_hz;
  c->loops_per_frame = r.loops_per_frame;
  c->num_tx = r.num_tx;
  for (int t = 0; t < fmcwtrack::kMaxTx; ++t)
    c->tx_order[t] = r.tx_order[static_cast<std::size_t>(t)];
  c->num_rx = r.num_rx;
  c->frame_period_s = r.frame_period_s;
  c->azimuth_sign = r.azimuth_sign;
  c->iq_swap = r.iq_swap ? 1 : 0;
}

fmcwtrack::RadarConfig radar_from_c(const fmcw_radar_config& c) noexcept {
  fmcwtrack::RadarConfig r;
  r.start_freq_hz = c.start_freq_hz;
  r.slope_hz_per_s = c.slope_hz_per_s;
  r.idle_time_s = c.idle_time_s;
  r.adc_start_time_s = c.adc_start_time_s;
  r.ramp_end_time_s = c.ramp_end_time_s;
  r.samples_per_chirp = c.samples_per_chirp;
  r.sample_rate_hz = c.sample_rate_hz;
  r.loops_per_frame = c.loops_per_frame;
  r.num_tx = c.num_tx;
  for (int t = 0; t < fmcwtrack::kMaxTx; ++t)
    r.tx_order[static_cast<std::size_t>(t)] = c.tx_order[t];
  r.num_rx = c.num_rx;
  r.frame_period_s = c.frame_period_s;
  r.azimuth_sign = c.azimuth_sign;
  r.iq_swap = c.iq_swap != 0;
  return r;
}

std::uint32_t u32(std::size_t v) noexcept {
  return v > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(v);
}

// C config -> C++ config (capacities and the exposed tunables over the C++ defaults).
Status to_cpp(const fmcw_config& c, fmcwtrack::ChainConfig* out) noexcept {
  fmcwtrack::ChainConfig cfg;
  cfg.use_detection = true;
  cfg.radar = radar_from_c(c.radar);
  if (c.radar.iq_swap != 0 && c.radar.iq_swap != 1) return Status::invalid("iq_swap", "0 or 1");
  const fmcw_capacity& k = c.capacity;
  if (k.max_peaks == 0) return Status::invalid("max_peaks", "must be >= 1");
  if (k.max_detections == 0) return Status::invalid("max_detections", "must be >= 1");
  if (k.max_plots == 0) return Status::invalid("max_plots", "must be >= 1");
  if (k.max_clusters == 0) return Status::invalid("max_clusters", "must be >= 1");
  if (k.max_tracks == 0) return Status::invalid("max_tracks", "must be >= 1");
  cfg.detect_capacity.max_peaks = k.max_peaks;
  cfg.detect_capacity.max_detections = k.max_detections;
  cfg.cluster_capacity.max_plots = k.max_plots;
  cfg.cluster_capacity.max_clusters = k.max_clusters;
  cfg.track_capacity.max_clusters = k.max_clusters;
  cfg.track_capacity.max_tracks = k.max_tracks;
  cfg.cluster.eps_m = c.cluster.eps_m;
  cfg.cluster.min_pts = c.cluster.min_pts;
  cfg.cluster.amplitude_threshold_db = c.cluster.amplitude_threshold_db;
  cfg.cluster.velocity_threshold_mps = c.cluster.velocity_threshold_mps;
  cfg.track.management.confirm_hits = c.track.confirm_hits;
  cfg.track.management.confirm_window = c.track.confirm_window;
  cfg.track.management.confirm_max_s = c.track.confirm_max_s;
  cfg.track.management.max_coast_s = c.track.max_coast_s;
  if (c.plot_amplitude != FMCW_PLOT_AMPLITUDE_SNR && c.plot_amplitude != FMCW_PLOT_AMPLITUDE_POWER)
    return Status::invalid("plot_amplitude", "must be FMCW_PLOT_AMPLITUDE_SNR or _POWER");
  cfg.plot_amplitude = c.plot_amplitude == FMCW_PLOT_AMPLITUDE_SNR
                           ? fmcwtrack::PlotAmplitude::kSnr
                           : fmcwtrack::PlotAmplitude::kPower;
  *out = cfg;
  return Status::ok();
}

fmcw_status configure_impl(fmcw_pipeline* p, const fmcw_config* config) {
  p->configured = false;
  fmcwtrack::ChainConfig cfg;
  const Status conv = to_cpp(*config, &cfg);
  if (!conv.is_ok()) return record(p, conv);
  if (p->clock_fn != nullptr) cfg.clock = fmcwtrack::StageClock{&call_clock, p};
  const Status s = p->chain.configure(cfg);
  if (!s.is_ok()) return record(p, s);
  p->chain.make_frame(&p->frame);
  p->configured = true;
  return record(p, Status::ok());
}

}  // namespace

extern "C" {

void fmcw_default_config(fmcw_config* config) {
  if (config == nullptr) return;
  const fmcwtrack::ChainConfig d;
  fmcw_config c{};
  radar_to_c(d.radar, &c.radar);
  c.capacity.max_peaks = u32(d.detect_capacity.max_peaks);
  c.capacity.max_detections = u32(d.detect_capacity.max_detections);
  c.capacity.max_plots = u32(d.cluster_capacity.max_plots);
  c.capacity.max_clusters = u32(d.cluster_capacity.max_clusters);
  c.capacity.max_tracks = u32(d.track_capacity.max_tracks);
  c.cluster.eps_m = d.cluster.eps_m;
  c.cluster.min_pts = d.cluster.min_pts;
  c.cluster.amplitude_threshold_db = d.cluster.amplitude_threshold_db;
  c.cluster.velocity_threshold_mps = d.cluster.velocity_threshold_mps;
  c.track.confirm_hits = d.track.management.confirm_hits;
  c.track.confirm_window = d.track.management.confirm_window;
  c.track.confirm_max_s = d.track.management.confirm_max_s;
  c.track.max_coast_s = d.track.management.max_coast_s;
  c.plot_amplitude = FMCW_PLOT_AMPLITUDE_SNR;
  *config = c;
}

fmcw_status fmcw_radar_from_ti_cfg(const char* text, size_t length, fmcw_radar_config* radar) {
  if (text == nullptr || radar == nullptr) return FMCW_INVALID_ARGUMENT;
  fmcwtrack::RadarConfig r;
  const Status s = fmcwtrack::parse_ti_cfg(text, length, &r);
  if (!s.is_ok()) return to_c(s.code());
  radar_to_c(r, radar);
  return FMCW_OK;
}

fmcw_status fmcw_create(fmcw_pipeline** out) {
  if (out == nullptr) return FMCW_INVALID_ARGUMENT;
  *out = new (std::nothrow) fmcw_pipeline();
  return *out != nullptr ? FMCW_OK : FMCW_OUT_OF_MEMORY;
}

fmcw_status fmcw_configure(fmcw_pipeline* pipeline, const fmcw_config* config) {
  if (pipeline == nullptr) return FMCW_INVALID_ARGUMENT;
  if (config == nullptr) return record(pipeline, Status::invalid("config", "null pointer"));
#if defined(__cpp_exceptions)
  try {
    return configure_impl(pipeline, config);
  } catch (...) {  // std::bad_alloc, std::length_error: nothing else can be thrown
    pipeline->configured = false;
    pipeline->last = Status(StatusCode::kCapacityExceeded, "config", "out of memory");
    return FMCW_OUT_OF_MEMORY;
  }
#else
  return configure_impl(pipeline, config);
#endif
}

size_t fmcw_cube_size(const fmcw_pipeline* pipeline) {
  return pipeline != nullptr && pipeline->configured ? pipeline->chain.cube_size() : 0;
}

fmcw_status fmcw_set_clock(fmcw_pipeline* pipeline, fmcw_clock_fn now, void* context) {
  if (pipeline == nullptr) return FMCW_INVALID_ARGUMENT;
  pipeline->clock_fn = now;
  pipeline->clock_context = context;
  return FMCW_OK;
}

fmcw_status fmcw_process(fmcw_pipeline* pipeline, const fmcw_complex* cube, size_t count,
                         double time_s, const fmcw_ego* ego, fmcw_track* tracks,
                         size_t track_capacity, size_t* num_tracks, fmcw_frame_stats* stats) {
  if (pipeline == nullptr) return FMCW_INVALID_ARGUMENT;
  fmcw_pipeline* p = pipeline;
  if (num_tracks != nullptr) *num_tracks = 0;
  if (!p->configured)
    return record(p, Status(StatusCode::kNotConfigured, "pipeline", "fmcw_configure() first"));
  if (cube == nullptr) return record(p, Status::invalid("cube", "null pointer"));
  if (num_tracks == nullptr) return record(p, Status::invalid("num_tracks", "null pointer"));
  if (tracks == nullptr && track_capacity > 0)
    return record(p, Status::invalid("tracks", "null pointer with a non-zero capacity"));
  fmcwtrack::EgoMotion em;
  if (ego != nullptr) em = fmcwtrack::EgoMotion{ego->vx_mps, ego->vy_mps, ego->yaw_rate_rad_per_s};
  const auto* samples = reinterpret_cast<const fmcwtrack::cfloat*>(cube);
  Status s = p->chain.process(samples, count, time_s, ego != nullptr ? &em : nullptr, &p->frame);
  if (stats != nullptr) {
    const fmcwtrack::ChainStats& st = p->chain.stats();
    const fmcwtrack::TrackerStats& ts = p->frame.stats;
    const fmcwtrack::StageTimings& tm = p->chain.timings();
    fmcw_frame_stats o{};
    o.cfar_hits = st.detection.cfar_hits;
    o.detections = st.detection.detections;
    o.nonfinite_samples = st.detection.nonfinite_samples;
    o.detection_overflow = st.detection.overflow ? 1u : 0u;
    o.clusters = u32(st.cluster.clusters);
    o.noise_plots = u32(st.cluster.noise_plots);
    o.cluster_overflow = st.cluster.plot_overflow || st.cluster.cluster_overflow ? 1u : 0u;
    o.tracks = s.is_ok() ? u32(p->frame.tracks.size()) : 0u;
    o.tracks_born = s.is_ok() ? u32(ts.born) : 0u;
    o.tracks_deleted = s.is_ok() ? u32(ts.deleted) : 0u;
    o.births_dropped = s.is_ok() ? u32(ts.births_dropped) : 0u;
    o.ticks_detection = tm.ticks_of(fmcwtrack::StageId::kDetection);
    o.ticks_cluster = tm.ticks_of(fmcwtrack::StageId::kCluster);
    o.ticks_tracking = tm.ticks_of(fmcwtrack::StageId::kTracking);
    *stats = o;
  }
  if (!s.is_ok()) return record(p, s);
  const fmcwtrack::BoundedVector<fmcwtrack::TrackRecord>& live = p->frame.tracks;
  const std::size_t n = live.size();
  const std::size_t written = n < track_capacity ? n : track_capacity;
  for (std::size_t i = 0; i < written; ++i) {
    const fmcwtrack::TrackRecord& r = live[i];
    fmcw_track& t = tracks[i];
    t.id = r.id;
    t.status = static_cast<std::int32_t>(r.status);
    t.moving = r.moving ? 1 : 0;
    for (std::size_t j = 0; j < 8; ++j) t.state[j] = r.state[j];
    for (std::size_t j = 0; j < 64; ++j) t.covariance[j] = r.covariance[j];
    t.world_x_m = r.world_x_m;
    t.world_y_m = r.world_y_m;
    t.amplitude_db = r.amplitude_db;
    t.age = r.age;
    t.hits = r.hits;
    t.misses = r.misses;
    t.cluster = r.cluster;
    t.motion = static_cast<std::int32_t>(r.motion);
  }
  *num_tracks = n;
  if (written < n)
    return record(p, Status(StatusCode::kCapacityExceeded, "tracks",
                            "more live tracks than track_capacity (the first ones written)"));
  return record(p, Status::ok());
}

size_t fmcw_get_detections(const fmcw_pipeline* pipeline, fmcw_detection* out, size_t capacity) {
  if (pipeline == nullptr || !pipeline->configured) return 0;
  const auto& dets = pipeline->chain.detections().detections;
  const std::size_t n = dets.size();
  if (out == nullptr) return n;
  for (std::size_t i = 0; i < n && i < capacity; ++i) {
    const fmcwtrack::Detection& d = dets[i];
    out[i] =
        fmcw_detection{d.range_m,      d.azimuth_rad, d.x_m,       d.y_m,         d.velocity_mps,
                       d.amplitude_db, d.snr_db,      d.range_bin, d.doppler_bin, d.angle_bin};
  }
  return n;
}

void fmcw_reset(fmcw_pipeline* pipeline) {
  if (pipeline != nullptr) pipeline->chain.reset();
}

const char* fmcw_last_error_field(const fmcw_pipeline* pipeline) {
  return pipeline != nullptr ? pipeline->last.field() : "pipeline";
}

const char* fmcw_last_error_message(const fmcw_pipeline* pipeline) {
  return pipeline != nullptr ? pipeline->last.message() : "null handle";
}

const char* fmcw_status_name(fmcw_status status) {
  switch (status) {
    case FMCW_OK:
      return "ok";
    case FMCW_INVALID_ARGUMENT:
      return "invalid_argument";
    case FMCW_PARSE_ERROR:
      return "parse_error";
    case FMCW_CAPACITY_EXCEEDED:
      return "capacity_exceeded";
    case FMCW_NOT_CONFIGURED:
      return "not_configured";
    case FMCW_NUMERICAL_ERROR:
      return "numerical_error";
    case FMCW_IO_ERROR:
      return "io_error";
    case FMCW_OUT_OF_MEMORY:
      return "out_of_memory";
  }
  return "unknown";
}

void fmcw_destroy(fmcw_pipeline* pipeline) { delete pipeline; }

}  // extern "C"
