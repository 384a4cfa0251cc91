/* The fmcwtrack C API from C: a synthetic moving target through the whole chain (detection,
 * clustering, tracking), checked against its known position, range and velocity; determinism of
 * two handles; the error contract (status codes and field names). Exit status 0 = pass. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmcwtrack/c_api.h"

static int g_failures = 0;

#define CHECK(cond)                                                            \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      ++g_failures;                                                            \
    }                                                                          \
  } while (0)

#define PI 3.14159265358979323846
#define C_LIGHT 299792458.0
#define FRAME_S 0.05

typedef struct target {
  double range_m, velocity_mps, azimuth_rad, amplitude;
} target;

/* The reference signal model (fmcwtrack.sim.adc.synthesize_cube), no noise. */
static void synthesize(const fmcw_radar_config* r, const target* t, int nt, fmcw_complex* cube) {
  const int ns = r->samples_per_chirp, nrx = r->num_rx, ntx = r->num_tx;
  const int nm = ntx * r->loops_per_frame;
  const double tc = r->idle_time_s + r->ramp_end_time_s;
  const double sign = r->azimuth_sign < 0 ? -1.0 : 1.0;
  int m, n, s, k;
  memset(cube, 0, sizeof(fmcw_complex) * (size_t)nm * (size_t)nrx * (size_t)ns);
  for (k = 0; k < nt; ++k) {
    const double beat = r->slope_hz_per_s * 2.0 * t[k].range_m / C_LIGHT / r->sample_rate_hz;
    for (m = 0; m < nm; ++m) {
      const int slot = m % ntx;
      const double slow =
          4.0 * PI * r->start_freq_hz / C_LIGHT * (t[k].range_m + t[k].velocity_mps * m * tc);
      for (n = 0; n < nrx; ++n) {
        const double spatial = PI * sign * sin(t[k].azimuth_rad) * (slot * nrx + n);
        fmcw_complex* row = cube + ((size_t)m * (size_t)nrx + (size_t)n) * (size_t)ns;
        for (s = 0; s < ns; ++s) {
          const double ph = slow + spatial + 2.0 * PI * beat * s;
          row[s].re += (float)(t[k].amplitude * cos(ph));
          row[s].im += (float)(t[k].amplitude * sin(ph));
        }
      }
    }
  }
}

/* A small radar: 128 samples (0.24 m bins), 2 TX x 32 loops, 4 RX. */
static void small_config(fmcw_config* cfg) {
  fmcw_default_config(cfg);
  cfg->radar.samples_per_chirp = 128;
  cfg->radar.loops_per_frame = 32;
  cfg->capacity.max_detections = 64;
  cfg->capacity.max_plots = 64;
  cfg->capacity.max_clusters = 16;
  cfg->capacity.max_tracks = 16;
  cfg->cluster.min_pts = 1; /* one or two plots per object at this resolution */
  cfg->cluster.eps_m = 1.5f;
}

/* One target at frame f: 12 m at 0.2 rad, receding at 1.5 m/s. */
static target target_at(int f) {
  target t;
  t.range_m = 12.0 + 1.5 * f * FRAME_S;
  t.velocity_mps = 1.5;
  t.azimuth_rad = 0.2;
  t.amplitude = 1.0;
  return t;
}

static uint64_t g_ticks = 0;
static uint64_t fake_clock(void* context) {
  (void)context;
  g_ticks += 7;
  return g_ticks;
}

static void test_tracks_a_moving_target(void) {
  fmcw_config cfg;
  fmcw_pipeline *p = NULL, *q = NULL;
  fmcw_complex* cube;
  fmcw_track tracks[16], tracks_q[16];
  fmcw_detection dets[64];
  fmcw_frame_stats st;
  size_t n = 0, nq = 0, count, nd, i;
  int f, confirmed = 0;
  target t;
  small_config(&cfg);
  CHECK(fmcw_create(&p) == FMCW_OK && p != NULL);
  CHECK(fmcw_create(&q) == FMCW_OK && q != NULL);
  CHECK(fmcw_set_clock(p, fake_clock, NULL) == FMCW_OK);
  CHECK(fmcw_configure(p, &cfg) == FMCW_OK);
  CHECK(fmcw_configure(q, &cfg) == FMCW_OK);
  count = fmcw_cube_size(p);
  CHECK(count == 128u * 64u * 4u);
  cube = (fmcw_complex*)malloc(sizeof(fmcw_complex) * count);
  CHECK(cube != NULL);
  if (cube == NULL) return;
  for (f = 0; f < 20; ++f) {
    fmcw_status s;
    t = target_at(f);
    synthesize(&cfg.radar, &t, 1, cube);
    s = fmcw_process(p, cube, count, f * FRAME_S, NULL, tracks, 16, &n, &st);
    if (s != FMCW_OK)
      fprintf(stderr, "frame %d: %s %s: %s\n", f, fmcw_status_name(s), fmcw_last_error_field(p),
              fmcw_last_error_message(p));
    CHECK(s == FMCW_OK);
    CHECK(fmcw_process(q, cube, count, f * FRAME_S, NULL, tracks_q, 16, &nq, NULL) == FMCW_OK);
    /* Two handles, same input: bit-identical tracks. */
    CHECK(n == nq && memcmp(tracks, tracks_q, n * sizeof(fmcw_track)) == 0);
    CHECK(st.tracks == n);
    CHECK(st.ticks_detection == 7u && st.ticks_cluster == 7u && st.ticks_tracking == 7u);
  }
  /* The last frame's detections: the target's range (0.24 m bins), velocity, azimuth. */
  nd = fmcw_get_detections(p, dets, 64);
  CHECK(nd >= 1 && nd == st.detections);
  CHECK(fabs(dets[0].range_m - t.range_m) < 0.25);
  CHECK(fabs(dets[0].velocity_mps - t.velocity_mps) < 0.3);
  CHECK(fabs(dets[0].azimuth_rad - t.azimuth_rad) < 0.05);
  CHECK(fabs(dets[0].x_m - t.range_m * sin(t.azimuth_rad)) < 0.5);
  /* One confirmed track on the target, moving away at about 1.5 m/s. */
  for (i = 0; i < n; ++i) {
    const double tx = t.range_m * sin(t.azimuth_rad), ty = t.range_m * cos(t.azimuth_rad);
    if (tracks[i].status != FMCW_TRACK_CONFIRMED) continue;
    if (hypot(tracks[i].state[0] - tx, tracks[i].state[1] - ty) < 1.0) {
      const double speed = hypot(tracks[i].state[2], tracks[i].state[3]);
      ++confirmed;
      CHECK(fabs(speed - 1.5) < 0.5);
      /* The moving flag is on; the motion state needs 2 m of travel (motion_start_travel_m),
       * and the target has gone 1.4 m since the track's birth: still static. */
      CHECK(tracks[i].moving == 1 && tracks[i].motion == FMCW_MOTION_STATIC);
      CHECK(tracks[i].id >= 1);
      CHECK(tracks[i].covariance[0] > 0.0f);
    }
  }
  CHECK(confirmed == 1);
  /* Too small a caller array: the first ones are written, the full count is reported. */
  t = target_at(20);
  synthesize(&cfg.radar, &t, 1, cube);
  if (n >= 1) {
    size_t n2 = 0;
    CHECK(fmcw_process(p, cube, count, 20 * FRAME_S, NULL, tracks, 0, &n2, NULL) ==
          (n > 0 ? FMCW_CAPACITY_EXCEEDED : FMCW_OK));
    CHECK(n2 >= 1);
    CHECK(strcmp(fmcw_last_error_field(p), "tracks") == 0);
  }
  free(cube);
  fmcw_destroy(p);
  fmcw_destroy(q);
}

static void test_errors(void) {
  fmcw_config cfg;
  fmcw_pipeline* p = NULL;
  fmcw_complex sample = {0.0f, 0.0f};
  fmcw_track tr[1];
  size_t n = 99;
  fmcw_radar_config radar;
  const char* text =
      "sensorStop\nchannelCfg 15 3 0\nadcCfg 2 1\nadcbufCfg -1 0 1 1 1\n"
      "profileCfg 0 77 7 6 30 0 0 30 1 128 6250 0 0 30\n"
      "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\nframeCfg 0 1 32 0 50 1 0\n";
  small_config(&cfg);
  CHECK(fmcw_create(NULL) == FMCW_INVALID_ARGUMENT);
  CHECK(fmcw_create(&p) == FMCW_OK);
  CHECK(fmcw_process(p, &sample, 1, 0.0, NULL, tr, 1, &n, NULL) == FMCW_NOT_CONFIGURED);
  CHECK(n == 0);
  CHECK(fmcw_cube_size(p) == 0);
  cfg.cluster.eps_m = -1.0f;
  CHECK(fmcw_configure(p, &cfg) == FMCW_INVALID_ARGUMENT);
  CHECK(strcmp(fmcw_last_error_field(p), "eps_m") == 0);
  small_config(&cfg);
  cfg.radar.num_rx = 9;
  CHECK(fmcw_configure(p, &cfg) == FMCW_INVALID_ARGUMENT);
  CHECK(strcmp(fmcw_last_error_field(p), "num_rx") == 0);
  small_config(&cfg);
  cfg.capacity.max_tracks = 0;
  CHECK(fmcw_configure(p, &cfg) == FMCW_INVALID_ARGUMENT);
  CHECK(strcmp(fmcw_last_error_field(p), "max_tracks") == 0);
  small_config(&cfg);
  cfg.plot_amplitude = 7;
  CHECK(fmcw_configure(p, &cfg) == FMCW_INVALID_ARGUMENT);
  CHECK(strcmp(fmcw_last_error_field(p), "plot_amplitude") == 0);
  CHECK(fmcw_configure(p, NULL) == FMCW_INVALID_ARGUMENT);
  small_config(&cfg);
  CHECK(fmcw_configure(p, &cfg) == FMCW_OK);
  CHECK(strcmp(fmcw_last_error_field(p), "") == 0);
  /* A cube of the wrong size. */
  CHECK(fmcw_process(p, &sample, 1, 0.0, NULL, tr, 1, &n, NULL) == FMCW_INVALID_ARGUMENT);
  CHECK(fmcw_process(p, NULL, 1, 0.0, NULL, tr, 1, &n, NULL) == FMCW_INVALID_ARGUMENT);
  CHECK(strcmp(fmcw_last_error_field(p), "cube") == 0);
  CHECK(fmcw_process(p, &sample, 1, 0.0, NULL, NULL, 1, &n, NULL) == FMCW_INVALID_ARGUMENT);
  CHECK(fmcw_process(NULL, &sample, 1, 0.0, NULL, tr, 1, &n, NULL) == FMCW_INVALID_ARGUMENT);
  /* The radar from a TI .cfg, and a malformed one. */
  CHECK(fmcw_radar_from_ti_cfg(text, strlen(text), &radar) == FMCW_OK);
  CHECK(radar.samples_per_chirp == 128 && radar.loops_per_frame == 32 && radar.num_tx == 2);
  CHECK(radar.num_rx == 4);
  CHECK(fmcw_radar_from_ti_cfg("profileCfg x\n", 13, &radar) != FMCW_OK);
  CHECK(strcmp(fmcw_status_name(FMCW_OUT_OF_MEMORY), "out_of_memory") == 0);
  fmcw_reset(p);
  fmcw_destroy(p);
  fmcw_destroy(NULL);
}

int main(void) {
  test_tracks_a_moving_target();
  test_errors();
  if (g_failures != 0) {
    fprintf(stderr, "test_c_api: %d check(s) failed\n", g_failures);
    return 1;
  }
  printf("test_c_api: all checks passed\n");
  return 0;
}
