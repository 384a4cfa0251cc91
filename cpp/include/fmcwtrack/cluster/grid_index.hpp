// GridIndex: a uniform grid over (x, y) for fixed-radius neighbour search in expected O(n).
//
// Points are binned into square cells (cx, cy) = floor(x / cell, y / cell); occupied cells are
// found through an open-addressing hash table keyed on (cx, cy), so memory is O(n) whatever the
// extent of the scene. Points are then counting-sorted by cell (stable: input order inside a
// cell), so each cell is a contiguous run [cell_begin, cell_end) of sorted positions, and each
// cell knows its up to 9 occupied neighbours (itself included). Every pair of points within
// `radius` of each other lies in the same or adjacent cells when cell >= radius: callers use
// cell = radius * (1 + kCellMargin), the margin absorbing rounding of x / cell at exact ties.
//
// Cell indices are clamped to +-2^30; clamping maps adjacent cells to adjacent or equal cells,
// so search stays exact for absurd coordinates (it only gets slower). Non-finite coordinates
// must be filtered out by the caller.
//
// configure() allocates for `max_points`; build() and the queries never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

class GridIndex {
 public:
  static constexpr double kCellMargin = 1e-6;
  static constexpr int kNeighbourCells = 9;

  [[nodiscard]] Status configure(std::size_t max_points);
  std::size_t max_points() const noexcept { return max_points_; }

  // Indexes points (x[i], y[i]), i < n <= max_points (else returns false and indexes nothing).
  // cell_m must be > 0 and finite.
  bool build(const double* x, const double* y, std::size_t n, double cell_m) noexcept;

  std::size_t num_points() const noexcept { return n_; }
  std::size_t num_cells() const noexcept { return num_cells_; }
  // Sorted position -> index of the point passed to build().
  const std::uint32_t* order() const noexcept { return order_.data(); }
  // Index of the point passed to build() -> sorted position.
  const std::uint32_t* position() const noexcept { return position_.data(); }
  std::uint32_t cell_of(std::uint32_t sorted_pos) const noexcept {
    return point_cell_[order_[sorted_pos]];
  }
  std::uint32_t cell_begin(std::uint32_t cell) const noexcept { return cell_start_[cell]; }
  std::uint32_t cell_end(std::uint32_t cell) const noexcept { return cell_start_[cell + 1]; }
  // The occupied cells among the 3x3 block centred on `cell` (itself first), and their number.
  const std::uint32_t* neighbour_cells(std::uint32_t cell, int* count) const noexcept {
    *count = static_cast<int>(neighbour_count_[cell]);
    return &neighbours_[static_cast<std::size_t>(cell) * kNeighbourCells];
  }

 private:
  std::uint32_t find_or_insert(std::uint64_t key) noexcept;
  std::int64_t find(std::uint64_t key) const noexcept;

  std::size_t max_points_ = 0;
  std::size_t n_ = 0;
  std::size_t num_cells_ = 0;
  std::uint64_t table_mask_ = 0;
  std::uint32_t stamp_ = 0;
  std::vector<std::uint64_t> slot_key_;
  std::vector<std::uint32_t> slot_cell_;
  std::vector<std::uint32_t> slot_stamp_;  // slot occupied this build iff == stamp_
  std::vector<std::uint64_t> cell_key_;    // per cell
  std::vector<std::uint32_t> cell_start_;  // per cell + 1 (prefix sums)
  std::vector<std::uint32_t> neighbours_;  // per cell * 9
  std::vector<std::uint8_t> neighbour_count_;
  std::vector<std::uint32_t> point_cell_;  // per input point
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> position_;
};

}  // namespace fmcwtrack
