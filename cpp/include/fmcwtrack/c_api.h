/* fmcwtrack C API: the whole chain (detection -> clustering -> tracking) for ECU code in C.
 *
 * Life cycle:
 *   fmcw_config cfg;  fmcw_default_config(&cfg);       defaults of every stage
 *   fmcw_radar_from_ti_cfg(text, len, &cfg.radar);     optional: the radar from a TI .cfg
 *   fmcw_pipeline* p = NULL;  fmcw_create(&p);         allocates the handle only
 *   fmcw_configure(p, &cfg);                           validates, allocates ALL working memory
 *   per frame: fmcw_process(p, cube, n, t, ego, tracks, cap, &n_tracks, &stats);
 *                                                      no allocation, bounded by capacities
 *   fmcw_destroy(p);                                   frees everything
 *
 * Memory: the library owns the handle and the working memory behind it (allocated by
 * fmcw_create and fmcw_configure with the C++ global operator new, which the application can
 * replace, e.g. with a static arena; docs/ecu.md gives the working memory of the default
 * configuration). The caller owns every buffer passed in or out: the cube, the track array, the
 * detection array, the stats. Nothing the library returns must be freed by the caller, except the
 * handle (fmcw_destroy). Strings returned (field/message/status names) are static.
 *
 * Errors: every function that can fail returns an fmcw_status; FMCW_OK is 0. The field and
 * message of the last error of a handle are in fmcw_last_error_field/_message. No C++
 * exception ever crosses this boundary: allocation failure is FMCW_OUT_OF_MEMORY.
 *
 * Units and frames as in the C++ core: metres, seconds, radians, m/s, dB; y boresight, x right,
 * azimuth from +y toward +x, radial velocity positive when receding.
 * Not thread-safe per handle; separate handles are independent.
 */
#ifndef FMCWTRACK_C_API_H
#define FMCWTRACK_C_API_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fmcw_status {
  FMCW_OK = 0,
  FMCW_INVALID_ARGUMENT = 1,  /* a parameter or input is out of its domain (see the field) */
  FMCW_PARSE_ERROR = 2,       /* a TI .cfg text is malformed */
  FMCW_CAPACITY_EXCEEDED = 3, /* a caller buffer is smaller than the data */
  FMCW_NOT_CONFIGURED = 4,    /* fmcw_process before a successful fmcw_configure */
  FMCW_NUMERICAL_ERROR = 5,
  FMCW_IO_ERROR = 6,
  FMCW_OUT_OF_MEMORY = 7 /* fmcw_create/fmcw_configure could not allocate */
} fmcw_status;

/* One complex sample, laid out as C99 float complex and C++ std::complex<float>. */
typedef struct fmcw_complex {
  float re;
  float im;
} fmcw_complex;

/* The radar (see cpp/include/fmcwtrack/config/radar_config.hpp for the meaning and defaults). */
typedef struct fmcw_radar_config {
  double start_freq_hz;
  double slope_hz_per_s;
  double idle_time_s;
  double adc_start_time_s;
  double ramp_end_time_s;
  int32_t samples_per_chirp;
  double sample_rate_hz;
  int32_t loops_per_frame;
  int32_t num_tx;
  int32_t tx_order[4]; /* physical TX of TDM slot t, first num_tx used */
  int32_t num_rx;
  double frame_period_s;
  int32_t azimuth_sign; /* +1 or -1 */
  int32_t iq_swap;      /* 0 or 1 */
} fmcw_radar_config;

/* Sizes fixed at configure: the working memory grows with them. */
typedef struct fmcw_capacity {
  uint32_t max_peaks;      /* pooled peaks per frame given to the angle stage */
  uint32_t max_detections; /* detections (= plots) per frame */
  uint32_t max_plots;      /* plots clustered per frame */
  uint32_t max_clusters;   /* clusters per frame */
  uint32_t max_tracks;     /* live tracks */
} fmcw_capacity;

/* The tunables exposed to C (the rest keep the C++ defaults). */
typedef struct fmcw_cluster_params {
  float eps_m;                  /* DBSCAN eps [m] */
  int32_t min_pts;              /* MinPts, the point itself included */
  float amplitude_threshold_db; /* A_thres [dB] */
  float velocity_threshold_mps; /* V_thres [m/s] */
} fmcw_cluster_params;

typedef struct fmcw_track_params {
  int32_t confirm_hits;   /* M of M-of-N confirmation */
  int32_t confirm_window; /* N frames */
  float confirm_max_s;    /* a tentative track not confirmed this long after its birth goes [s] */
  float max_coast_s;      /* a confirmed (moving) track unmatched this long is deleted [s] */
} fmcw_track_params;

typedef enum fmcw_plot_amplitude {
  FMCW_PLOT_AMPLITUDE_SNR = 0,  /* plot amplitude = detection SNR [dB] (default) */
  FMCW_PLOT_AMPLITUDE_POWER = 1 /* plot amplitude = integrated power [dB] */
} fmcw_plot_amplitude;

typedef struct fmcw_config {
  fmcw_radar_config radar;
  fmcw_capacity capacity;
  fmcw_cluster_params cluster;
  fmcw_track_params track;
  int32_t plot_amplitude; /* fmcw_plot_amplitude */
} fmcw_config;

/* Radar ego motion for one frame (radar frame): NULL in fmcw_process for a static radar. */
typedef struct fmcw_ego {
  float vx_mps;
  float vy_mps;
  float yaw_rate_rad_per_s; /* counter-clockwise seen from above */
} fmcw_ego;

/* The motion state of a track (docs/track.md). */
typedef enum fmcw_motion_state {
  FMCW_MOTION_STATIC = 0, /* never seen moving */
  FMCW_MOTION_MOVING = 1, /* moving over the ground */
  FMCW_MOTION_STOPPED = 2 /* was moving, now at rest */
} fmcw_motion_state;

typedef enum fmcw_track_status {
  FMCW_TRACK_TENTATIVE = 0,
  FMCW_TRACK_CONFIRMED = 1,
  FMCW_TRACK_COASTING = 2
} fmcw_track_status;

/* One live track. state = [Px, Py, Vx, Vy, BXmax, BXmin, BYmax, BYmin] (radar frame). */
typedef struct fmcw_track {
  uint64_t id;    /* unique for the handle's life */
  int32_t status; /* fmcw_track_status */
  int32_t moving; /* 0 or 1 */
  float state[8];
  float covariance[64]; /* row-major P */
  float world_x_m;
  float world_y_m;
  float amplitude_db;
  int32_t age;
  int32_t hits;
  int32_t misses;
  int32_t cluster; /* cluster matched this frame, or -1 */
  int32_t motion;  /* fmcw_motion_state; the size is 336 bytes with no padding (memcmp-able) */
} fmcw_track;

/* One detection of the last frame (fmcw_get_detections). */
typedef struct fmcw_detection {
  float range_m;
  float azimuth_rad;
  float x_m;
  float y_m;
  float velocity_mps;
  float amplitude_db;
  float snr_db;
  int32_t range_bin;
  int32_t doppler_bin;
  int32_t angle_bin;
} fmcw_detection;

typedef struct fmcw_frame_stats {
  uint32_t cfar_hits;
  uint32_t detections;
  uint32_t nonfinite_samples;  /* NaN/Inf cube samples replaced by 0 */
  uint32_t detection_overflow; /* 1: peaks or detections exceeded a capacity */
  uint32_t clusters;
  uint32_t noise_plots;
  uint32_t cluster_overflow; /* 1: plots or clusters exceeded a capacity */
  uint32_t tracks;           /* live tracks (all of them, even beyond the caller's array) */
  uint32_t tracks_born;
  uint32_t tracks_deleted;
  uint32_t births_dropped;  /* max_tracks reached */
  uint32_t reserved;        /* 0; no padding before the 64-bit fields */
  uint64_t ticks_detection; /* only with a clock (fmcw_set_clock); else 0 */
  uint64_t ticks_cluster;
  uint64_t ticks_tracking;
} fmcw_frame_stats;

typedef struct fmcw_pipeline fmcw_pipeline; /* opaque */

/* Fills every field with the C++ defaults. */
void fmcw_default_config(fmcw_config* config);

/* Parses a TI mmWave CLI .cfg text of `length` bytes into *radar (untouched on error). */
fmcw_status fmcw_radar_from_ti_cfg(const char* text, size_t length, fmcw_radar_config* radar);

/* Allocates an unconfigured handle into *out (NULL on error). */
fmcw_status fmcw_create(fmcw_pipeline** out);

/* Validates `config` and allocates all working memory. On error the handle is unconfigured and
 * fmcw_last_error_field names the bad field (e.g. "eps_m", "samples_per_chirp"). */
fmcw_status fmcw_configure(fmcw_pipeline* pipeline, const fmcw_config* config);

/* Complex samples per frame the configured radar expects: chirps * rx * samples. */
size_t fmcw_cube_size(const fmcw_pipeline* pipeline);

/* A tick source for per-stage timing (NULL switches it off, the default). It takes effect at the
 * next fmcw_configure; fmcw_frame_stats then carries the ticks per stage. */
typedef uint64_t (*fmcw_clock_fn)(void* context);
fmcw_status fmcw_set_clock(fmcw_pipeline* pipeline, fmcw_clock_fn now, void* context);

/* One frame. `cube`: `count` samples in (chirp, rx, sample) order; `time_s` strictly increasing;
 * `ego` may be NULL. The live tracks, ordered by id, are written to the caller's `tracks`
 * array of `track_capacity` entries and their number to *num_tracks; if there are more than
 * `track_capacity`, the first track_capacity are written, *num_tracks is the full number and
 * FMCW_CAPACITY_EXCEEDED is returned (the frame itself was processed). `stats` may be NULL.
 * No allocation. */
fmcw_status fmcw_process(fmcw_pipeline* pipeline, const fmcw_complex* cube, size_t count,
                         double time_s, const fmcw_ego* ego, fmcw_track* tracks,
                         size_t track_capacity, size_t* num_tracks, fmcw_frame_stats* stats);

/* Copies the last frame's detections (strongest first) into the caller's array; returns the
 * number of detections of the frame (which may exceed `capacity`: then `capacity` are copied). */
size_t fmcw_get_detections(const fmcw_pipeline* pipeline, fmcw_detection* out, size_t capacity);

/* Drops every track (ids keep counting). */
void fmcw_reset(fmcw_pipeline* pipeline);

/* Field and message of the handle's last error ("" after success). Static strings. */
const char* fmcw_last_error_field(const fmcw_pipeline* pipeline);
const char* fmcw_last_error_message(const fmcw_pipeline* pipeline);

/* "ok", "invalid_argument", ... */
const char* fmcw_status_name(fmcw_status status);

/* Frees the handle and everything it owns; NULL is allowed. */
void fmcw_destroy(fmcw_pipeline* pipeline);

#ifdef __cplusplus
}
#endif

#endif /* FMCWTRACK_C_API_H */
