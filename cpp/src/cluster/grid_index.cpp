#include "fmcwtrack/cluster/grid_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fmcwtrack {
namespace {

constexpr double kMaxCell = 1073741824.0;  // 2^30

std::int32_t cell_coord(double v, double inv_cell) noexcept {
  double c = std::floor(v * inv_cell);
  if (c > kMaxCell) c = kMaxCell;
  if (c < -kMaxCell) c = -kMaxCell;
  return static_cast<std::int32_t>(c);
}

std::uint64_t pack(std::int32_t cx, std::int32_t cy) noexcept {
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
  if (max_points > (std::numeric_limits<std::uint32_t>::max() >> 3))
    return Status::invalid("max_plots", "too large (limit 2^29)");
  max_points_ = max_points;
  std::size_t slots = 16;
  while (slots < 2 * max_points) slots <<= 1;
  table_mask_ = slots - 1;
  slot_key_.assign(slots, 0);
  slot_cell_.assign(slots, 0);
  slot_stamp_.assign(slots, 0);
  stamp_ = 0;
  cell_key_.assign(max_points, 0);
  cell_start_.assign(max_points + 1, 0);
  neighbours_.assign(max_points * kNeighbourCells, 0);
  neighbour_count_.assign(max_points, 0);
  point_cell_.assign(max_points, 0);
  order_.assign(max_points, 0);
  position_.assign(max_points, 0);
  n_ = 0;
  num_cells_ = 0;
  return Status::ok();
}

std::uint32_t GridIndex::find_or_insert(std::uint64_t key) noexcept {
  std::uint64_t slot = mix(key) & table_mask_;
  while (slot_stamp_[slot] == stamp_) {
    if (slot_key_[slot] == key) return slot_cell_[slot];
    slot = (slot + 1) & table_mask_;
  }
  const auto cell = static_cast<std::uint32_t>(num_cells_++);
  slot_stamp_[slot] = stamp_;
  slot_key_[slot] = key;
  slot_cell_[slot] = cell;
  cell_key_[cell] = key;
  cell_start_[cell] = 0;
  return cell;
}

std::int64_t GridIndex::find(std::uint64_t key) const noexcept {
  std::uint64_t slot = mix(key) & table_mask_;
  while (slot_stamp_[slot] == stamp_) {
    if (slot_key_[slot] == key) return slot_cell_[slot];
    slot = (slot + 1) & table_mask_;
  }
  return -1;
}

bool GridIndex::build(const double* x, const double* y, std::size_t n, double cell_m) noexcept {
  n_ = 0;
  num_cells_ = 0;
  if (n > max_points_ || !(cell_m > 0.0) || !std::isfinite(cell_m)) return false;
  if (++stamp_ == 0) {  // wrapped: every slot would look occupied by an old build
    std::fill(slot_stamp_.begin(), slot_stamp_.end(), 0u);
    stamp_ = 1;
  }
  const double inv = 1.0 / cell_m;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = find_or_insert(pack(cell_coord(x[i], inv), cell_coord(y[i], inv)));
    point_cell_[i] = c;
    ++cell_start_[c];
  }
  // Counts -> exclusive prefix sums, then a stable scatter.
  std::uint32_t run = 0;
  for (std::size_t c = 0; c < num_cells_; ++c) {
    const std::uint32_t k = cell_start_[c];
    cell_start_[c] = run;
    run += k;
  }
  cell_start_[num_cells_] = run;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t pos = cell_start_[point_cell_[i]]++;
    order_[pos] = static_cast<std::uint32_t>(i);
    position_[i] = pos;
  }
  // The scatter advanced each start to the next cell's start: shift back.
  for (std::size_t c = num_cells_; c > 0; --c) cell_start_[c] = cell_start_[c - 1];
  cell_start_[0] = 0;

  for (std::size_t c = 0; c < num_cells_; ++c) {
    const std::uint64_t key = cell_key_[c];
    const auto cx = static_cast<std::int32_t>(static_cast<std::uint32_t>(key >> 32));
    const auto cy = static_cast<std::int32_t>(static_cast<std::uint32_t>(key & 0xffffffffULL));
    std::uint32_t* out = &neighbours_[c * kNeighbourCells];
    int count = 0;
    out[count++] = static_cast<std::uint32_t>(c);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if (dx == 0 && dy == 0) continue;
        const std::int64_t nx = static_cast<std::int64_t>(cx) + dx;
        const std::int64_t ny = static_cast<std::int64_t>(cy) + dy;
        if (nx > static_cast<std::int64_t>(kMaxCell) || nx < -static_cast<std::int64_t>(kMaxCell) ||
            ny > static_cast<std::int64_t>(kMaxCell) || ny < -static_cast<std::int64_t>(kMaxCell))
          continue;
        const std::int64_t found =
            find(pack(static_cast<std::int32_t>(nx), static_cast<std::int32_t>(ny)));
        if (found >= 0) out[count++] = static_cast<std::uint32_t>(found);
      }
    }
    neighbour_count_[c] = static_cast<std::uint8_t>(count);
  }
  n_ = n;
  return true;
}

}  // namespace fmcwtrack
