/* dump_c_api: runs cubes through the fmcwtrack C API (fmcw_default_config with the radar of the
 * input file) and writes every frame's output as raw little-endian binary. Built and run by
 * tools/dump_tracks.py; C99, uses only fmcwtrack/c_api.h.
 *
 *   dump_c_api IN.bin OUT.bin
 *
 * IN: "FMCWDMP1", the radar (start_freq_hz, slope_hz_per_s, idle_time_s, adc_start_time_s,
 * ramp_end_time_s as float64; samples_per_chirp int32; sample_rate_hz float64;
 * loops_per_frame, num_tx, tx_order[4], num_rx int32; frame_period_s float64; azimuth_sign,
 * iq_swap int32), uint32 frames, uint64 samples per cube; per frame: float64 time, int32 has_ego,
 * 3 float32 ego (vx, vy, yaw_rate), the cube as complex64.
 * OUT, per frame: int32 status, uint64 num_tracks, num_tracks fmcw_track records (336 bytes),
 * one fmcw_frame_stats, uint64 detections, that many fmcw_detection records (40 bytes).
 * Exit 1 on a read, write or configure error. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmcwtrack/c_api.h"

static int get(FILE* f, void* p, size_t n) { return n == 0 || fread(p, 1, n, f) == n; }
static int put(FILE* f, const void* p, size_t n) { return n == 0 || fwrite(p, 1, n, f) == n; }

static int fail(const char* what) {
  fprintf(stderr, "dump_c_api: %s\n", what);
  return 1;
}

int main(int argc, char** argv) {
  FILE *in, *out;
  char magic[8];
  fmcw_config cfg;
  fmcw_pipeline* p = NULL;
  uint32_t frames, f;
  uint64_t count;
  fmcw_complex* cube;
  fmcw_track* tracks;
  fmcw_detection* dets;
  size_t track_cap, det_cap;
  fmcw_radar_config* r = &cfg.radar;
  if (argc != 3) return fail("usage: dump_c_api IN.bin OUT.bin");
  in = fopen(argv[1], "rb");
  out = fopen(argv[2], "wb");
  if (in == NULL || out == NULL) return fail("cannot open the input or the output");
  fmcw_default_config(&cfg);
  if (!get(in, magic, 8) || memcmp(magic, "FMCWDMP1", 8) != 0) return fail("bad magic");
  if (!get(in, &r->start_freq_hz, 8) || !get(in, &r->slope_hz_per_s, 8) ||
      !get(in, &r->idle_time_s, 8) || !get(in, &r->adc_start_time_s, 8) ||
      !get(in, &r->ramp_end_time_s, 8) || !get(in, &r->samples_per_chirp, 4) ||
      !get(in, &r->sample_rate_hz, 8) || !get(in, &r->loops_per_frame, 4) ||
      !get(in, &r->num_tx, 4) || !get(in, r->tx_order, 16) || !get(in, &r->num_rx, 4) ||
      !get(in, &r->frame_period_s, 8) || !get(in, &r->azimuth_sign, 4) ||
      !get(in, &r->iq_swap, 4) || !get(in, &frames, 4) || !get(in, &count, 8))
    return fail("short header");
  if (fmcw_create(&p) != FMCW_OK) return fail("fmcw_create");
  if (fmcw_configure(p, &cfg) != FMCW_OK) {
    fprintf(stderr, "dump_c_api: configure: %s: %s\n", fmcw_last_error_field(p),
            fmcw_last_error_message(p));
    return 1;
  }
  if (fmcw_cube_size(p) != count) return fail("cube size differs from the radar's");
  track_cap = cfg.capacity.max_tracks;
  det_cap = cfg.capacity.max_detections;
  cube = (fmcw_complex*)malloc(sizeof(fmcw_complex) * (size_t)count);
  tracks = (fmcw_track*)malloc(sizeof(fmcw_track) * track_cap);
  dets = (fmcw_detection*)malloc(sizeof(fmcw_detection) * det_cap);
  if (cube == NULL || tracks == NULL || dets == NULL) return fail("out of memory");
  for (f = 0; f < frames; ++f) {
    double t;
    int32_t has_ego, st;
    float e[3];
    fmcw_ego ego;
    size_t n_tracks = 0, n_det, k;
    uint64_t v;
    fmcw_frame_stats stats;
    if (!get(in, &t, 8) || !get(in, &has_ego, 4) || !get(in, e, 12) ||
        !get(in, cube, sizeof(fmcw_complex) * (size_t)count))
      return fail("short frame");
    ego.vx_mps = e[0];
    ego.vy_mps = e[1];
    ego.yaw_rate_rad_per_s = e[2];
    memset(&stats, 0, sizeof(stats));
    memset(tracks, 0, sizeof(fmcw_track) * track_cap);
    st = (int32_t)fmcw_process(p, cube, (size_t)count, t, has_ego ? &ego : NULL, tracks, track_cap,
                               &n_tracks, &stats);
    if (n_tracks > track_cap) n_tracks = track_cap;
    v = (uint64_t)n_tracks;
    if (!put(out, &st, 4) || !put(out, &v, 8) || !put(out, tracks, sizeof(fmcw_track) * n_tracks) ||
        !put(out, &stats, sizeof(stats)))
      return fail("write");
    n_det = fmcw_get_detections(p, dets, det_cap);
    if (n_det > det_cap) n_det = det_cap;
    v = (uint64_t)n_det;
    if (!put(out, &v, 8)) return fail("write");
    for (k = 0; k < n_det; ++k)
      if (!put(out, &dets[k], sizeof(fmcw_detection))) return fail("write");
  }
  free(cube);
  free(tracks);
  free(dets);
  fmcw_destroy(p);
  if (fclose(out) != 0) return fail("write");
  fclose(in);
  return 0;
}
