// TrackFrame: the tracker's output for one frame, in caller-owned, preallocated storage.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/track/track.hpp"
#include "fmcwtrack/track/tracker_params.hpp"

namespace fmcwtrack {

struct TrackRecord {
  std::uint64_t id = 0;  // unique for the tracker's life
  TrackStatus status = TrackStatus::kTentative;
  bool moving = false;
  MotionState motion = MotionState::kStatic;
  float state[state_index::kSize] = {};  // [Px, Py, Vx, Vy, BXmax, BXmin, BYmax, BYmin]
  float covariance[state_index::kSize * state_index::kSize] = {};  // row-major P
  float world_x_m = 0.0f;  // centroid in the world frame (= radar frame for a static radar)
  float world_y_m = 0.0f;
  float amplitude_db = 0.0f;  // smoothed
  std::int32_t age = 0;
  std::int32_t hits = 0;
  std::int32_t misses = 0;
  std::int32_t cluster = -1;  // index of the cluster matched this frame, or -1
};

struct TrackerStats {
  std::size_t clusters_in = 0;
  std::size_t clusters_ignored = 0;   // beyond max_clusters
  std::size_t candidate_pairs = 0;    // (track, cluster) pairs inside the gates
  std::size_t components = 0;         // independent assignment problems solved
  std::size_t largest_component = 0;  // rows * cols of the largest one
  std::size_t matched = 0;
  std::size_t born = 0;
  std::size_t births_dropped = 0;  // new tracks not created because max_tracks was reached
  std::size_t deleted = 0;
  std::size_t filter_failures = 0;     // updates rejected by the Kalman filter (track coasts)
  std::size_t fragments_merged = 0;    // clusters merged into a matched track's measurement
  std::size_t duplicates_removed = 0;  // tracks removed as duplicates of an older track
};

// Why a cluster or a track was (not) matched this frame.
enum class MatchReason : std::uint8_t {
  kMatched = 0,
  kNoCandidate = 1,      // nothing inside the gates (a cluster then seeds a track)
  kLostConflict = 2,     // had candidates, but the global assignment gave them to others
  kBirthSuppressed = 3,  // cluster: unmatched but inside a track's gate, so it seeded nothing
  kCapacity = 4,         // cluster: would seed a track but max_tracks was reached, or ignored
  kMergedFragment = 5,   // cluster: merged into a matched track's measurement (a fragment)
};

// Similarity split by term, dense over (predicted track row, cluster), filled only when the
// tracker was configured with diagnostics. For the GNN associator, `total` holds
// gnn_gate_chi2 - d^2 and the terms are the weighted-similarity terms for reference.
struct TrackDiagnostics {
  std::size_t rows = 0;  // tracks present before births, in `row_ids` order
  std::size_t cols = 0;  // clusters
  std::vector<std::uint64_t> row_ids;
  std::vector<float> distance, velocity, area, overlap, amplitude, total;  // rows x cols
  std::vector<std::uint8_t> gated;                                         // rows x cols
  std::vector<MatchReason> track_reason;                                   // per row
  std::vector<MatchReason> cluster_reason;                                 // per cluster
};

struct TrackFrame {
  double time_s = 0.0;
  BoundedVector<TrackRecord> tracks;  // every live track, ordered by id
  TrackerStats stats;
  TrackDiagnostics diagnostics;

  // Allocates for `capacity` (call once, before step()).
  void configure(const TrackerCapacity& capacity);
};

}  // namespace fmcwtrack
