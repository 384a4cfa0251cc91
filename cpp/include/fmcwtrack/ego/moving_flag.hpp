// Per-track `moving` flag from a moving radar: evidence from the track's plots (eq. 12 and their
// compensated Doppler) and from its velocity over the ground, smoothed with hysteresis.
//
// Per frame, a track matched to a cluster gets the moving evidence e = max(f, g):
//   f  the fraction of the cluster's plots that eq. (12) calls moving: radial motion, seen at once;
//   g  1 when all three hold, else 0 (motion the Doppler cannot see, e.g. crossing ahead):
//      - speed: |v| > moving_speed_mps, v the track's ground velocity smoothed per track
//        (v <- v + velocity_alpha (v_track - v)), so that the zero-mean lateral noise of a
//        tracker's velocity averages out instead of adding up as a speed does;
//      - consistency: D = [sum (vr_i - v.u_i)^2 - sum vr_i^2] / doppler_sigma_mps^2 <
//        doppler_veto, u_i the plots' lines of sight and vr_i their compensated velocities: the
//        plots' Doppler must not be explained clearly better by "static" than by v. An extended
//        static object whose centroid slides as the radar passes (a parked car changing its
//        visible faces) fails it once its angular extent makes v.u_i vary across its plots;
//      - Doppler activity: the smoothed mean of vr_i^2 (activity_alpha) exceeds
//        activity_rms_mps^2: something over the ground moves in that cluster (the radial part of
//        the motion, the spread of an extended mover, a pedestrian's limbs or a wheel's spokes);
//        the plots of a static object show only noise (sigma_v ~ 0.06 m/s at the default radar;
//        the default 0.12 m/s is ~2 sigma_v, measured on scenario C: static objects reach
//        an RMS of 0.085 m/s at the 95th percentile, pedestrians 0.08-0.11 at the 5th-25th;
//        0.12 rather than 0.1 since the tuned clustering (eps 2 m) lets a passing pedestrian's
//        plots briefly join a post's cluster, which at 0.1 flagged the post moving for a few
//        frames on 2 of 5 seeds).
// Refinements (docs/ego.md): the activity counts only after activity_min_plots plots, and, with
// activity_latch, a track already moving needs none (speed and consistency keep it moving);
// "speed" also needs significance, v^T P^-1 v >= velocity_significance with P the covariance
// given in the evidence (the tracker's velocity covariance plus the ego estimate's).
// A third evidence h (docs/ego.md), e = max(f, g, h): the track's decayed mean
// compensated Doppler over its life (tentative frames included) is significantly non-zero,
// S^2 >= mean_significance var(S) with var(S) = sigma^2 sum w_i^2 + (sum w_i)^2 mean(u^T P_ego u)
// (the ego error is common to all plots) and |S / W| >= mean_min_mps: eq. (12) on the track's
// averaged Doppler, for a slow radial mover (a crossing pedestrian far ahead) whose tracker
// velocity has not converged yet. D's per-plot variance includes mean(u^T P_ego u), and the veto
// has hysteresis: a track already moving keeps its speed evidence up to doppler_veto_moving.
// The per-track score s <- s + alpha (e - s) starts at 0 for a new track (a track is static
// until shown otherwise); the flag turns on at s >= on_fraction and off at s <= off_fraction, and
// a coasting track (no cluster) keeps s and its flag. With the defaults (alpha 0.3, on 0.6,
// off 0.3) a flip needs at least three consecutive frames of evidence, so a single noisy frame
// never flips it. Tracks are identified by their 64-bit ids, reported in increasing order.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

// One track's input for one frame.
struct MovingEvidence {
  bool has_cluster = false;  // false: the track coasts (nothing below is used)
  float fraction = 0.0f;     // f, in [0, 1]
  float vx_mps = 0.0f;       // the track's velocity over the ground (radar axes)
  float vy_mps = 0.0f;
  // The tracker's covariance of that velocity, (m/s)^2 (0: not known, the test is skipped).
  float cov_vxx = 0.0f, cov_vxy = 0.0f, cov_vyy = 0.0f;
  // Moments of the cluster's plots (u = line of sight, vr = compensated radial velocity):
  double sum_ux2 = 0.0, sum_uy2 = 0.0, sum_uxuy = 0.0, sum_vr_ux = 0.0, sum_vr_uy = 0.0;
  double sum_vr2 = 0.0;
  double sum_vr = 0.0;       // sum of vr_i (signed)
  double sum_ego_var = 0.0;  // sum of u_i^T P_ego u_i, (m/s)^2 (0 for a given ego motion)
  std::int32_t count = 0;
  // false: this frame's compensation used no valid ego motion (e.g. the first frame before an
  // estimate exists), so sum_vr and sum_ego_var do not enter the mean Doppler evidence.
  bool doppler_valid = true;
};

class MovingTrackFlags {
 public:
  struct Config {
    std::size_t max_tracks = 256;
  };
  struct Params {
    float alpha = 0.3f;                   // EMA gain of the evidence e, (0, 1]
    float on_fraction = 0.6f;             // score to turn the flag on
    float off_fraction = 0.3f;            // score to turn it off (< on_fraction)
    float velocity_alpha = 0.3f;          // EMA gain of the track's ground velocity
    float moving_speed_mps = 0.5f;        // speed for g
    float doppler_sigma_mps = 0.1f;       // sigma of the consistency statistic D
    float doppler_veto = 4.0f;            // D at or above: not consistent
    float doppler_veto_moving = 16.0f;    // ... for a track already moving (>= doppler_veto)
    float activity_alpha = 0.1f;          // EMA gain of the Doppler activity
    float activity_rms_mps = 0.12f;       // RMS compensated Doppler above: active
    std::int32_t activity_min_plots = 8;  // plots seen before the activity counts
    float velocity_significance = 6.0f;   // v^T P_v^-1 v needed for "fast" (0: off)
    bool activity_latch = true;           // a moving track needs no activity to stay moving
    // Mean Doppler evidence h (docs/ego.md): the track's decayed mean compensated Doppler over
    // its life (tentative frames included) is significantly non-zero: z^2 >= mean_significance
    // (0: off) and |mean| >= mean_min_mps, after activity_min_plots plots.
    float mean_alpha = 0.1f;          // per-frame forgetting of the decayed sums, (0, 1]
    float mean_significance = 16.0f;  // z^2 needed, ~4 sigma (0: off)
    float mean_min_mps = 0.08f;       // |mean compensated vr| needed (m/s)
  };

  [[nodiscard]] Status configure(const Config& config, const Params& params);
  void reset() noexcept;

  // ids[0..n) strictly increasing (the tracks alive this frame; others are forgotten). Writes
  // flags[0..n). Errors: ids not increasing, n > max_tracks, non-finite evidence (nothing changes).
  [[nodiscard]] Status update(const std::uint64_t* ids, const MovingEvidence* evidence,
                              std::size_t n, std::uint8_t* flags) noexcept;

  // Score of track `id` (-1 when unknown).
  float score(std::uint64_t id) const noexcept;

 private:
  struct Entry {
    std::uint64_t id = 0;
    float score = 0.0f;
    float vx = 0.0f;  // smoothed ground velocity
    float vy = 0.0f;
    float activity = 0.0f;   // smoothed mean vr^2
    std::int32_t plots = 0;  // plots seen (saturating at a large value)
    double msum = 0.0;       // decayed sum of vr_i
    double mw = 0.0;         // decayed count (sum of weights)
    double mw2 = 0.0;        // decayed sum of squared weights
    double mvar = 0.0;       // decayed sum of u^T P_ego u
    std::uint8_t flag = 0;
  };
  Params params_{};
  bool configured_ = false;
  BoundedVector<Entry> a_, b_;
  bool use_a_ = true;
};

// Fraction of moving plots per cluster: labels[i] in [0, n_clusters) or -1 (noise), moving[i]
// 0/1. `counts` is caller scratch of n_clusters ints. Clusters without plots get 0.
void moving_fraction_per_cluster(const std::int32_t* labels, const std::uint8_t* moving,
                                 std::size_t n, std::size_t n_clusters, float* fraction,
                                 std::int32_t* counts) noexcept;

}  // namespace fmcwtrack
