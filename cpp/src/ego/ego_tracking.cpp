#include "fmcwtrack/ego/ego_tracking.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "fmcwtrack/ego/world_frame.hpp"

namespace fmcwtrack {

namespace {

bool is_static_radar(const EgoMotion& e) noexcept {
  return e.vx_mps == 0.0f && e.vy_mps == 0.0f && e.yaw_rate_rad_per_s == 0.0f;
}

bool is_identity(const Pose2& p) noexcept {
  return p.x_m == 0.0 && p.y_m == 0.0 && p.yaw_rad == 0.0;
}

}  // namespace

Status EgoTracking::configure(const Config& config, const Params& params) {
  if (config.max_clusters < 1) return Status::invalid("max_clusters", "must be >= 1");
  if (config.max_tracks < 1) return Status::invalid("max_tracks", "must be >= 1");
  FMCWTRACK_RETURN_IF_ERROR(params.validate());
  MovingTrackFlags::Config mc;
  mc.max_tracks = config.max_tracks;
  FMCWTRACK_RETURN_IF_ERROR(doppler_.configure(mc, params.moving));
  params_ = params;
  clusters_.reset_capacity(config.max_clusters);
  fraction_.reset_capacity(config.max_clusters);
  counts_.reset_capacity(config.max_clusters);
  moments_.reset_capacity(config.max_clusters);
  cluster_moving_.reset_capacity(config.max_clusters);
  ids_.reset_capacity(config.max_tracks);
  evidence_.reset_capacity(config.max_tracks);
  flags_.reset_capacity(config.max_tracks);
  configured_ = true;
  reset();
  return Status::ok();
}

void EgoTracking::reset() noexcept {
  doppler_.reset();
  world_ = true;
}

Status EgoTracking::prepare(const EgoFrame& ef, const ClusterFeatures* clusters, std::size_t n,
                            const ClusterFeatures** clusters_out,
                            const EgoMotion** ego_out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "EgoTracking", "not configured");
  if (clusters_out == nullptr || ego_out == nullptr) return Status::invalid("out", "null");
  if (n > 0 && clusters == nullptr) return Status::invalid("clusters", "null buffer");
  if (n > clusters_.capacity())
    return Status(StatusCode::kCapacityExceeded, "clusters", "more than max_clusters");
  clusters_.resize_within_capacity(n);
  world_ = params_.filter_frame == FilterFrame::kWorld;
  const bool identity = is_identity(ef.pose);
  const bool still = is_static_radar(ef.ego);
  for (std::size_t i = 0; i < n; ++i) {
    ClusterFeatures c = clusters[i];
    if (world_) {
      if (!identity) cluster_to_world(ef.pose, &c);
    } else if (!still) {
      // Back to the relative radial velocity the radar-frame state predicts: V_r = vr + V_static.
      const float r = std::hypot(c.px_m, c.py_m);
      if (r > 0.0f) c.vr_mps += -(ef.ego.vx_mps * (c.px_m / r) + ef.ego.vy_mps * (c.py_m / r));
    }
    clusters_[i] = c;
  }
  *clusters_out = clusters_.data();
  *ego_out = (world_ || still) ? nullptr : &ef.ego;
  return Status::ok();
}

Status EgoTracking::finish(const EgoFrame& ef, const Plot* plots, const std::int32_t* labels,
                           std::uint8_t* plot_moving, std::size_t n_plots, std::size_t n_clusters,
                           TrackFrame* tracks) noexcept {
  using namespace state_index;
  if (!configured_) return Status(StatusCode::kNotConfigured, "EgoTracking", "not configured");
  if (tracks == nullptr) return Status::invalid("tracks", "null");
  if (n_plots > 0 && (plots == nullptr || labels == nullptr || plot_moving == nullptr))
    return Status::invalid("labels", "null buffer");
  if (n_clusters > fraction_.capacity())
    return Status(StatusCode::kCapacityExceeded, "clusters", "more than max_clusters");
  const std::size_t nt = tracks->tracks.size();
  if (nt > ids_.capacity())
    return Status(StatusCode::kCapacityExceeded, "tracks", "more than max_tracks");

  const Pose2& pose = ef.pose;
  const EgoMotion& ego = ef.ego;
  const bool identity = is_identity(pose);
  const bool still = is_static_radar(ego);
  const float c = static_cast<float>(std::cos(pose.yaw_rad));
  const float s = static_cast<float>(std::sin(pose.yaw_rad));
  // Rotation world -> radar axes of the position and velocity blocks.
  Eigen::Matrix<float, kSize, kSize> t_wr = Eigen::Matrix<float, kSize, kSize>::Identity();
  t_wr(0, 0) = c;
  t_wr(0, 1) = s;
  t_wr(1, 0) = -s;
  t_wr(1, 1) = c;
  t_wr.block<2, 2>(2, 2) = t_wr.block<2, 2>(0, 0);

  for (std::size_t k = 0; k < nt; ++k) {
    TrackRecord& rec = tracks->tracks[k];
    float* x = rec.state;
    if (world_) {
      rec.world_x_m = x[kPx];
      rec.world_y_m = x[kPy];
      if (!identity) {
        float rx = 0.0f, ry = 0.0f, vx = 0.0f, vy = 0.0f;
        to_radar(pose, x[kPx], x[kPy], &rx, &ry);
        rotate_to_radar(pose, x[kVx], x[kVy], &vx, &vy);
        const Box b = box_to_radar(pose, Box{x[kBxMin], x[kBxMax], x[kByMin], x[kByMax]});
        x[kPx] = rx;
        x[kPy] = ry;
        x[kVx] = vx;
        x[kVy] = vy;
        x[kBxMin] = b.x_min_m;
        x[kBxMax] = b.x_max_m;
        x[kByMin] = b.y_min_m;
        x[kByMax] = b.y_max_m;
        if (pose.yaw_rad != 0.0) {
          Eigen::Map<Eigen::Matrix<float, kSize, kSize, Eigen::RowMajor>> p(rec.covariance);
          const Eigen::Matrix<float, kSize, kSize> rotated = t_wr * p * t_wr.transpose();
          p = rotated;
        }
      }
    } else {
      if (!identity) to_world(pose, x[kPx], x[kPy], &rec.world_x_m, &rec.world_y_m);
      if (!still) {
        // Relative rate in the radar frame -> velocity over the ground, radar axes.
        ground_velocity(&ego, x[kPx], x[kPy], x[kVx], x[kVy], &x[kVx], &x[kVy]);
      }
    }
  }

  // Per cluster: the fraction of eq. (12)-moving plots and the moments of moving_flag.hpp.
  fraction_.resize_within_capacity(n_clusters);
  counts_.resize_within_capacity(n_clusters);
  moments_.resize_within_capacity(n_clusters);
  cluster_moving_.resize_within_capacity(n_clusters);
  if (n_clusters > 0)
    moving_fraction_per_cluster(labels, plot_moving, n_plots, n_clusters, fraction_.data(),
                                counts_.data());
  for (std::size_t i = 0; i < n_clusters; ++i) moments_[i] = MovingEvidence{};
  const EgoCovariance cov = ef.ego_estimated ? ef.ego_covariance : EgoCovariance{};
  for (std::size_t i = 0; i < n_plots; ++i) {
    const std::int32_t l = labels[i];
    if (l < 0 || static_cast<std::size_t>(l) >= n_clusters) continue;
    const double r = std::hypot(static_cast<double>(plots[i].x_m), plots[i].y_m);
    if (!(r > 0.0) || !std::isfinite(plots[i].velocity_mps)) continue;
    MovingEvidence& m = moments_[static_cast<std::size_t>(l)];
    const double ux = plots[i].x_m / r;
    const double uy = plots[i].y_m / r;
    const double vr = plots[i].velocity_mps;
    m.sum_ux2 += ux * ux;
    m.sum_uy2 += uy * uy;
    m.sum_uxuy += ux * uy;
    m.sum_vr_ux += vr * ux;
    m.sum_vr_uy += vr * uy;
    // The Doppler power in excess of what the ego estimate's uncertainty explains: an ego
    // velocity error e shifts every compensated velocity by e.u, variance u^T P u (0 for an ego
    // motion given by the caller).
    const double ego_var = ux * ux * cov.xx + 2.0 * ux * uy * cov.xy + uy * uy * cov.yy;
    m.sum_vr2 += vr * vr - ego_var;
    m.sum_vr += vr;
    m.sum_ego_var += ego_var;
    m.count += 1;
  }
  ids_.resize_within_capacity(nt);
  evidence_.resize_within_capacity(nt);
  flags_.resize_within_capacity(nt);
  for (std::size_t k = 0; k < nt; ++k) {
    const TrackRecord& rec = tracks->tracks[k];
    ids_[k] = rec.id;
    MovingEvidence ev;
    if (rec.cluster >= 0 && static_cast<std::size_t>(rec.cluster) < n_clusters) {
      const auto ci = static_cast<std::size_t>(rec.cluster);
      ev = moments_[ci];
      ev.has_cluster = true;
      ev.doppler_valid = ef.ego_valid;
      ev.fraction = fraction_[ci];
      ev.vx_mps = rec.state[kVx];
      ev.vy_mps = rec.state[kVy];
      // The tracker's velocity covariance plus the ego estimate's (an ego velocity error is a
      // ground-velocity error of every track; 0 for an ego motion given by the caller).
      ev.cov_vxx = rec.covariance[kVx * kSize + kVx] + cov.xx;
      ev.cov_vxy = rec.covariance[kVx * kSize + kVy] + cov.xy;
      ev.cov_vyy = rec.covariance[kVy * kSize + kVy] + cov.yy;
    }
    evidence_[k] = ev;
  }
  FMCWTRACK_RETURN_IF_ERROR(doppler_.update(ids_.data(), evidence_.data(), nt, flags_.data()));
  const bool moving_radar =
      !still && std::hypot(ego.vx_mps, ego.vy_mps) >= params_.moving_min_ego_speed_mps;
  // Stage 2 of the plot classification (docs/ego.md): per cluster 0 = claimed by no track,
  // 1 = matched to a tentative track only, 2 = to a confirmed track, 3 = to a confirmed moving
  // track. Plots of 0 and 1 (no confirmed track vouches for them) may be claimed by proximity.
  for (std::size_t i = 0; i < n_clusters; ++i) cluster_moving_[i] = 0;
  bool any_moving = false;
  for (std::size_t k = 0; k < nt; ++k) {
    TrackRecord& rec = tracks->tracks[k];
    if (moving_radar) rec.moving = flags_[k] != 0;
    const bool confirmed_moving = rec.moving && rec.status != TrackStatus::kTentative;
    any_moving = any_moving || confirmed_moving;
    if (rec.cluster >= 0 && static_cast<std::size_t>(rec.cluster) < n_clusters) {
      std::uint8_t& cm = cluster_moving_[static_cast<std::size_t>(rec.cluster)];
      const std::uint8_t here = confirmed_moving                        ? 3
                                : rec.status != TrackStatus::kTentative ? 2
                                                                        : 1;
      cm = std::max(cm, here);
    }
  }
  const float margin = params_.claim_margin_m;
  for (std::size_t i = 0; i < n_plots; ++i) {
    const std::int32_t l = labels[i];
    const bool in_cluster = l >= 0 && static_cast<std::size_t>(l) < n_clusters;
    const std::uint8_t cm = in_cluster ? cluster_moving_[static_cast<std::size_t>(l)] : 0;
    if (cm == 3) {
      plot_moving[i] = 1;
    } else if (cm <= 1 && margin >= 0.0f && any_moving && !plot_moving[i]) {
      // A plot no track claims, near a confirmed moving track's box: a part of that mover the
      // clustering left out (a limb, a single weak plot) or a fragment the tracker merged.
      const float px = plots[i].x_m;
      const float py = plots[i].y_m;
      if (!(std::isfinite(px) && std::isfinite(py))) continue;
      for (std::size_t k = 0; k < nt; ++k) {
        const TrackRecord& rec = tracks->tracks[k];
        if (!rec.moving || rec.status == TrackStatus::kTentative) continue;
        const float* x = rec.state;
        const float dx = std::max(std::max(x[kBxMin] - px, px - x[kBxMax]), 0.0f);
        const float dy = std::max(std::max(x[kByMin] - py, py - x[kByMax]), 0.0f);
        if (dx * dx + dy * dy <= margin * margin) {
          plot_moving[i] = 1;
          break;
        }
      }
    }
  }
  return Status::ok();
}

}  // namespace fmcwtrack
