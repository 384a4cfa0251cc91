// Tracking over a stream of frames (PerceptionChain::step = clustering + Tracker::step, and
// Tracker::step directly on arbitrary cluster features), fed arbitrary plot sets. Input: a
// sequence of frames, each
//   uint8 kind (bit 0: features frame, else plots; bit 1: ego present; bit 2: GNN associator
//   for the whole run if set in the first frame), uint8 n, float64 dt (any bits: NaN, Inf,
//   negative, zero, huge: time jumps and time going back), 3 x float32 ego (if bit 1), then n
//   plots (4 x float32) or n features (12 x float32, count as float), any bit patterns.
// Contract: step() returns OK or a Status naming the field, and on an error the tracks are
// unchanged; on OK: at most max_tracks, ordered by strictly increasing ids that never repeat
// across frames; every reported state and covariance is finite.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fmcwtrack/chain.hpp"
#include "fuzz_support.hpp"

namespace {

constexpr std::size_t kMaxTracks = 24;
constexpr std::size_t kMaxClusters = 32;
constexpr std::size_t kMaxPlots = 256;

void put_f32(std::string* s, float v) {
  char b[4];
  std::memcpy(b, &v, 4);
  s->append(b, 4);
}

std::string frame(std::uint8_t kind, double dt, const std::vector<float>& values, std::size_t n) {
  std::string s;
  s.push_back(static_cast<char>(kind));
  s.push_back(static_cast<char>(n));
  char b[8];
  std::memcpy(b, &dt, 8);
  s.append(b, 8);
  if (kind & 2) {
    put_f32(&s, 1.0f);
    put_f32(&s, 5.0f);
    put_f32(&s, 0.1f);
  }
  for (float v : values) put_f32(&s, v);
  return s;
}

bool all_finite(const float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out) {
  // A walker: 3 plots per frame moving in x.
  std::string walk;
  for (int f = 0; f < 8; ++f) {
    const float x = 0.1f * static_cast<float>(f);
    walk += frame(0, 0.05, {x, 10, 20, 0.1f, x + 0.3f, 10.1f, 21, 0.1f, x, 10.3f, 19, 0.1f}, 3);
  }
  out.add("walker", walk);
  out.add("walker-ego-gnn", std::string(1, '\x06') + walk.substr(1));
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.add("time-jumps", frame(0, 0.05, {1, 10, 20, 0, 1.1f, 10, 20, 0}, 2) +
                            frame(0, 1e9, {1, 10, 20, 0}, 1) + frame(0, -1.0, {}, 0) +
                            frame(0, std::nan(""), {}, 0) + frame(0, 0.0, {}, 0) +
                            frame(0, 1e300, {1, 10, 20, 0}, 1));
  out.add("nonfinite-plots",
          frame(0, 0.05, {nan, 1, 1, 1, inf, 2, 2, 2, 1e-42f, 1e-42f, 1e-42f, 1e-42f}, 3));
  out.add("huge-plots",
          frame(0, 0.05, {3e38f, 3e38f, 3e38f, 3e38f, 3e38f, 3e38f, 3e38f, 3e38f}, 2) +
              frame(0, 0.05, {-3e38f, 3e38f, 0, -3e38f}, 1));
  out.add("features",
          frame(1, 0.05, {1, 10, 0.5f, 1, 20, 1.5f, 0.5f, 10.5f, 9.5f, 3, 10, 0.1f}, 1) +
              frame(1, 0.05, {1, 10, 0.5f, 1, 20, 1.5f, 0.5f, 10.5f, 9.5f, 3, 10, 0.1f}, 1));
  out.add("empty", frame(0, 0.05, {}, 0) + frame(0, 0.05, {}, 0));
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fmcwtrack::fuzz::Reader in(data, size);
  fmcwtrack::PerceptionChain pipe;
  fmcwtrack::TrackerParams tp;
  if (size > 0 && (data[0] & 4)) tp.association.associator = fmcwtrack::Associator::kMahalanobisGnn;
  fmcwtrack::ClusterParams cp;
  cp.min_pts = 1;
  const fmcwtrack::ClusterCapacity cc{kMaxPlots, kMaxClusters};
  const fmcwtrack::TrackerCapacity tc{kMaxTracks, kMaxClusters, false};
  fmcwtrack::ChainConfig cfg;
  cfg.cluster = cp;
  cfg.cluster_capacity = cc;
  cfg.track = tp;
  cfg.track_capacity = tc;
  FUZZ_CHECK(pipe.configure(cfg).is_ok());
  fmcwtrack::TrackFrame out;
  out.configure(tc);
  std::vector<fmcwtrack::Plot> plots;
  std::vector<fmcwtrack::ClusterFeatures> feats;
  double t = 0.0;
  std::uint64_t last_id = 0;
  for (int frames = 0; frames < 64 && in.rest_size() > 0; ++frames) {
    const auto kind = in.take<std::uint8_t>();
    const std::size_t n = in.take<std::uint8_t>();
    const double dt = in.take<double>();
    const double time_s = t + dt;
    fmcwtrack::EgoMotion ego;
    const bool has_ego = (kind & 2) != 0;
    if (has_ego) {
      ego.vx_mps = in.take<float>();
      ego.vy_mps = in.take<float>();
      ego.yaw_rate_rad_per_s = in.take<float>();
    }
    const std::size_t before = pipe.tracker().num_tracks();
    const std::uint64_t next_before = pipe.tracker().next_id();
    fmcwtrack::Status st;
    if (kind & 1) {
      feats.assign(n, fmcwtrack::ClusterFeatures{});
      for (auto& f : feats) {
        float v[12];
        for (float& x : v) x = in.take<float>();
        f = fmcwtrack::ClusterFeatures{
            v[0],  v[1],
            v[2],  v[3],
            v[4],  v[5],
            v[6],  v[7],
            v[8],  static_cast<std::int32_t>(v[9] >= 1.0f && v[9] < 1e6f ? v[9] : 1.0f),
            v[10], v[11]};
      }
      st = pipe.step_clusters(feats.data(), feats.size(), time_s, has_ego ? &ego : nullptr, &out);
    } else {
      plots.assign(n, fmcwtrack::Plot{});
      for (auto& p : plots) {
        p.x_m = in.take<float>();
        p.y_m = in.take<float>();
        p.amplitude_db = in.take<float>();
        p.velocity_mps = in.take<float>();
      }
      fmcwtrack::Plot dummy;
      st = pipe.step(plots.empty() ? &dummy : plots.data(), plots.size(), time_s,
                     has_ego ? &ego : nullptr, &out);
    }
    if (!st.is_ok()) {
      FUZZ_CHECK(st.field() != nullptr && st.field()[0] != '\0');
      FUZZ_CHECK(pipe.tracker().num_tracks() == before);
      FUZZ_CHECK(pipe.tracker().next_id() == next_before);
      continue;
    }
    t = time_s;
    FUZZ_CHECK(out.tracks.size() <= kMaxTracks);
    FUZZ_CHECK(out.tracks.size() == pipe.tracker().num_tracks());
    std::uint64_t prev = 0;
    for (std::size_t i = 0; i < out.tracks.size(); ++i) {
      const fmcwtrack::TrackRecord& r = out.tracks[i];
      FUZZ_CHECK(r.id > prev);
      prev = r.id;
      FUZZ_CHECK(r.id < pipe.tracker().next_id());
      FUZZ_CHECK(all_finite(r.state, fmcwtrack::state_index::kSize));
      FUZZ_CHECK(
          all_finite(r.covariance, fmcwtrack::state_index::kSize * fmcwtrack::state_index::kSize));
    }
    (void)last_id;
  }
  return 0;
}
