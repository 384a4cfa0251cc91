#include "fmcwtrack/track/track_manager.hpp"

#include <bitset>
#include <cmath>

namespace fmcwtrack {

int TrackManager::window_hits(const Track& t) const noexcept {
  const std::uint32_t mask =
      p_.confirm_window >= 32 ? 0xFFFFFFFFu : ((1u << p_.confirm_window) - 1u);
  return static_cast<int>(std::bitset<32>(t.hit_history & mask).count());
}

void TrackManager::on_hit(Track* t) const noexcept {
  t->hit_history = (t->hit_history << 1) | 1u;
  t->hits += 1;
  t->misses = 0;
  t->age += 1;
  if (t->status == TrackStatus::kTentative) {
    if (window_hits(*t) >= p_.confirm_hits) t->status = TrackStatus::kConfirmed;
  } else {
    t->status = TrackStatus::kConfirmed;
  }
}

void TrackManager::on_miss(Track* t) const noexcept {
  t->hit_history <<= 1;
  t->misses += 1;
  t->age += 1;
  if (t->status == TrackStatus::kConfirmed) t->status = TrackStatus::kCoasting;
}

bool TrackManager::should_delete(const Track& t, double time_s, float coast_s,
                                 bool hidden) const noexcept {
  // Time stamps are sums of frame periods: equal within this count as equal.
  constexpr double kTimeTolerance_s = 1e-6;
  const auto& x = t.kf.state();
  if (!in_fov(x(state_index::kPx), x(state_index::kPy))) return true;
  if (t.status == TrackStatus::kTentative) {
    if (time_s - t.birth_time_s > static_cast<double>(p_.confirm_max_s)) return true;
    // It can still be confirmed only if the frames left in its first N can bring M hits.
    const int left = p_.confirm_window - t.age;
    return window_hits(t) + (left > 0 ? left : 0) < p_.confirm_hits;
  }
  if (t.misses == 0) return false;
  const double unmatched_s = time_s - t.last_centroid.time_s;
  if (hidden) return unmatched_s > static_cast<double>(merged_coast_s_);
  return unmatched_s >= static_cast<double>(coast_s) - kTimeTolerance_s;
}

bool TrackManager::in_fov(float x_m, float y_m) const noexcept {
  const float r2 = x_m * x_m + y_m * y_m;
  if (r2 < p_.fov_min_range_m * p_.fov_min_range_m || r2 > p_.fov_max_range_m * p_.fov_max_range_m)
    return false;
  // |atan2(x, y)| <= az_max  <=>  y >= r cos(az_max), for az_max in (0, pi].
  return y_m >= std::sqrt(r2) * cos_max_azimuth_;
}

void TrackManager::update_moving(Track* t, float vx_mps, float vy_mps) const noexcept {
  const float speed = std::sqrt(vx_mps * vx_mps + vy_mps * vy_mps);
  if (t->moving) {
    if (speed < p_.moving_speed_mps - p_.moving_hysteresis_mps) t->moving = false;
    return;
  }
  if (!(speed > p_.moving_speed_mps)) return;
  const float k = p_.moving_significance;
  if (k > 0.0f) {
    // Variance of the speed estimate: the velocity covariance projected on the velocity
    // direction. speed > k * sigma, compared squared (no sqrt of a possibly tiny variance).
    using namespace state_index;
    const auto& P = t->kf.covariance();
    const float ux = vx_mps / speed, uy = vy_mps / speed;
    const float var = ux * ux * P(kVx, kVx) + 2.0f * ux * uy * P(kVx, kVy) + uy * uy * P(kVy, kVy);
    if (!(speed * speed > k * k * var)) return;
  }
  t->moving = true;
}

}  // namespace fmcwtrack
