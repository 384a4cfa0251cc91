#include "fmcwtrack/track/extended/duplicate_pruner.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"
#include "fmcwtrack/track/extended/extent_model.hpp"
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
  const StaticExtentRule& se = p.static_extent;
  extent_on_ = p.duplicates.enabled && se.enabled && se.max_length_m > 0.0f;
  on_ = on_ || extent_on_;
  extent_gap_ = se.gap_m;
  extent_min_len_ = se.min_length_m;
  extent_line_ = se.line_width_m;
  extent_doppler_ = se.doppler_mps;
  for (int k = 0; k < kHeadings; ++k) {
    const double th = 0.5 * kPi * k / (kHeadings - 1);
    const double c = std::cos(th), s = std::sin(th);
    prior_w_[static_cast<std::size_t>(k)] =
        static_cast<float>(se.max_width_m * c + se.max_length_m * s);
    prior_h_[static_cast<std::size_t>(k)] =
        static_cast<float>(se.max_width_m * s + se.max_length_m * c);
  }
  duplicate_.assign(nt, 0);
  keys_.assign(nt, KeyIndex{0.0f, 0});
  order_.assign(nt, 0);
  sorted_px_.assign(nt, 0.0f);
}

bool DuplicatePruner::fits_prior(float w, float h) const noexcept {
  for (int k = 0; k < kHeadings; ++k)
    if (w <= prior_w_[static_cast<std::size_t>(k)] && h <= prior_h_[static_cast<std::size_t>(k)])
      return true;
  return false;
}

DuplicatePruner::StaticPair DuplicatePruner::judge_static(const TrackState& a,
                                                          const TrackState& b) const noexcept {
  const float wa = a(kBxMax) - a(kBxMin), ha = a(kByMax) - a(kByMin);
  const float wb = b(kBxMax) - b(kBxMin), hb = b(kByMax) - b(kByMin);
  const float la = std::max(wa, ha), lb = std::max(wb, hb);
  const float len = extent_min_len_;
  // Sections of a line (a rail, a fence): both narrow, at least one of them long.
  if (std::min(wa, ha) <= extent_line_ && std::min(wb, hb) <= extent_line_ &&
      std::max(la, lb) >= len)
    return StaticPair::kLine;
  if (la < len && lb < len) return StaticPair::kTwo;  // two small objects (a pedestrian, a post)
  // The gap between the two boxes, per axis (negative when they overlap).
  const float gx = std::max(b(kBxMin) - a(kBxMax), a(kBxMin) - b(kBxMax));
  const float gy = std::max(b(kByMin) - a(kByMax), a(kByMin) - b(kByMax));
  if (gx > extent_gap_ || gy > extent_gap_) return StaticPair::kTwo;
  const float w = std::max(a(kBxMax), b(kBxMax)) - std::min(a(kBxMin), b(kBxMin));
  const float h = std::max(a(kByMax), b(kByMax)) - std::min(a(kByMin), b(kByMin));
  return fits_prior(w, h) ? StaticPair::kOneObject : StaticPair::kTwo;
}

std::size_t DuplicatePruner::static_loser(const Track& a, std::size_t i, const Track& b,
                                          std::size_t j) const noexcept {
  // A track that is not extended (a car's corner) is a part of the extended one and goes, even
  // when it is the older; of two extended tracks the one with fewer hits (less evidence) goes,
  // at equal hits the younger.
  const auto length = [](const TrackState& x) {
    return std::max(x(kBxMax) - x(kBxMin), x(kByMax) - x(kByMin));
  };
  const bool ea = length(a.kf.state()) >= extent_min_len_;
  const bool eb = length(b.kf.state()) >= extent_min_len_;
  if (ea != eb) return ea ? j : i;
  return a.hits < b.hits ? i : j;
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
  const float m = std::max(std::max(ms, mm), extent_on_ ? 0.5f * extent_gap_ : 0.0f);  // sweep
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
    const bool a_static = extent_on_ && static_track(a, ego, extent_doppler_);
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
      if (a_static && static_track(tracks[j], ego, extent_doppler_)) {
        // Static extent: the size prior decides.
        const StaticPair verdict = judge_static(xa, xb);
        if (verdict == StaticPair::kOneObject) {
          const std::size_t loser = static_loser(a, i, tracks[j], j);
          duplicate_[loser] = 1;
          if (loser == i) break;
          continue;
        }
        if (verdict == StaticPair::kTwo) continue;
      }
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
