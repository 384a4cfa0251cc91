// Per-track `moving` flag from the Doppler evidence of its plots (eq. 12), with hysteresis.
//
// Evidence: each frame, the fraction e in [0, 1] of the matched cluster's plots that the static
// separation classified moving. Per track: score s <- s + alpha (e - s) (the first observation
// sets s = e); the flag turns on when s >= on_fraction and off when s <= off_fraction, and a
// coasting track (no cluster this frame) keeps s and its flag. With the defaults (alpha 0.3,
// on 0.6, off 0.3) a static track needs at least two consecutive all-moving frames to flip, and a
// moving one at least two all-static frames, so a single noisy frame never flips a flag.
// Tracks are identified by their 64-bit ids, which the tracker reports in increasing order.
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

class MovingTrackFlags {
 public:
  struct Config {
    std::size_t max_tracks = 256;
  };
  struct Params {
    float alpha = 0.3f;         // EMA gain of the moving-plot fraction, (0, 1]
    float on_fraction = 0.6f;   // score to turn the flag on
    float off_fraction = 0.3f;  // score to turn it off (< on_fraction)
  };

  [[nodiscard]] Status configure(const Config& config, const Params& params);
  void reset() noexcept;

  // ids[0..n) strictly increasing (tracks alive this frame; others are forgotten);
  // evidence[i] in [0, 1], or negative for "no cluster this frame". Writes flags[0..n).
  // Errors: ids not increasing, n > max_tracks, or a NaN evidence (nothing changes).
  [[nodiscard]] Status update(const std::uint64_t* ids, const float* evidence, std::size_t n,
                              std::uint8_t* flags) noexcept;

  // Score of track `id` (-1 when unknown).
  float score(std::uint64_t id) const noexcept;

 private:
  struct Entry {
    std::uint64_t id = 0;
    float score = 0.0f;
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
