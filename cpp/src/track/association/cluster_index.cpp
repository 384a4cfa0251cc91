#include "fmcwtrack/track/association/cluster_index.hpp"

#include <algorithm>

namespace fmcwtrack {

void ClusterIndex::configure(std::size_t max_clusters) {
  sort_keys_.assign(max_clusters, KeyIndex{0.0f, 0});
  order_.assign(max_clusters, 0);
  sorted_px_.assign(max_clusters, 0.0f);
  sorted_py_.assign(max_clusters, 0.0f);
  bucket_start_.assign(max_clusters + 1, 0);
  n_ = 0;
}

void ClusterIndex::build(const ClusterFeatures* cl, std::size_t nc) noexcept {
  n_ = nc;
  // Sorted as (key, index) pairs: no indirection in the comparisons.
  for (std::size_t i = 0; i < nc; ++i)
    sort_keys_[i] = KeyIndex{cl[i].px_m, static_cast<std::int32_t>(i)};
  std::sort(sort_keys_.begin(), sort_keys_.begin() + static_cast<std::ptrdiff_t>(nc),
            [](const KeyIndex& a, const KeyIndex& b) {
              if (a.key != b.key) return a.key < b.key;
              return a.index < b.index;
            });
  for (std::size_t k = 0; k < nc; ++k) {
    order_[k] = sort_keys_[k].index;
    sorted_px_[k] = sort_keys_[k].key;
    sorted_py_[k] = cl[static_cast<std::size_t>(sort_keys_[k].index)].py_m;
  }
  n_buckets_ = nc;
  bucket_x0_ = nc > 0 ? sorted_px_[0] : 0.0f;
  const float span = nc > 0 ? sorted_px_[nc - 1] - bucket_x0_ : 0.0f;
  bucket_inv_cell_ = span > 0.0f ? static_cast<float>(n_buckets_) / span : 0.0f;
  std::size_t k = 0;
  for (std::size_t b = 0; b <= n_buckets_; ++b) {
    while (k < nc && bucket_of(sorted_px_[k]) < b) ++k;
    bucket_start_[b] = static_cast<std::int32_t>(k);
  }
}

}  // namespace fmcwtrack
