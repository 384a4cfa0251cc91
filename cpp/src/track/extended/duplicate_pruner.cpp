#include "fmcwtrack/track/extended/duplicate_pruner.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/track/motion_state.hpp"

namespace fmcwtrack {

using namespace state_index;

void DuplicatePruner::configure(std::size_t nt, const TrackerParams& p) {
  fragment_m_ = p.fragments.enabled ? p.fragments.margin_m : 0.0f;
  static_m_ = p.static_merge.enabled ? p.static_merge.margin_m : 0.0f;
  moving_m_ = p.moving_merge.enabled ? p.moving_merge.margin_m : 0.0f;
  on_ = p.duplicates.enabled && (fragment_m_ > 0.0f || static_m_ > 0.0f || moving_m_ > 0.0f);
  speed_ = p.duplicates.speed_mps;
  moving_tol_ = p.moving_merge.speed_mps;
  min_doppler_ = p.moving_merge.min_doppler_mps;
  max_hits_ = p.moving_merge.duplicate_max_hits;
  duplicate_.assign(nt, 0);
  keys_.assign(nt, KeyIndex{0.0f, 0});
  order_.assign(nt, 0);
  sorted_px_.assign(nt, 0.0f);
}

void DuplicatePruner::run(Span<const Track> tracks, Span<const std::uint8_t> is_static,
                          const EgoMotion* ego) noexcept {
  const std::size_t nt = tracks.size();
  for (std::size_t t = 0; t < nt; ++t) duplicate_[t] = 0;
  if (!on_ || nt < 2) return;
  for (std::size_t t = 0; t < nt; ++t)
    keys_[t] = KeyIndex{tracks[t].kf.state()(kPx), static_cast<std::int32_t>(t)};
  std::sort(keys_.begin(), keys_.begin() + static_cast<std::ptrdiff_t>(nt),
            [](const KeyIndex& a, const KeyIndex& b) {
              if (a.key != b.key) return a.key < b.key;
              return a.index < b.index;  // same order as ids: tracks are kept in id order
            });
  for (std::size_t k = 0; k < nt; ++k) {
    order_[k] = keys_[k].index;
    sorted_px_[k] = keys_[k].key;
  }
  const float v2 = speed_ * speed_;
  const float mf = fragment_m_;
  const float ms = std::max(mf, 0.5f * static_m_);
  const float mm = std::max(mf, 0.5f * moving_m_);
  const float m = std::max(ms, mm);  // bounds the sweep
  const float tol = moving_tol_;
  float reach = 0.0f;  // widest box half-extent in x: bounds the sweep
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& x = tracks[t].kf.state();
    reach = std::max(reach, std::max(x(kBxMax) - x(kPx), x(kPx) - x(kBxMin)));
  }
  // Doppler of its own: a static rail's jittery pieces show none.
  const auto doppler = [ego](const TrackState& x) {
    return std::fabs(radial_velocity(x(kVx), x(kVy), x(kPx), x(kPy)) -
                     static_radial_velocity(ego, x(kPx), x(kPy)));
  };
  for (std::size_t i = 0; i < nt; ++i) {
    const Track& a = tracks[i];
    if (a.status == TrackStatus::kTentative || duplicate_[i]) continue;
    const auto& xa = a.kf.state();
    auto it =
        order_.begin() +
        (std::lower_bound(sorted_px_.begin(), sorted_px_.begin() + static_cast<std::ptrdiff_t>(nt),
                          xa(kBxMin) - 2.0f * m - reach) -
         sorted_px_.begin());
    for (; it != order_.begin() + static_cast<std::ptrdiff_t>(nt); ++it) {
      const std::size_t j = static_cast<std::size_t>(*it);
      const auto& xb = tracks[j].kf.state();
      if (xb(kPx) > xa(kBxMax) + 2.0f * m + reach) break;
      if (j == i || tracks[j].id < a.id || duplicate_[j]) continue;
      if (distinct_motion(a, tracks[j])) continue;  // motion_state.hpp
      // Rigid-body duplicates: both moving, the younger one still young (two mature tracks moving
      // apart at the same radial velocity, e.g. two pedestrians crossing, stay two).
      const bool rigid =
          moving_m_ > 0.0f && a.moving && tracks[j].moving && tracks[j].hits < max_hits_;
      const float g = is_static[i] && is_static[j] ? ms : rigid ? mm : mf;
      if (g <= 0.0f) continue;
      // The two boxes, each grown by the margin, overlap.
      if (xb(kBxMin) - g > xa(kBxMax) + g || xb(kBxMax) + g < xa(kBxMin) - g) continue;
      if (xb(kByMin) - g > xa(kByMax) + g || xb(kByMax) + g < xa(kByMin) - g) continue;
      const float dvx = xb(kVx) - xa(kVx), dvy = xb(kVy) - xa(kVy);
      if (dvx * dvx + dvy * dvy < v2) {
        duplicate_[j] = 1;
      } else if (rigid) {
        // Each track's velocity gives the other's radial velocity (the radial part is measured;
        // the tangential part of a young track is not yet).
        const float ra = std::hypot(xa(kPx), xa(kPy)), rb = std::hypot(xb(kPx), xb(kPy));
        if (ra > 0.0f && rb > 0.0f) {
          const float at_b = (dvx * xb(kPx) + dvy * xb(kPy)) / rb;
          const float at_a = (dvx * xa(kPx) + dvy * xa(kPy)) / ra;
          if (std::fabs(at_b) < tol && std::fabs(at_a) < tol && doppler(xa) >= min_doppler_ &&
              doppler(xb) >= min_doppler_)
            duplicate_[j] = 1;
        }
      }
    }
  }
}

}  // namespace fmcwtrack
