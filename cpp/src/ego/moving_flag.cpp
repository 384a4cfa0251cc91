#include "fmcwtrack/ego/moving_flag.hpp"

#include <cmath>

namespace fmcwtrack {

Status MovingTrackFlags::configure(const Config& config, const Params& params) {
  if (config.max_tracks < 1) return Status::invalid("max_tracks", "must be >= 1");
  if (!(params.alpha > 0.0f && params.alpha <= 1.0f))
    return Status::invalid("moving_alpha", "must be in (0, 1]");
  if (!(params.on_fraction > 0.0f && params.on_fraction <= 1.0f))
    return Status::invalid("moving_on_fraction", "must be in (0, 1]");
  if (!(params.off_fraction >= 0.0f && params.off_fraction < params.on_fraction))
    return Status::invalid("moving_off_fraction", "must be in [0, moving_on_fraction)");
  params_ = params;
  a_.reset_capacity(config.max_tracks);
  b_.reset_capacity(config.max_tracks);
  configured_ = true;
  reset();
  return Status::ok();
}

void MovingTrackFlags::reset() noexcept {
  a_.clear();
  b_.clear();
  use_a_ = true;
}

float MovingTrackFlags::score(std::uint64_t id) const noexcept {
  const BoundedVector<Entry>& cur = use_a_ ? a_ : b_;
  for (const Entry& e : cur)
    if (e.id == id) return e.score;
  return -1.0f;
}

Status MovingTrackFlags::update(const std::uint64_t* ids, const float* evidence, std::size_t n,
                                std::uint8_t* flags) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "MovingTrackFlags", "not configured");
  if (n > a_.capacity())
    return Status(StatusCode::kCapacityExceeded, "ids", "more than max_tracks");
  if (n > 0 && (ids == nullptr || evidence == nullptr || flags == nullptr))
    return Status::invalid("ids", "null buffer");
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(evidence[i])) return Status::invalid("evidence", "NaN");
    if (i > 0 && !(ids[i] > ids[i - 1])) return Status::invalid("ids", "not strictly increasing");
  }
  const BoundedVector<Entry>& cur = use_a_ ? a_ : b_;
  BoundedVector<Entry>& next = use_a_ ? b_ : a_;
  next.clear();
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (j < cur.size() && cur[j].id < ids[i]) ++j;
    Entry e;
    e.id = ids[i];
    const float ev = evidence[i] > 1.0f ? 1.0f : evidence[i];
    if (j < cur.size() && cur[j].id == ids[i]) {
      e = cur[j];
      if (ev >= 0.0f) {
        e.score += params_.alpha * (ev - e.score);
        if (!e.flag && e.score >= params_.on_fraction) e.flag = 1;
        if (e.flag && e.score <= params_.off_fraction) e.flag = 0;
      }
    } else {
      e.score = ev >= 0.0f ? ev : 0.0f;
      e.flag = e.score >= params_.on_fraction ? 1 : 0;
    }
    next.push_back(e);
    flags[i] = e.flag;
  }
  use_a_ = !use_a_;
  return Status::ok();
}

void moving_fraction_per_cluster(const std::int32_t* labels, const std::uint8_t* moving,
                                 std::size_t n, std::size_t n_clusters, float* fraction,
                                 std::int32_t* counts) noexcept {
  for (std::size_t c = 0; c < n_clusters; ++c) {
    fraction[c] = 0.0f;
    counts[c] = 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t l = labels[i];
    if (l < 0 || static_cast<std::size_t>(l) >= n_clusters) continue;
    counts[l] += 1;
    if (moving[i]) fraction[l] += 1.0f;
  }
  for (std::size_t c = 0; c < n_clusters; ++c)
    if (counts[c] > 0) fraction[c] /= static_cast<float>(counts[c]);
}

}  // namespace fmcwtrack
