// Optimal rectangular linear assignment: the shortest-augmenting-path form of Jonker-Volgenant
// (as described by Crouse, "On implementing 2D rectangular assignment algorithms", 2016), the
// same problem scipy.optimize.linear_sum_assignment solves. For an nr x nc cost matrix it assigns
// min(nr, nc) rows to distinct columns with the least total cost, in O(nr^2 nc) for nr <= nc.
// The workspace is sized once by configure(); solve() is noexcept and never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

class LinearAssignment {
 public:
  // Capacity for matrices up to max_rows x max_cols (either orientation). Allocates.
  Status configure(std::size_t max_rows, std::size_t max_cols);

  // cost: row-major nr x nc, finite (+inf marks a forbidden pair). row_to_col[r] receives the
  // column of row r, or -1 when the row is unassigned (nr > nc). Returns kInvalidArgument for
  // NaN/-inf costs or an infeasible problem (a row with no finite path), kCapacityExceeded when
  // the matrix is larger than configured. On failure row_to_col is filled with -1.
  Status solve(const double* cost, std::size_t nr, std::size_t nc,
               std::int32_t* row_to_col) noexcept;

 private:
  // Solves with nr <= nc on a row-major matrix; row_to_col has nr entries.
  Status solve_wide(const double* cost, std::size_t nr, std::size_t nc,
                    std::int32_t* row_to_col) noexcept;

  std::size_t max_elems_ = 0;
  std::size_t max_dim_ = 0;
  std::vector<double> transposed_;
  std::vector<double> u_, v_, shortest_;
  std::vector<std::int32_t> path_, col4row_, row4col_, remaining_, tmp_assign_;
  std::vector<std::uint8_t> seen_rows_, seen_cols_;
};

}  // namespace fmcwtrack
