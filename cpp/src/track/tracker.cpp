#include "fmcwtrack/track/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace fmcwtrack {

using namespace state_index;

namespace {

bool finite_features(const ClusterFeatures& c) noexcept {
  return std::isfinite(c.px_m) && std::isfinite(c.py_m) && std::isfinite(c.vr_mps) &&
         std::isfinite(c.area_m2) && std::isfinite(c.amplitude_db) && std::isfinite(c.bx_max_m) &&
         std::isfinite(c.bx_min_m) && std::isfinite(c.by_max_m) && std::isfinite(c.by_min_m) &&
         std::isfinite(c.range_m) && std::isfinite(c.azimuth_rad);
}

}  // namespace

Status Tracker::configure(const TrackerCapacity& capacity, const TrackerParams& params) {
  configured_ = false;
  FMCWTRACK_RETURN_IF_ERROR(capacity.validate());
  FMCWTRACK_RETURN_IF_ERROR(params.validate());
  capacity_ = capacity;
  params_ = params;
  const std::size_t nt = capacity.max_tracks, nc = capacity.max_clusters;
  FMCWTRACK_RETURN_IF_ERROR(association_.configure(capacity, params));
  filter_.configure(params);
  motion_.configure(params);
  extent_.configure(nt, params);
  index_.configure(nc);
  fragments_.configure(capacity, params);
  merged_coast_.configure(nt, params);
  birth_exclusion_.configure(nc, params);
  duplicates_.configure(nt, params);
  manager_.configure(params);
  initiator_.configure(nc);
  tracks_.reset_capacity(nt);
  predicted_.assign(nt, ClusterFeatures());
  clusters_.assign(nc, ClusterFeatures());
  configured_ = true;
  reset();
  return Status::ok();
}

void Tracker::reset() noexcept {
  tracks_.clear();
  have_time_ = false;
  last_time_s_ = 0.0;
  pose_ = Pose2{};
}

Status Tracker::step(const ClusterFeatures* clusters, std::size_t n, double time_s,
                     const EgoMotion* ego, TrackFrame* out) noexcept {
  FMCWTRACK_RETURN_IF_ERROR(check_input(clusters, n, time_s, ego, out));
  nc_ = std::min(n, capacity_.max_clusters);
  out->stats = TrackerStats();
  out->stats.clusters_in = n;
  out->stats.clusters_ignored = n - nc_;
  out->time_s = time_s;
  StageLaps laps(clock_, timings_);
  // From here on the tracker sees each cluster at its measurement point (box centre rule).
  for (std::size_t i = 0; i < nc_; ++i) {
    clusters_[i] = clusters[i];
    extent_.centre(&clusters_[i]);
  }
  const double dt = have_time_ ? time_s - last_time_s_ : 0.0;
  if (ego != nullptr && dt > 0.0) pose_ = integrate_twist(pose_, *ego, dt);
  pose_cos_ = std::cos(pose_.yaw_rad);
  pose_sin_ = std::sin(pose_.yaw_rad);

  predict(dt, ego, &out->stats);  // Algorithm 2 steps 1-2
  laps.mark(StageId::kPredict);
  associate(nc_, out);       // steps 3-4
  refine(ego, &out->stats);  // extended objects: the matched tracks' measurements
  laps.mark(StageId::kAssociate);
  update(time_s, ego, &out->stats);  // steps 5-10
  laps.mark(StageId::kUpdate);
  manage(time_s, ego, out);  // deletions, births
  emit_tracks(tracks_, pose_, params_.motion.enabled, out);
  have_time_ = true;
  last_time_s_ = time_s;
  laps.mark(StageId::kManage);
  return Status::ok();
}

void Tracker::predict(double dt, const EgoMotion* ego, TrackerStats* stats) noexcept {
  const float dtf = static_cast<float>(dt);
  nt_ = tracks_.size();
  filter_.begin_frame(dt);
  if (dt > 0.0) {
    motion_.begin_frame(dtf);
    filter_.predict({tracks_.data(), nt_}, dtf, motion_, stats);
  }
  extent_.begin_frame(dtf);
  association_.begin(nt_, nc_);
  for (std::size_t t = 0; t < nt_; ++t) {
    predicted_[t] = FilterStage::predicted_features(tracks_[t]);
    fragments_.prepare_track(t, tracks_[t], ego);
    extent_.prepare_track(t, tracks_[t], predicted_[t]);
    association_.prepare_track(t, tracks_[t], predicted_[t]);
  }
}

void Tracker::associate(std::size_t nc, TrackFrame* out) noexcept {
  index_.build(clusters_.data(), nc);
  association_.associate(tracks(), predicted(), index_, clusters_.data(), extent_, &out->stats);
  if (capacity_.diagnostics)
    association_.fill_diagnostics(tracks(), predicted(), clusters_.data(), nc, extent_,
                                  &out->diagnostics);
}

void Tracker::refine(const EgoMotion* ego, TrackerStats* stats) noexcept {
  fragments_.run(tracks(), predicted(), association_.track_match(), association_.cluster_match(),
                 index_, clusters_.data(), extent_, ego, stats);
}

void Tracker::update(double time_s, const EgoMotion* ego, TrackerStats* stats) noexcept {
  const Span<const std::int32_t> match = association_.track_match();
  const Span<const ClusterFeatures> merged = fragments_.merged(nt_);
  for (std::size_t t = 0; t < nt_; ++t) {
    Track& tr = tracks_[t];
    tr.cluster = match[t];
    bool hit = false;
    if (match[t] >= 0) {
      ClusterFeatures m = merged[t];
      extent_.remember(predicted_[t], &m);
      hit = filter_.update(m, time_s, &tr, stats);
    }
    if (hit) {
      manager_.on_hit(&tr);
    } else {
      manager_.on_miss(&tr);
    }
  }
  // The moving flag from the ground speed, then the motion state.
  for (std::size_t t = 0; t < nt_; ++t) {
    const auto& x = tracks_[t].kf.state();
    float vx = 0.0f, vy = 0.0f;
    ground_velocity(ego, x(kPx), x(kPy), x(kVx), x(kVy), &vx, &vy);
    manager_.update_moving(&tracks_[t], vx, vy);
    float wx = 0.0f, wy = 0.0f;
    world_xy(tracks_[t], &wx, &wy);
    motion_.update(&tracks_[t], wx, wy);
  }
}

void Tracker::world_xy(const Track& t, float* wx, float* wy) const noexcept {
  const auto& x = t.kf.state();
  *wx = static_cast<float>(pose_.x_m + pose_cos_ * x(kPx) - pose_sin_ * x(kPy));
  *wy = static_cast<float>(pose_.y_m + pose_sin_ * x(kPx) + pose_cos_ * x(kPy));
}

void Tracker::manage(double time_s, const EgoMotion* ego, TrackFrame* out) noexcept {
  TrackerStats& stats = out->stats;
  const Span<const std::int32_t> match = association_.track_match();
  merged_coast_.run(tracks(), predicted(), match, fragments_.merged(nt_));
  birth_exclusion_.run(predicted(), match, index_);
  duplicates_.run(tracks(), fragments_.static_flags(nt_), ego);
  for (std::size_t t = 0; t < nt_; ++t) {
    if (match[t] >= 0) continue;
    if (motion_.stop_if_merged(&tracks_[t], predicted_[t], index_, association_.cluster_match(),
                               {tracks_.data(), nt_}, time_s)) {
      float wx = 0.0f, wy = 0.0f;
      world_xy(tracks_[t], &wx, &wy);
      motion_.on_stop(&tracks_[t], wx, wy);
    }
    motion_.mark_occupied(&tracks_[t], predicted_[t], index_, time_s);
  }
  // Deletions, keeping the id order.
  std::size_t w = 0;
  for (std::size_t t = 0; t < nt_; ++t) {
    if (duplicates_.duplicate(t)) {
      stats.duplicates_removed++;
      stats.deleted++;
      continue;
    }
    if (manager_.should_delete(tracks_[t], time_s, motion_.coast_s(tracks_[t]),
                               merged_coast_.hidden(t))) {
      stats.deleted++;
      continue;
    }
    if (w != t) tracks_[w] = tracks_[t];
    ++w;
  }
  tracks_.truncate(w);
  // Births: the clusters no track took, claimed or kept out.
  initiator_.clear();
  const Span<const std::int32_t> owner = association_.cluster_match();
  for (std::size_t c = 0; c < nc_; ++c)
    if (owner[c] < 0 && !birth_exclusion_.excluded(c) && !fragments_.is_fragment(c) &&
        !fragments_.held_out(c))
      initiator_.add(c);
  initiator_.spawn(clusters_.data(), time_s, manager_, filter_, &tracks_, &next_id_, &stats);
  for (std::size_t t = w; t < tracks_.size(); ++t) {
    float wx = 0.0f, wy = 0.0f;
    world_xy(tracks_[t], &wx, &wy);
    motion_.on_birth(&tracks_[t], wx, wy);
  }
  if (capacity_.diagnostics) emit_diagnostics(&out->diagnostics);
}

void Tracker::emit_diagnostics(TrackDiagnostics* d) const noexcept {
  const Span<const std::int32_t> owner = association_.cluster_match();
  for (std::size_t c = 0; c < nc_; ++c)
    d->cluster_reason[c] = owner[c] >= 0               ? MatchReason::kMatched
                           : fragments_.is_fragment(c) ? MatchReason::kMergedFragment
                           : birth_exclusion_.excluded(c) || fragments_.held_out(c)
                               ? MatchReason::kBirthSuppressed
                           : association_.cluster_gated(c) ? MatchReason::kLostConflict
                                                           : MatchReason::kNoCandidate;
  for (const std::int32_t c : initiator_.tried()) {
    bool born = false;
    for (const Track& tr : tracks_)
      if (tr.age == 1 && tr.cluster == c) born = true;
    if (!born) d->cluster_reason[static_cast<std::size_t>(c)] = MatchReason::kCapacity;
  }
}

Status Tracker::check_input(const ClusterFeatures* clusters, std::size_t n, double time_s,
                            const EgoMotion* ego, const TrackFrame* out) const noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "tracker", "configure() first");
  if (out == nullptr || out->tracks.capacity() < capacity_.max_tracks)
    return Status(StatusCode::kIoError, "out", "TrackFrame not configured for this capacity");
  if (capacity_.diagnostics &&
      (out->diagnostics.total.size() < capacity_.max_tracks * capacity_.max_clusters ||
       out->diagnostics.cluster_reason.size() < capacity_.max_clusters))
    return Status(StatusCode::kIoError, "out", "TrackFrame not configured for diagnostics");
  if (!std::isfinite(time_s)) return Status::invalid("time_s", "frame time is not finite");
  if (have_time_ && !(time_s > last_time_s_))
    return Status::invalid("time_s", "not after the previous frame's time (non-monotonic)");
  if (n > 0 && clusters == nullptr) return Status::invalid("clusters", "null with n > 0");
  if (ego != nullptr && !(std::isfinite(ego->vx_mps) && std::isfinite(ego->vy_mps) &&
                          std::isfinite(ego->yaw_rate_rad_per_s)))
    return Status::invalid("ego", "non-finite ego motion");
  const std::size_t nc = std::min(n, capacity_.max_clusters);
  for (std::size_t i = 0; i < nc; ++i)
    if (!finite_features(clusters[i]))
      return Status::invalid("clusters", "non-finite cluster feature");
  return Status::ok();
}

}  // namespace fmcwtrack
