#include "fmcwtrack/track/initiator.hpp"

#include <algorithm>

#include "fmcwtrack/track/feature_order.hpp"

namespace fmcwtrack {

using namespace state_index;

void TrackInitiator::configure(std::size_t max_clusters) {
  candidates_.assign(max_clusters, 0);
  keys_.assign(max_clusters, KeyIndex{0.0f, 0});
  n_ = 0;
}

void TrackInitiator::spawn(const ClusterFeatures* clusters, double time_s,
                           const TrackManager& manager, const FilterStage& filter,
                           BoundedVector<Track>* tracks, std::uint64_t* next_id,
                           TrackerStats* stats) noexcept {
  std::size_t nb = 0;
  for (std::size_t k = 0; k < n_; ++k) {
    const std::int32_t c = candidates_[k];
    const ClusterFeatures& f = clusters[static_cast<std::size_t>(c)];
    if (manager.in_fov(f.px_m, f.py_m)) candidates_[nb++] = c;
  }
  n_ = nb;
  // Sorted by feature_less, whose first key is px: compared on a (px, index) copy first.
  for (std::size_t k = 0; k < nb; ++k)
    keys_[k] = KeyIndex{clusters[static_cast<std::size_t>(candidates_[k])].px_m, candidates_[k]};
  std::sort(keys_.begin(), keys_.begin() + static_cast<std::ptrdiff_t>(nb),
            [clusters](const KeyIndex& a, const KeyIndex& b) {
              if (a.key != b.key) return a.key < b.key;
              return feature_less(clusters[a.index], clusters[b.index]);
            });
  for (std::size_t k = 0; k < nb; ++k) candidates_[k] = keys_[k].index;
  for (std::size_t k = 0; k < nb; ++k) {
    const ClusterFeatures& cf = clusters[static_cast<std::size_t>(candidates_[k])];
    if (tracks->full()) {
      stats->births_dropped += nb - k;
      break;
    }
    Track tr;
    if (!filter.init(cf, time_s, &tr)) continue;
    tr.id = (*next_id)++;
    tr.cluster = candidates_[k];
    const auto& x = tr.kf.state();
    manager.update_moving(&tr, x(kVx), x(kVy));
    tracks->push_back(tr);
    stats->born++;
  }
}

}  // namespace fmcwtrack
