#include "fmcwtrack/track/assignment.hpp"

#include <cmath>
#include <limits>

namespace fmcwtrack {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

Status LinearAssignment::configure(std::size_t max_rows, std::size_t max_cols) {
  if (max_rows == 0 || max_cols == 0)
    return Status::invalid("max_rows", "assignment capacity must be at least 1 x 1");
  max_elems_ = max_rows * max_cols;
  max_dim_ = max_rows > max_cols ? max_rows : max_cols;
  transposed_.assign(max_elems_, 0.0);
  u_.assign(max_dim_, 0.0);
  v_.assign(max_dim_, 0.0);
  shortest_.assign(max_dim_, 0.0);
  path_.assign(max_dim_, -1);
  col4row_.assign(max_dim_, -1);
  row4col_.assign(max_dim_, -1);
  remaining_.assign(max_dim_, 0);
  tmp_assign_.assign(max_dim_, -1);
  seen_rows_.assign(max_dim_, 0);
  seen_cols_.assign(max_dim_, 0);
  return Status::ok();
}

Status LinearAssignment::solve(const double* cost, std::size_t nr, std::size_t nc,
                               std::int32_t* row_to_col) noexcept {
  for (std::size_t r = 0; r < nr; ++r) row_to_col[r] = -1;
  if (nr == 0 || nc == 0) return Status::ok();
  if (nr * nc > max_elems_ || nr > max_dim_ || nc > max_dim_)
    return Status(StatusCode::kCapacityExceeded, "cost", "matrix larger than configured");
  for (std::size_t k = 0; k < nr * nc; ++k) {
    if (std::isnan(cost[k]) || cost[k] == -kInf)
      return Status::invalid("cost", "contains NaN or -inf");
  }
  if (nr <= nc) return solve_wide(cost, nr, nc, row_to_col);
  // More rows than columns: solve the transpose, then invert the assignment.
  for (std::size_t r = 0; r < nr; ++r)
    for (std::size_t c = 0; c < nc; ++c) transposed_[c * nr + r] = cost[r * nc + c];
  const Status s = solve_wide(transposed_.data(), nc, nr, tmp_assign_.data());
  if (!s.is_ok()) return s;
  for (std::size_t c = 0; c < nc; ++c)
    if (tmp_assign_[c] >= 0) row_to_col[tmp_assign_[c]] = static_cast<std::int32_t>(c);
  return Status::ok();
}

Status LinearAssignment::solve_wide(const double* cost, std::size_t nr, std::size_t nc,
                                    std::int32_t* row_to_col) noexcept {
  for (std::size_t i = 0; i < nr; ++i) {
    u_[i] = 0.0;
    col4row_[i] = -1;
  }
  for (std::size_t j = 0; j < nc; ++j) {
    v_[j] = 0.0;
    row4col_[j] = -1;
  }
  for (std::size_t cur_row = 0; cur_row < nr; ++cur_row) {
    // Dijkstra-like search for the shortest augmenting path from cur_row to a free column,
    // on reduced costs cost - u - v (all >= 0 by the dual invariant).
    std::size_t num_remaining = nc;
    for (std::size_t it = 0; it < nc; ++it) {
      // Filled in reverse so that ties resolve toward the lowest column index.
      remaining_[it] = static_cast<std::int32_t>(nc - 1 - it);
      shortest_[it] = kInf;
      seen_cols_[it] = 0;
      path_[it] = -1;
    }
    for (std::size_t i = 0; i < nr; ++i) seen_rows_[i] = 0;
    double min_val = 0.0;
    std::int32_t sink = -1;
    std::size_t i = cur_row;
    while (sink < 0) {
      seen_rows_[i] = 1;
      std::size_t best_it = nc;
      double lowest = kInf;
      const double* row = cost + i * nc;
      for (std::size_t it = 0; it < num_remaining; ++it) {
        const std::size_t j = static_cast<std::size_t>(remaining_[it]);
        const double r = min_val + row[j] - u_[i] - v_[j];
        if (r < shortest_[j]) {
          path_[j] = static_cast<std::int32_t>(i);
          shortest_[j] = r;
        }
        if (shortest_[j] < lowest || (shortest_[j] == lowest && row4col_[j] < 0)) {
          lowest = shortest_[j];
          best_it = it;
        }
      }
      if (best_it == nc || lowest == kInf) {
        for (std::size_t k = 0; k < nr; ++k) row_to_col[k] = -1;
        return Status::invalid("cost", "infeasible: a row has no finite assignment");
      }
      min_val = lowest;
      const std::size_t j = static_cast<std::size_t>(remaining_[best_it]);
      if (row4col_[j] < 0) {
        sink = static_cast<std::int32_t>(j);
      } else {
        i = static_cast<std::size_t>(row4col_[j]);
      }
      seen_cols_[j] = 1;
      remaining_[best_it] = remaining_[--num_remaining];
    }
    // Dual update keeps reduced costs non-negative and tight on the assignment.
    u_[cur_row] += min_val;
    for (std::size_t k = 0; k < nr; ++k) {
      if (seen_rows_[k] && k != cur_row)
        u_[k] += min_val - shortest_[static_cast<std::size_t>(col4row_[k])];
    }
    for (std::size_t j = 0; j < nc; ++j) {
      if (seen_cols_[j]) v_[j] -= min_val - shortest_[j];
    }
    // Augment along the path back to cur_row.
    std::int32_t j = sink;
    for (;;) {
      const std::int32_t r = path_[static_cast<std::size_t>(j)];
      row4col_[static_cast<std::size_t>(j)] = r;
      const std::int32_t prev = col4row_[static_cast<std::size_t>(r)];
      col4row_[static_cast<std::size_t>(r)] = j;
      j = prev;
      if (static_cast<std::size_t>(r) == cur_row) break;
    }
  }
  for (std::size_t k = 0; k < nr; ++k) row_to_col[k] = col4row_[k];
  return Status::ok();
}

}  // namespace fmcwtrack
