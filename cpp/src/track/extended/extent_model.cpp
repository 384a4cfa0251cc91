#include "fmcwtrack/track/extended/extent_model.hpp"

#include <algorithm>
#include <cmath>

namespace fmcwtrack {

using namespace state_index;

void ExtentModel::configure(std::size_t max_tracks, const TrackerParams& p) {
  box_weight_ = p.box_centre.enabled ? p.box_centre.weight : 0.0f;
  memory_s_ = p.extent_memory.enabled ? p.extent_memory.memory_s : 0.0f;
  match_min_area_ = p.extent_match.enabled ? p.extent_match.min_area_m2 : 0.0f;
  match_min_speed_ = p.extent_match.min_speed_mps;
  match_anchor_speed_ = p.extent_match.anchor_speed_mps;
  keep_ = 0.0f;
  reads_.assign(max_tracks, 0);
}

void ExtentModel::begin_frame(float dt_s) noexcept {
  keep_ = memory_s_ > 0.0f ? std::exp(-dt_s / memory_s_) : 0.0f;
}

void ExtentModel::prepare_track(std::size_t t, const Track& track,
                                const ClusterFeatures& p) noexcept {
  // None for a small box or a slow mover (a track that spans a pedestrian and a post beside it
  // would keep matching both); the radar-side completion; and for a fast track also the one
  // toward the prediction (crossing at broadside, a piece of a car's side may be any part of it).
  const auto& x = track.kf.state();
  const float area = (p.bx_max_m - p.bx_min_m) * (p.by_max_m - p.by_min_m);
  const float speed2 = x(kVx) * x(kVx) + x(kVy) * x(kVy);
  const float vmin = match_min_speed_;
  const float va = match_anchor_speed_;
  const bool slow_mover = track.moving && speed2 < vmin * vmin;
  std::uint8_t reads = 0;
  if (!slow_mover && match_min_area_ > 0.0f && area >= match_min_area_)
    reads = va > 0.0f && speed2 >= va * va ? 2 : 1;
  reads_[t] = reads;
}

void ExtentModel::complete(const ClusterFeatures& p, ClusterFeatures* m,
                           bool toward_prediction) const noexcept {
  const float ex = keep_ * (p.bx_max_m - p.bx_min_m), ey = keep_ * (p.by_max_m - p.by_min_m);
  if (toward_prediction && m->bx_max_m - m->bx_min_m < ex) {
    // Along x toward the predicted box: the extended box keeps the measured one inside it and
    // lies as near the predicted box as it can.
    const float lo = std::min(std::max(p.bx_min_m, m->bx_max_m - ex), m->bx_min_m);
    m->bx_min_m = lo;
    m->bx_max_m = lo + ex;
  } else if (m->bx_max_m - m->bx_min_m < ex) {
    if (m->bx_max_m + m->bx_min_m >= 0.0f) {
      m->bx_max_m = m->bx_min_m + ex;
    } else {
      m->bx_min_m = m->bx_max_m - ex;
    }
  }
  if (m->by_max_m - m->by_min_m < ey) {
    if (m->by_max_m + m->by_min_m >= 0.0f) {
      m->by_max_m = m->by_min_m + ey;
    } else {
      m->by_min_m = m->by_max_m - ey;
    }
  }
  m->area_m2 = (m->bx_max_m - m->bx_min_m) * (m->by_max_m - m->by_min_m);
  centre(m);
}

}  // namespace fmcwtrack
