// The assignment of the gated pairs: each track to at most one cluster and the reverse.
//  - ComponentAssignment (optimal): the independent components of the bipartite graph of gated
//    pairs (union-find), each solved on its own small dense matrix by LinearAssignment
//    (Jonker-Volgenant) maximising the total score: the cost stays far below cubic in the number
//    of tracks.
//  - greedy_assignment: best pair first (ties by track, then by cluster content).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/span.hpp"
#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/track/assignment.hpp"
#include "fmcwtrack/track/track_frame.hpp"

namespace fmcwtrack {

struct GatedPair {
  std::int32_t track;
  std::int32_t cluster;
  float score;  // > 0: higher is better
};

// The match arrays the assignment writes (-1: unmatched), and the gate flags it reads.
struct Matches {
  Span<std::int32_t> track_match, cluster_match;
  Span<const std::uint8_t> track_gated, cluster_gated;
};

class ComponentAssignment {
 public:
  Status configure(std::size_t max_tracks, std::size_t max_clusters);  // allocates
  // `pairs` are grouped by track in increasing track order. Counts components and the largest
  // one into *stats.
  void solve(const BoundedVector<GatedPair>& pairs, std::size_t nt, std::size_t nc,
             const Matches& m, TrackerStats* stats) noexcept;

 private:
  std::int32_t find_root(std::int32_t v) noexcept;
  LinearAssignment solver_;
  std::vector<std::int32_t> uf_parent_;  // union-find over tracks then clusters
  std::vector<std::int32_t> comp_start_, comp_nodes_, comp_count_, local_index_;
  std::vector<std::int32_t> comp_rows_, comp_cols_, comp_assign_, track_first_pair_;
  std::vector<double> cost_;
};

// Sorts `pairs` (best first) and takes them while both ends are free.
void greedy_assignment(BoundedVector<GatedPair>* pairs, const ClusterFeatures* clusters,
                       const Matches& m) noexcept;

}  // namespace fmcwtrack
