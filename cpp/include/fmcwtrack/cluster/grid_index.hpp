// GridIndex: a uniform grid over (x, y) for fixed-radius neighbour search in expected O(n).
//
// Points are binned into square cells (cx, cy) = floor(x / cell, y / cell) and counting-sorted
// by cell (stable: input order inside a cell), so each cell is a contiguous run of sorted
// positions. Every pair of points within `radius` lies in the same or adjacent cells when
// cell >= radius; callers use cell = radius * (1 + kCellMargin), the margin absorbing the
// rounding of x / cell at exact ties.
//
// Two layouts, chosen per build:
// - dense (the usual case): when the padded bounding box of the frame has at most
//   4 n + 1024 cells, cells are numbered row-major over it. The 3 cells of one row are then
//   adjacent, so a point's 3x3 neighbourhood is 3 contiguous runs of the sorted points, read
//   with no hashing and good cache locality;
// - hashed (wide, sparse scenes, e.g. an outlier km away): occupied cells are found through an
//   open-addressing hash table keyed on (cx, cy), so memory stays O(n) whatever the extent; a
//   neighbourhood is up to 9 runs.
// Cell indices are clamped to +-2^30; clamping maps adjacent cells to adjacent or equal cells,
// so the search stays exact for absurd coordinates (only slower). Non-finite coordinates must
// be filtered out by the caller.
//
// configure() allocates for `max_points`; build() and the queries never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

class GridIndex {
 public:
  static constexpr double kCellMargin = 1e-6;
  static constexpr int kMaxRuns = 9;

  [[nodiscard]] Status configure(std::size_t max_points);
  std::size_t max_points() const noexcept { return max_points_; }

  // Indexes the positions (x_m, y_m) of points[i], i < n <= max_points (else returns false and
  // indexes nothing). cell_m must be > 0 and finite.
  bool build(const Plot* points, std::size_t n, double cell_m) noexcept;

  std::size_t num_points() const noexcept { return n_; }
  bool dense() const noexcept { return dense_; }
  // Sorted position -> index of the point passed to build(), and back.
  const std::uint32_t* order() const noexcept { return order_.data(); }
  const std::uint32_t* position() const noexcept { return position_.data(); }

  // Runs [begin[k], end[k]) of sorted positions that together hold every point of the 3x3
  // cells around the point at sorted position s (and possibly a few more); returns their
  // number (<= kMaxRuns).
  int neighbour_runs(std::uint32_t s, std::uint32_t* begin, std::uint32_t* end) const noexcept {
    const std::uint32_t c = sorted_cell_[s];
    if (dense_) {
      const std::uint32_t* st = cell_start_.data();
      const std::size_t rows[3] = {c, c - ncx_, c + ncx_};  // own row first
      for (int k = 0; k < 3; ++k) {
        begin[k] = st[rows[k] - 1];
        end[k] = st[rows[k] + 2];
      }
      return 3;
    }
    const int count = neighbour_count_[c];
    const std::uint32_t* cells = &neighbours_[static_cast<std::size_t>(c) * kMaxRuns];
    for (int k = 0; k < count; ++k) {
      begin[k] = cell_start_[cells[k]];
      end[k] = cell_start_[cells[k] + 1];
    }
    return count;
  }

 private:
  bool build_dense(const Plot* points, std::size_t n, double inv) noexcept;
  void build_hashed(const Plot* points, std::size_t n, double inv) noexcept;
  void sort_by_cell(std::size_t n, std::size_t num_cells) noexcept;
  std::uint32_t find_or_insert(std::uint64_t key) noexcept;
  std::int64_t find(std::uint64_t key) const noexcept;

  std::size_t max_points_ = 0;
  std::size_t n_ = 0;
  bool dense_ = false;
  std::size_t ncx_ = 0;  // dense: cells per row (padded)
  std::size_t dense_capacity_ = 0;
  std::uint64_t table_mask_ = 0;
  std::uint32_t stamp_ = 0;
  std::size_t num_hashed_cells_ = 0;
  std::vector<std::uint64_t> slot_key_;
  std::vector<std::uint32_t> slot_cell_;
  std::vector<std::uint32_t> slot_stamp_;  // slot occupied this build iff == stamp_
  std::vector<std::uint64_t> cell_key_;    // hashed: per cell
  std::vector<std::uint32_t> neighbours_;  // hashed: per cell * 9
  std::vector<std::uint8_t> neighbour_count_;
  std::vector<std::uint32_t> cell_start_;  // per cell + 1 (prefix sums)
  std::vector<std::uint32_t> point_cell_;  // per input point
  std::vector<std::uint32_t> sorted_cell_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> position_;
};

}  // namespace fmcwtrack
