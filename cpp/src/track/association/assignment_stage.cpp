#include "fmcwtrack/track/association/assignment_stage.hpp"

#include <algorithm>

#include "fmcwtrack/track/feature_order.hpp"

namespace fmcwtrack {

Status ComponentAssignment::configure(std::size_t nt, std::size_t nc) {
  FMCWTRACK_RETURN_IF_ERROR(solver_.configure(nt, nc));
  uf_parent_.assign(nt + nc, 0);
  comp_start_.assign(nt + nc + 1, 0);
  comp_count_.assign(nt + nc, 0);
  comp_nodes_.assign(nt + nc, 0);
  local_index_.assign(nt + nc, 0);
  comp_rows_.assign(nt, 0);
  comp_cols_.assign(nc, 0);
  comp_assign_.assign(nt > nc ? nt : nc, -1);
  track_first_pair_.assign(nt + 1, 0);
  cost_.assign(nt * nc, 0.0);
  return Status::ok();
}

std::int32_t ComponentAssignment::find_root(std::int32_t v) noexcept {
  std::int32_t r = v;
  while (uf_parent_[static_cast<std::size_t>(r)] != r) r = uf_parent_[static_cast<std::size_t>(r)];
  while (uf_parent_[static_cast<std::size_t>(v)] != r) {
    const std::int32_t next = uf_parent_[static_cast<std::size_t>(v)];
    uf_parent_[static_cast<std::size_t>(v)] = r;
    v = next;
  }
  return r;
}

void ComponentAssignment::solve(const BoundedVector<GatedPair>& pairs, std::size_t nt,
                                std::size_t nc, const Matches& m, TrackerStats* stats) noexcept {
  const std::size_t nodes = nt + nc;
  for (std::size_t v = 0; v < nodes; ++v) uf_parent_[v] = static_cast<std::int32_t>(v);
  for (const GatedPair& p : pairs) {
    const std::int32_t a = find_root(p.track);
    const std::int32_t b = find_root(static_cast<std::int32_t>(nt) + p.cluster);
    if (a != b) uf_parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  // Bucket the gated nodes by component (counting sort by root); rows come before columns.
  const auto used = [&](std::size_t v) {
    return v < nt ? m.track_gated[v] != 0 : m.cluster_gated[v - nt] != 0;
  };
  for (std::size_t v = 0; v < nodes; ++v) comp_count_[v] = 0;
  for (std::size_t v = 0; v < nodes; ++v)
    if (used(v)) comp_count_[static_cast<std::size_t>(find_root(static_cast<std::int32_t>(v)))]++;
  comp_start_[0] = 0;
  for (std::size_t v = 0; v < nodes; ++v) comp_start_[v + 1] = comp_start_[v] + comp_count_[v];
  for (std::size_t v = 0; v < nodes; ++v) comp_count_[v] = 0;
  for (std::size_t v = 0; v < nodes; ++v) {
    if (!used(v)) continue;
    const std::size_t r = static_cast<std::size_t>(find_root(static_cast<std::int32_t>(v)));
    comp_nodes_[static_cast<std::size_t>(comp_start_[r] + comp_count_[r]++)] =
        static_cast<std::int32_t>(v);
  }
  // The pairs are built track by track, so each track's pairs are contiguous.
  {
    std::size_t k = 0;
    for (std::size_t t = 0; t < nt; ++t) {
      track_first_pair_[t] = static_cast<std::int32_t>(k);
      while (k < pairs.size() && static_cast<std::size_t>(pairs[k].track) == t) ++k;
    }
    track_first_pair_[nt] = static_cast<std::int32_t>(pairs.size());
  }
  for (std::size_t r = 0; r < nodes; ++r) {
    if (comp_start_[r + 1] == comp_start_[r]) continue;
    std::size_t nr = 0, ncol = 0;
    for (std::int32_t k = comp_start_[r]; k < comp_start_[r + 1]; ++k) {
      const std::int32_t v = comp_nodes_[static_cast<std::size_t>(k)];
      if (static_cast<std::size_t>(v) < nt) {
        local_index_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(nr);
        comp_rows_[nr++] = v;
      } else {
        local_index_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(ncol);
        comp_cols_[ncol++] = v - static_cast<std::int32_t>(nt);
      }
    }
    stats->components++;
    stats->largest_component = std::max(stats->largest_component, nr * ncol);
    if (nr == 1 && ncol == 1) {
      m.track_match[static_cast<std::size_t>(comp_rows_[0])] = comp_cols_[0];
      m.cluster_match[static_cast<std::size_t>(comp_cols_[0])] = comp_rows_[0];
      continue;
    }
    // Maximise the total score: cost = -score on gated pairs, 0 elsewhere (a 0-cost pair is the
    // same as no match, and is dropped below).
    for (std::size_t k = 0; k < nr * ncol; ++k) cost_[k] = 0.0;
    for (std::size_t i = 0; i < nr; ++i) {
      const std::size_t t = static_cast<std::size_t>(comp_rows_[i]);
      for (std::int32_t k = track_first_pair_[t]; k < track_first_pair_[t + 1]; ++k) {
        const GatedPair& p = pairs[static_cast<std::size_t>(k)];
        const std::size_t j =
            static_cast<std::size_t>(local_index_[nt + static_cast<std::size_t>(p.cluster)]);
        cost_[i * ncol + j] = -static_cast<double>(p.score);
      }
    }
    if (!solver_.solve(cost_.data(), nr, ncol, comp_assign_.data()).is_ok()) continue;
    for (std::size_t i = 0; i < nr; ++i) {
      const std::int32_t j = comp_assign_[i];
      if (j < 0 || cost_[i * ncol + static_cast<std::size_t>(j)] >= 0.0) continue;
      const std::int32_t t = comp_rows_[i], c = comp_cols_[static_cast<std::size_t>(j)];
      m.track_match[static_cast<std::size_t>(t)] = c;
      m.cluster_match[static_cast<std::size_t>(c)] = t;
    }
  }
}

void greedy_assignment(BoundedVector<GatedPair>* pairs, const ClusterFeatures* cl,
                       const Matches& m) noexcept {
  std::sort(pairs->begin(), pairs->end(), [cl](const GatedPair& a, const GatedPair& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.track != b.track) return a.track < b.track;
    return feature_less(cl[a.cluster], cl[b.cluster]);
  });
  for (const GatedPair& p : *pairs) {
    if (m.track_match[static_cast<std::size_t>(p.track)] >= 0) continue;
    if (m.cluster_match[static_cast<std::size_t>(p.cluster)] >= 0) continue;
    m.track_match[static_cast<std::size_t>(p.track)] = p.cluster;
    m.cluster_match[static_cast<std::size_t>(p.cluster)] = p.track;
  }
}

}  // namespace fmcwtrack
