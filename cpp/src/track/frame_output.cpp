#include "fmcwtrack/track/frame_output.hpp"

#include <cmath>

namespace fmcwtrack {

using namespace state_index;

void TrackFrame::configure(const TrackerCapacity& capacity) {
  tracks.reset_capacity(capacity.max_tracks);
  const std::size_t cells = capacity.diagnostics ? capacity.max_tracks * capacity.max_clusters : 0;
  diagnostics = TrackDiagnostics();
  diagnostics.row_ids.assign(capacity.diagnostics ? capacity.max_tracks : 0, 0);
  for (auto* v : {&diagnostics.distance, &diagnostics.velocity, &diagnostics.area,
                  &diagnostics.overlap, &diagnostics.amplitude, &diagnostics.total})
    v->assign(cells, 0.0f);
  diagnostics.gated.assign(cells, 0);
  diagnostics.track_reason.assign(capacity.diagnostics ? capacity.max_tracks : 0,
                                  MatchReason::kNoCandidate);
  diagnostics.cluster_reason.assign(capacity.diagnostics ? capacity.max_clusters : 0,
                                    MatchReason::kNoCandidate);
}

void emit_tracks(const BoundedVector<Track>& tracks, const Pose2& pose, bool motion_states,
                 TrackFrame* out) noexcept {
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  out->tracks.resize_within_capacity(tracks.size());
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const Track& tr = tracks[k];
    TrackRecord& rec = out->tracks[k];
    rec.id = tr.id;
    rec.status = tr.status;
    rec.moving = tr.moving;
    rec.motion =
        motion_states ? tr.motion : (tr.moving ? MotionState::kMoving : MotionState::kStatic);
    const auto& x = tr.kf.state();
    Eigen::Map<TrackState>(rec.state) = x;
    // P is symmetric, so its column-major storage is also its row-major one.
    Eigen::Map<TrackCov>(rec.covariance) = tr.kf.covariance();
    rec.world_x_m = static_cast<float>(pose.x_m + cy * x(kPx) - sy * x(kPy));
    rec.world_y_m = static_cast<float>(pose.y_m + sy * x(kPx) + cy * x(kPy));
    rec.amplitude_db = tr.amplitude_db;
    rec.age = tr.age;
    rec.hits = tr.hits;
    rec.misses = tr.misses;
    rec.cluster = tr.cluster;
  }
}

}  // namespace fmcwtrack
