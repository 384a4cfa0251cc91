// ClusterIndex: the frame's clusters sorted by px (ties by index), with a bucket index over the
// sorted px (about one cluster per bucket), for window searches: the association's candidate
// search, the fragment search and the birth exclusion all scan it from first_at(x0) while
// px(k) <= x1. first_at(x) is the position std::lower_bound would give on the sorted px.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"

namespace fmcwtrack {

class ClusterIndex {
 public:
  void configure(std::size_t max_clusters);  // allocates
  // Sorts clusters[0..n) by (px, index) and builds the buckets.
  void build(const ClusterFeatures* clusters, std::size_t n) noexcept;

  std::size_t size() const noexcept { return n_; }
  float px(std::size_t k) const noexcept { return sorted_px_[k]; }
  float py(std::size_t k) const noexcept { return sorted_py_[k]; }
  std::int32_t cluster(std::size_t k) const noexcept { return order_[k]; }

  // First position whose cluster has px >= x.
  std::size_t first_at(float x) const noexcept {
    if (n_ == 0) return 0;
    std::size_t k = static_cast<std::size_t>(bucket_start_[bucket_of(x)]);
    while (k < n_ && sorted_px_[k] < x) ++k;
    return k;
  }

 private:
  struct KeyIndex {
    float key;
    std::int32_t index;
  };
  // Bucket of a px, in [0, n_buckets_]. Monotone non-decreasing in x (float subtraction and
  // multiplication round monotonically), so every cluster before bucket_start_[bucket_of(x)] has
  // px < x.
  std::size_t bucket_of(float x) const noexcept {
    if (!(x > bucket_x0_)) return 0;
    const float f = (x - bucket_x0_) * bucket_inv_cell_;
    if (!(f < static_cast<float>(n_buckets_))) return n_buckets_;
    return static_cast<std::size_t>(f);
  }

  std::size_t n_ = 0;
  std::vector<KeyIndex> sort_keys_;
  std::vector<std::int32_t> order_;
  std::vector<float> sorted_px_, sorted_py_;
  std::vector<std::int32_t> bucket_start_;
  std::size_t n_buckets_ = 0;
  float bucket_x0_ = 0.0f, bucket_inv_cell_ = 0.0f;
};

}  // namespace fmcwtrack
