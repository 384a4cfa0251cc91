#include "fmcwtrack/ego/moving_flag.hpp"

#include <algorithm>
#include <cmath>

namespace fmcwtrack {

namespace {

bool in_unit(float v) { return v > 0.0f && v <= 1.0f; }

}  // namespace

Status MovingTrackFlags::configure(const Config& config, const Params& params) {
  if (config.max_tracks < 1) return Status::invalid("max_tracks", "must be >= 1");
  if (!in_unit(params.moving_alpha)) return Status::invalid("moving_alpha", "must be in (0, 1]");
  if (!in_unit(params.moving_on_fraction))
    return Status::invalid("moving_on_fraction", "must be in (0, 1]");
  if (!(params.moving_off_fraction >= 0.0f &&
        params.moving_off_fraction < params.moving_on_fraction))
    return Status::invalid("moving_off_fraction", "must be in [0, moving_on_fraction)");
  if (!in_unit(params.moving_velocity_alpha))
    return Status::invalid("moving_velocity_alpha", "must be in (0, 1]");
  if (!(std::isfinite(params.moving_ground_speed_mps) && params.moving_ground_speed_mps >= 0.0f))
    return Status::invalid("moving_speed_mps", "must be finite and >= 0");
  if (!(std::isfinite(params.doppler_sigma_mps) && params.doppler_sigma_mps > 0.0f))
    return Status::invalid("doppler_sigma_mps", "must be finite and > 0");
  if (!(params.doppler_veto >= 0.0f)) return Status::invalid("doppler_veto", "must be >= 0");
  if (!(params.doppler_veto_moving >= params.doppler_veto))
    return Status::invalid("doppler_veto_moving", "must be >= doppler_veto");
  if (!in_unit(params.activity_alpha))
    return Status::invalid("activity_alpha", "must be in (0, 1]");
  if (!(std::isfinite(params.moving_velocity_significance) &&
        params.moving_velocity_significance >= 0.0f))
    return Status::invalid("moving_velocity_significance", "must be finite and >= 0");
  if (params.activity_min_plots < 0) return Status::invalid("activity_min_plots", "must be >= 0");
  if (!(std::isfinite(params.activity_rms_mps) && params.activity_rms_mps >= 0.0f))
    return Status::invalid("activity_rms_mps", "must be finite and >= 0");
  if (!in_unit(params.doppler_mean_alpha))
    return Status::invalid("doppler_mean_alpha", "must be in (0, 1]");
  if (!(std::isfinite(params.doppler_mean_significance) &&
        params.doppler_mean_significance >= 0.0f))
    return Status::invalid("doppler_mean_significance", "must be finite and >= 0");
  if (!(std::isfinite(params.doppler_mean_min_mps) && params.doppler_mean_min_mps >= 0.0f))
    return Status::invalid("doppler_mean_min_mps", "must be finite and >= 0");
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

Status MovingTrackFlags::update(const std::uint64_t* ids, const MovingEvidence* evidence,
                                std::size_t n, std::uint8_t* flags) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "MovingTrackFlags", "not configured");
  if (n > a_.capacity())
    return Status(StatusCode::kCapacityExceeded, "ids", "more than max_tracks");
  if (n > 0 && (ids == nullptr || evidence == nullptr || flags == nullptr))
    return Status::invalid("ids", "null buffer");
  for (std::size_t i = 0; i < n; ++i) {
    const MovingEvidence& ev = evidence[i];
    if (ev.has_cluster &&
        !(std::isfinite(ev.fraction) && std::isfinite(ev.vx_mps) && std::isfinite(ev.vy_mps) &&
          std::isfinite(ev.sum_vr2) && std::isfinite(ev.sum_vr) && std::isfinite(ev.sum_ego_var) &&
          std::isfinite(ev.sum_vr_ux) && std::isfinite(ev.sum_vr_uy) && std::isfinite(ev.cov_vxx) &&
          std::isfinite(ev.cov_vxy) && std::isfinite(ev.cov_vyy)))
      return Status::invalid("evidence", "non-finite");
    if (i > 0 && !(ids[i] > ids[i - 1])) return Status::invalid("ids", "not strictly increasing");
  }
  const BoundedVector<Entry>& cur = use_a_ ? a_ : b_;
  BoundedVector<Entry>& next = use_a_ ? b_ : a_;
  next.clear();
  const Params& p = params_;
  const double inv_s2 =
      1.0 / (static_cast<double>(p.doppler_sigma_mps) * static_cast<double>(p.doppler_sigma_mps));
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (j < cur.size() && cur[j].id < ids[i]) ++j;
    const MovingEvidence& ev = evidence[i];
    Entry e;
    const bool known = j < cur.size() && cur[j].id == ids[i];
    if (known) e = cur[j];
    e.id = ids[i];
    if (ev.has_cluster) {
      const float mean_vr2 =
          ev.count > 0
              ? static_cast<float>(std::max(ev.sum_vr2, 0.0) / static_cast<double>(ev.count))
              : 0.0f;
      if (known) {
        e.vx += p.moving_velocity_alpha * (ev.vx_mps - e.vx);
        e.vy += p.moving_velocity_alpha * (ev.vy_mps - e.vy);
        e.activity += p.activity_alpha * (mean_vr2 - e.activity);
      } else {
        e.vx = ev.vx_mps;
        e.vy = ev.vy_mps;
        e.activity = mean_vr2;
      }
      const double vx = e.vx;
      const double vy = e.vy;
      const double d = (vx * vx * ev.sum_ux2 + 2.0 * vx * vy * ev.sum_uxuy + vy * vy * ev.sum_uy2 -
                        2.0 * (vx * ev.sum_vr_ux + vy * ev.sum_vr_uy)) *
                       (ev.count > 0 && ev.doppler_valid
                            ? 1.0 / (1.0 / inv_s2 +
                                     std::max(ev.sum_ego_var, 0.0) / static_cast<double>(ev.count))
                            : inv_s2);
      bool fast = std::hypot(e.vx, e.vy) > p.moving_ground_speed_mps;
      if (fast && p.moving_velocity_significance > 0.0f) {
        // The smoothed velocity must be significant under the tracker's own velocity
        // covariance: a new track's velocity is still the filter's guess.
        const double a = ev.cov_vxx, b = ev.cov_vxy, c = ev.cov_vyy;
        const double det = a * c - b * b;
        if (det > 0.0) {
          const double m2 = (c * vx * vx - 2.0 * b * vx * vy + a * vy * vy) / det;
          fast = m2 >= static_cast<double>(p.moving_velocity_significance);
        }
      }
      // Hysteresis on the veto as on the score: a track already moving loses its speed
      // evidence only at the larger doppler_veto_moving (a biased ego estimate at the end of a
      // drive shifts every compensated velocity and made D pass 4 for a crossing pedestrian).
      const bool consistent =
          d < static_cast<double>(e.flag ? p.doppler_veto_moving : p.doppler_veto);
      if (e.plots < (1 << 30)) e.plots += std::max<std::int32_t>(ev.count, 0);
      // An RMS over fewer than activity_min_plots plots is too noisy to count (a new post
      // track's single first plot at 2.7 sigma_v would make it "active" for ten frames while
      // its velocity still converges).
      const bool active = (e.plots >= p.activity_min_plots &&
                           e.activity > p.activity_rms_mps * p.activity_rms_mps) ||
                          (p.activity_latch && e.flag != 0);
      const float g = (fast && consistent && active) ? 1.0f : 0.0f;
      const float f = std::min(std::max(ev.fraction, 0.0f), 1.0f);
      // h: the decayed mean of the compensated Doppler over the track's life. Under "static"
      // each vr_i is noise of sigma doppler_sigma_mps, plus an ego-velocity error common to all
      // plots (variance u^T P_ego u, which no averaging removes): var(S) = sigma^2 sum w_i^2 +
      // (sum w_i)^2 mean(u^T P_ego u).
      const double keep = 1.0 - static_cast<double>(p.doppler_mean_alpha);
      const double n_plots =
          ev.doppler_valid ? static_cast<double>(std::max<std::int32_t>(ev.count, 0)) : 0.0;
      const double sum_vr = ev.doppler_valid ? ev.sum_vr : 0.0;
      const double sum_ego_var = ev.doppler_valid ? ev.sum_ego_var : 0.0;
      if (known) {
        e.msum = keep * e.msum + sum_vr;
        e.mw = keep * e.mw + n_plots;
        e.mw2 = keep * keep * e.mw2 + n_plots;
        e.mvar = keep * e.mvar + sum_ego_var;
      } else {
        e.msum = sum_vr;
        e.mw = n_plots;
        e.mw2 = n_plots;
        e.mvar = sum_ego_var;
      }
      float h = 0.0f;
      if (p.doppler_mean_significance > 0.0f && e.plots >= p.activity_min_plots && e.mw > 0.0) {
        const double mean = e.msum / e.mw;
        const double var_s = e.mw2 / inv_s2 + e.mw * std::max(e.mvar, 0.0);
        if (std::fabs(mean) >= static_cast<double>(p.doppler_mean_min_mps) && var_s > 0.0 &&
            e.msum * e.msum >= static_cast<double>(p.doppler_mean_significance) * var_s)
          h = 1.0f;
      }
      const float e_now = std::max(std::max(f, g), h);
      e.score += p.moving_alpha * (e_now - e.score);
      if (!e.flag && e.score >= p.moving_on_fraction) e.flag = 1;
      if (e.flag && e.score <= p.moving_off_fraction) e.flag = 0;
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
