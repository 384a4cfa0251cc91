// chain_dump: the whole C++ chain (PerceptionChain with detection, default capacities and
// parameters except pooling over 3 range bins and clusters of 1+ plots within 1.5 m) over cubes
// read from a file, writing every frame's detections and tracks as raw little-endian binary, for
// tests/python/test_determinism.py to compare bit for bit with the Python path
// (fmcwtrack.Detector + fmcwtrack.Tracker.step).
//
//   chain_dump SAMPLES LOOPS FRAMES FRAME_PERIOD_S IN.c64 OUT.bin
//
// IN: FRAMES cubes of complex64 (chirp, rx, sample), default radar with SAMPLES samples per
// chirp and LOOPS loops. OUT, per frame: uint32 n_det, n_det Detection records (48 bytes:
// range, azimuth, x, y, velocity, amplitude, snr as float32; range_bin, doppler_bin, angle_bin as
// int32, elevation, z as float32), uint32 n_tracks, n_tracks uint64 ids, n_tracks x 8 float32
// states, n_tracks x 64 float32 covariances. Frame f is at time f * FRAME_PERIOD_S. Exit 1 on any
// error.
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "fmcwtrack/chain.hpp"

namespace {

bool put(std::FILE* f, const void* p, std::size_t n) {
  return n == 0 || std::fwrite(p, 1, n, f) == n;
}

}  // namespace

int main(int argc, char** argv) {
  static_assert(sizeof(fmcwtrack::Detection) == 48, "Detection record layout");
  if (argc != 7) {
    std::fprintf(stderr, "usage: chain_dump SAMPLES LOOPS FRAMES FRAME_PERIOD_S IN.c64 OUT.bin\n");
    return 1;
  }
  fmcwtrack::ChainConfig cfg;
  cfg.use_detection = true;
  cfg.radar.samples_per_chirp = std::atoi(argv[1]);
  cfg.radar.loops_per_frame = std::atoi(argv[2]);
  // Settings for a small radar's coarser plots (as tests/python/test_determinism.py uses them).
  cfg.detect.pooling.pool_range = 3;
  cfg.cluster.eps_m = 1.5f;
  cfg.cluster.min_pts = 1;
  const int frames = std::atoi(argv[3]);
  const double period = std::atof(argv[4]);
  fmcwtrack::PerceptionChain chain;
  const fmcwtrack::Status s = chain.configure(cfg);
  if (!s.is_ok()) {
    std::fprintf(stderr, "chain_dump: %s: %s\n", s.field(), s.message());
    return 1;
  }
  fmcwtrack::TrackFrame out;
  chain.make_frame(&out);
  std::FILE* in = std::fopen(argv[5], "rb");
  std::FILE* o = std::fopen(argv[6], "wb");
  if (in == nullptr || o == nullptr) {
    std::fprintf(stderr, "chain_dump: cannot open the input or the output\n");
    return 1;
  }
  std::vector<std::complex<float>> cube(chain.cube_size());
  for (int f = 0; f < frames; ++f) {
    if (std::fread(cube.data(), sizeof(cube[0]), cube.size(), in) != cube.size()) {
      std::fprintf(stderr, "chain_dump: %s: short read at frame %d\n", argv[5], f);
      return 1;
    }
    const fmcwtrack::Status st = chain.process(cube.data(), cube.size(), f * period, nullptr, &out);
    if (!st.is_ok()) {
      std::fprintf(stderr, "chain_dump: frame %d: %s: %s\n", f, st.field(), st.message());
      return 1;
    }
    const auto& d = chain.detections().detections;
    const auto nd = static_cast<std::uint32_t>(d.size());
    const auto nt = static_cast<std::uint32_t>(out.tracks.size());
    bool ok = put(o, &nd, 4) && put(o, d.data(), d.size() * sizeof(d[0])) && put(o, &nt, 4);
    for (std::uint32_t i = 0; i < nt; ++i) ok = ok && put(o, &out.tracks[i].id, 8);
    for (std::uint32_t i = 0; i < nt; ++i)
      ok = ok && put(o, out.tracks[i].state, sizeof(out.tracks[i].state));
    for (std::uint32_t i = 0; i < nt; ++i)
      ok = ok && put(o, out.tracks[i].covariance, sizeof(out.tracks[i].covariance));
    if (!ok) {
      std::fprintf(stderr, "chain_dump: cannot write %s\n", argv[6]);
      return 1;
    }
  }
  std::fclose(in);
  return std::fclose(o) == 0 ? 0 : 1;
}
