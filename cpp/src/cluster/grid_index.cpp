#include "fmcwtrack/cluster/grid_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fmcwtrack {
namespace {

constexpr double kMaxCell = 1073741824.0;  // 2^30

double cell_coord(double v, double inv_cell) noexcept {
  const double c = std::floor(v * inv_cell);
  return c > kMaxCell ? kMaxCell : (c < -kMaxCell ? -kMaxCell : c);
}

std::uint64_t pack(std::int64_t cx, std::int64_t cy) noexcept {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) |
         static_cast<std::uint64_t>(static_cast<std::uint32_t>(cy));
}

std::uint64_t mix(std::uint64_t k) noexcept {  // splitmix64 finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return k;
}

}  // namespace

Status GridIndex::configure(std::size_t max_points) {
  if (max_points == 0) return Status::invalid("max_plots", "must be >= 1");
  if (max_points > (std::size_t{1} << 28)) return Status::invalid("max_plots", "must be <= 2^28");
  max_points_ = max_points;
  std::size_t slots = 16;
  while (slots < 2 * max_points) slots <<= 1;
  table_mask_ = slots - 1;
  slot_key_.assign(slots, 0);
  slot_cell_.assign(slots, 0);
  slot_stamp_.assign(slots, 0);
  stamp_ = 0;
  dense_capacity_ = 4 * max_points + 1024;
  cell_key_.assign(max_points, 0);
  neighbours_.assign(max_points * kMaxRuns, 0);
  neighbour_count_.assign(max_points, 0);
  cell_start_.assign(std::max(dense_capacity_, max_points) + 1, 0);
  point_cell_.assign(max_points, 0);
  sorted_cell_.assign(max_points, 0);
  order_.assign(max_points, 0);
  position_.assign(max_points, 0);
  n_ = 0;
  return Status::ok();
}

bool GridIndex::build(const Plot* points, std::size_t n, double cell_m) noexcept {
  n_ = 0;
  if (n > max_points_ || !(cell_m > 0.0) || !std::isfinite(cell_m)) return false;
  const double inv = 1.0 / cell_m;
  dense_ = build_dense(points, n, inv);
  if (!dense_) build_hashed(points, n, inv);
  n_ = n;
  return true;
}

// Stable counting sort of the points by point_cell_, given counts in cell_start_[0, cells).
void GridIndex::sort_by_cell(std::size_t n, std::size_t num_cells) noexcept {
  std::uint32_t run = 0;
  for (std::size_t c = 0; c < num_cells; ++c) {
    const std::uint32_t k = cell_start_[c];
    cell_start_[c] = run;
    run += k;
  }
  cell_start_[num_cells] = run;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = point_cell_[i];
    const std::uint32_t pos = cell_start_[c]++;
    order_[pos] = static_cast<std::uint32_t>(i);
    position_[i] = pos;
    sorted_cell_[pos] = c;
  }
  // The scatter advanced each start to the next cell's start: shift back.
  for (std::size_t c = num_cells; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;
}

bool GridIndex::build_dense(const Plot* points, std::size_t n, double inv) noexcept {
  if (n == 0) {
    ncx_ = 3;
    return true;
  }
  double x0 = points[0].x_m, x1 = x0, y0 = points[0].y_m, y1 = y0;
  for (std::size_t i = 1; i < n; ++i) {
    const double xi = points[i].x_m, yi = points[i].y_m;
    x0 = std::min(x0, xi);
    x1 = std::max(x1, xi);
    y0 = std::min(y0, yi);
    y1 = std::max(y1, yi);
  }
  // One empty cell of padding on every side, so the 3x3 block never leaves the grid.
  const double cx0 = cell_coord(x0, inv) - 1.0, cy0 = cell_coord(y0, inv) - 1.0;
  const double ncx = cell_coord(x1, inv) - cx0 + 2.0;
  const double ncy = cell_coord(y1, inv) - cy0 + 2.0;
  const double limit =
      std::min(static_cast<double>(dense_capacity_), 4.0 * static_cast<double>(n) + 1024.0);
  if (ncx * ncy > limit) return false;
  ncx_ = static_cast<std::size_t>(ncx);
  const std::size_t cells = ncx_ * static_cast<std::size_t>(ncy);
  std::fill(cell_start_.begin(), cell_start_.begin() + static_cast<std::ptrdiff_t>(cells) + 1, 0u);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::size_t>(cell_coord(points[i].x_m, inv) - cx0);
    const auto cy = static_cast<std::size_t>(cell_coord(points[i].y_m, inv) - cy0);
    const auto c = static_cast<std::uint32_t>(cy * ncx_ + cx);
    point_cell_[i] = c;
    ++cell_start_[c];
  }
  sort_by_cell(n, cells);
  return true;
}

std::uint32_t GridIndex::find_or_insert(std::uint64_t key) noexcept {
  auto slot = static_cast<std::size_t>(mix(key) & table_mask_);  // < table size
  while (slot_stamp_[slot] == stamp_) {
    if (slot_key_[slot] == key) return slot_cell_[slot];
    slot = static_cast<std::size_t>((slot + 1) & table_mask_);
  }
  const auto cell = static_cast<std::uint32_t>(num_hashed_cells_++);
  slot_stamp_[slot] = stamp_;
  slot_key_[slot] = key;
  slot_cell_[slot] = cell;
  cell_key_[cell] = key;
  cell_start_[cell] = 0;
  return cell;
}

std::int64_t GridIndex::find(std::uint64_t key) const noexcept {
  auto slot = static_cast<std::size_t>(mix(key) & table_mask_);  // < table size
  while (slot_stamp_[slot] == stamp_) {
    if (slot_key_[slot] == key) return slot_cell_[slot];
    slot = static_cast<std::size_t>((slot + 1) & table_mask_);
  }
  return -1;
}

void GridIndex::build_hashed(const Plot* points, std::size_t n, double inv) noexcept {
  if (++stamp_ == 0) {  // wrapped: every slot would look occupied by an old build
    std::fill(slot_stamp_.begin(), slot_stamp_.end(), 0u);
    stamp_ = 1;
  }
  num_hashed_cells_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::int64_t>(cell_coord(points[i].x_m, inv));
    const auto cy = static_cast<std::int64_t>(cell_coord(points[i].y_m, inv));
    const std::uint32_t c = find_or_insert(pack(cx, cy));
    point_cell_[i] = c;
    ++cell_start_[c];
  }
  const std::size_t cells = num_hashed_cells_;
  sort_by_cell(n, cells);
  const auto max_cell = static_cast<std::int64_t>(kMaxCell);
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint64_t key = cell_key_[c];
    const auto cx = static_cast<std::int64_t>(static_cast<std::int32_t>(key >> 32));
    const auto cy = static_cast<std::int64_t>(static_cast<std::int32_t>(key & 0xffffffffULL));
    std::uint32_t* out = &neighbours_[c * kMaxRuns];
    int count = 0;
    out[count++] = static_cast<std::uint32_t>(c);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const std::int64_t nx = cx + dx, ny = cy + dy;
        if ((dx == 0 && dy == 0) || nx > max_cell || nx < -max_cell || ny > max_cell ||
            ny < -max_cell)
          continue;
        const std::int64_t found = find(pack(nx, ny));
        if (found >= 0) out[count++] = static_cast<std::uint32_t>(found);
      }
    }
    neighbour_count_[c] = static_cast<std::uint8_t>(count);
  }
}

}  // namespace fmcwtrack
