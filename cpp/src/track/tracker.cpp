#include "fmcwtrack/track/tracker.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

using namespace state_index;

namespace {

constexpr std::size_t kMaxElements = std::size_t{1} << 26;  // max_tracks * max_clusters bound

bool finite_features(const ClusterFeatures& c) noexcept {
  return std::isfinite(c.px_m) && std::isfinite(c.py_m) && std::isfinite(c.vr_mps) &&
         std::isfinite(c.area_m2) && std::isfinite(c.amplitude_db) && std::isfinite(c.bx_max_m) &&
         std::isfinite(c.bx_min_m) && std::isfinite(c.by_max_m) && std::isfinite(c.by_min_m) &&
         std::isfinite(c.range_m) && std::isfinite(c.azimuth_rad);
}

// A total order on cluster contents, so that births do not depend on the input order.
bool feature_less(const ClusterFeatures& a, const ClusterFeatures& b) noexcept {
  if (a.px_m != b.px_m) return a.px_m < b.px_m;
  if (a.py_m != b.py_m) return a.py_m < b.py_m;
  if (a.vr_mps != b.vr_mps) return a.vr_mps < b.vr_mps;
  if (a.amplitude_db != b.amplitude_db) return a.amplitude_db < b.amplitude_db;
  if (a.area_m2 != b.area_m2) return a.area_m2 < b.area_m2;
  if (a.bx_max_m != b.bx_max_m) return a.bx_max_m < b.bx_max_m;
  if (a.bx_min_m != b.bx_min_m) return a.bx_min_m < b.bx_min_m;
  if (a.by_max_m != b.by_max_m) return a.by_max_m < b.by_max_m;
  if (a.by_min_m != b.by_min_m) return a.by_min_m < b.by_min_m;
  return a.count < b.count;
}

// Adds cluster `c` to the merged measurement `m`: count-weighted means, union of the boxes.
void merge_features(const ClusterFeatures& c, ClusterFeatures* m) noexcept {
  const float w1 = static_cast<float>(m->count > 0 ? m->count : 1);
  const float w2 = static_cast<float>(c.count > 0 ? c.count : 1);
  const float inv = 1.0f / (w1 + w2);
  m->px_m = (w1 * m->px_m + w2 * c.px_m) * inv;
  m->py_m = (w1 * m->py_m + w2 * c.py_m) * inv;
  m->vr_mps = (w1 * m->vr_mps + w2 * c.vr_mps) * inv;
  m->amplitude_db = (w1 * m->amplitude_db + w2 * c.amplitude_db) * inv;
  m->bx_max_m = std::max(m->bx_max_m, c.bx_max_m);
  m->bx_min_m = std::min(m->bx_min_m, c.bx_min_m);
  m->by_max_m = std::max(m->by_max_m, c.by_max_m);
  m->by_min_m = std::min(m->by_min_m, c.by_min_m);
  m->area_m2 = (m->bx_max_m - m->bx_min_m) * (m->by_max_m - m->by_min_m);
  m->count = static_cast<std::int32_t>(w1 + w2);
}

// The position the tracker measures: (1 - w) * plot mean + w * box centre (box_centre_weight).
void apply_box_centre(float w, ClusterFeatures* c) noexcept {
  if (w <= 0.0f) return;
  const float bx = 0.5f * (c->bx_max_m + c->bx_min_m), by = 0.5f * (c->by_max_m + c->by_min_m);
  c->px_m += w * (bx - c->px_m);
  c->py_m += w * (by - c->py_m);
}

// Consecutive laps of one step: mark(id) adds the ticks since the previous mark (or the start)
// to timings->ticks[id]. Off (no clock read) when the clock has no tick source or no table.
class StageLaps {
 public:
  StageLaps(const StageClock& clock, StageTimings* timings) noexcept
      : clock_(clock.enabled() && timings != nullptr ? &clock : nullptr),
        timings_(timings),
        last_(clock_ != nullptr ? clock_->now(clock_->context) : 0) {}
  void mark(StageId id) noexcept {
    if (clock_ == nullptr) return;
    const std::uint64_t now = clock_->now(clock_->context);
    const std::size_t i = static_cast<std::size_t>(id);
    timings_->ticks[i] += now - last_;
    timings_->calls[i] += 1;
    last_ = now;
  }

 private:
  const StageClock* clock_;
  StageTimings* timings_;
  std::uint64_t last_;
};

// fragment_of_ of a cluster a moving track held out (not merged, seeds no track).
constexpr std::int32_t kHeldOut = -2;

// Radial velocity (v . u_r) of a point at (x, y) moving at (vx, vy); 0 at the origin.
float radial_velocity(float vx, float vy, float x, float y) noexcept {
  const float r = std::sqrt(x * x + y * y);
  return r > 0.0f ? (vx * x + vy * y) / r : 0.0f;
}

// Radial velocity, relative to the radar, of a static point at (x, y): -(v_ego + omega x p) . u_r
// (0 for a static radar).
float static_radial_velocity(const EgoMotion* ego, float x, float y) noexcept {
  if (ego == nullptr) return 0.0f;
  return radial_velocity(-(ego->vx_mps - ego->yaw_rate_rad_per_s * y),
                         -(ego->vy_mps + ego->yaw_rate_rad_per_s * x), x, y);
}

}  // namespace

// Extent memory (extent_memory_s): a measured box smaller along an axis than `keep` times the
// predicted one is extended to that size on its far side from the radar (the hidden side).
void Tracker::apply_extent_memory(const ClusterFeatures& p, float keep, ClusterFeatures* m,
                                  bool toward_prediction) const noexcept {
  const float ex = keep * (p.bx_max_m - p.bx_min_m), ey = keep * (p.by_max_m - p.by_min_m);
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
  apply_box_centre(params_.box_centre_weight, m);
}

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

Status Tracker::configure(const TrackerCapacity& capacity, const TrackerParams& params) {
  configured_ = false;
  if (capacity.max_tracks < 1) return Status::invalid("max_tracks", "must be >= 1");
  if (capacity.max_clusters < 1) return Status::invalid("max_clusters", "must be >= 1");
  // Division, not a product: no overflow with a 32-bit size_t.
  if (capacity.max_tracks > 65536 || capacity.max_clusters > 65536 ||
      capacity.max_tracks > kMaxElements / capacity.max_clusters)
    return Status::invalid("max_tracks", "max_tracks * max_clusters exceeds 2^26");
  FMCWTRACK_RETURN_IF_ERROR(params.validate());
  capacity_ = capacity;
  params_ = params;
  sim_.w_distance = params.w_distance;
  sim_.w_velocity = params.w_velocity;
  sim_.w_area = params.w_area;
  sim_.w_overlap = params.w_overlap;
  sim_.w_amplitude = params.w_amplitude;
  sim_.d_thres_m = params.d_thres_m;
  sim_.v_thres_mps = params.v_thres_mps;
  sim_.area_thres_m2 = params.area_thres_m2;
  sim_.containment_weight = params.containment_weight;
  sim_.containment_min_area_m2 = params.containment_min_area_m2;
  noise_.pos_sigma_m = params.meas_pos_sigma_m;
  noise_.vr_sigma_mps = params.meas_vr_sigma_mps;
  noise_.box_sigma_m = params.meas_box_sigma_m;
  noise_.tangential_prior_sigma_mps = params.tangential_prior_sigma_mps;
  noise_.xi = params.xi;
  noise_.azimuth_sigma_rad = params.meas_azimuth_sigma_rad;
  manager_.configure(params);

  const std::size_t nt = capacity.max_tracks, nc = capacity.max_clusters;
  FMCWTRACK_RETURN_IF_ERROR(solver_.configure(nt, nc));
  tracks_.reset_capacity(nt);
  predicted_.assign(nt, ClusterFeatures());
  gnn_s_.assign(3 * nt, 0.0f);
  search_radius_.assign(nt, 0.0f);
  order_.assign(nc, 0);
  pairs_.reset_capacity(nt * nc);
  uf_parent_.assign(nt + nc, 0);
  comp_start_.assign(nt + nc + 1, 0);
  comp_count_.assign(nt + nc, 0);
  comp_nodes_.assign(nt + nc, 0);
  local_index_.assign(nt + nc, 0);
  comp_rows_.assign(nt, 0);
  comp_cols_.assign(nc, 0);
  comp_assign_.assign(nt > nc ? nt : nc, -1);
  track_first_pair_.assign(nt + 1, 0);
  cost_.assign(nt * nc, 0.0);
  track_match_.assign(nt, -1);
  cluster_match_.assign(nc, -1);
  cluster_gated_.assign(nc, 0);
  cluster_suppressed_.assign(nc, 0);
  merged_.assign(nt, ClusterFeatures());
  fragment_of_.assign(nc, -1);
  fragment_d2_.assign(nc, 0.0f);
  duplicate_.assign(nt, 0);
  hidden_.assign(nt, 0);
  adjusted_.assign(nc, ClusterFeatures());
  track_static_.assign(nt, 0);
  extent_reads_.assign(nt, 0);
  has_fragment_.assign(nt, 0);
  track_order_.assign(nt, 0);
  track_keys_.assign(nt, KeyIndex{0.0f, 0});
  sorted_track_px_.assign(nt, 0.0f);
  sorted_px_.assign(nc, 0.0f);
  sorted_py_.assign(nc, 0.0f);
  sort_keys_.assign(nc, KeyIndex{0.0f, 0});
  bucket_start_.assign(nc + 1, 0);
  track_gated_.assign(nt, 0);
  births_.assign(nc, 0);
  configured_ = true;
  reset();
  return Status::ok();
}

void Tracker::reset() noexcept {
  tracks_.clear();
  have_time_ = false;
  last_time_s_ = 0.0;
  pose_x_ = pose_y_ = pose_yaw_ = 0.0;
}

ClusterFeatures Tracker::predicted_features(const Track& t) const noexcept {
  const auto& x = t.kf.state();
  ClusterFeatures f;
  f.px_m = x(kPx);
  f.py_m = x(kPy);
  f.bx_max_m = x(kBxMax);
  f.bx_min_m = x(kBxMin);
  f.by_max_m = x(kByMax);
  f.by_min_m = x(kByMin);
  f.area_m2 = std::max(0.0f, f.bx_max_m - f.bx_min_m) * std::max(0.0f, f.by_max_m - f.by_min_m);
  // Predicted radial velocity: the predicted velocity on the line of sight u_r = p / |p|
  // (= (sin az, cos az)). The azimuth itself is not needed by the similarity.
  f.range_m = std::sqrt(f.px_m * f.px_m + f.py_m * f.py_m);
  f.azimuth_rad = 0.0f;
  f.vr_mps = f.range_m > 0.0f ? (x(kVx) * f.px_m + x(kVy) * f.py_m) / f.range_m : 0.0f;
  f.amplitude_db = t.amplitude_db;
  f.count = 0;
  return f;
}

SimilarityParams Tracker::track_sim(std::size_t t) const noexcept {
  // containment_moving_only: no contained views for a static track (a rail would match any
  // section of itself inside its box and its centroid would jump; docs/tuning.md).
  SimilarityParams p = sim_;
  if (params_.containment_moving_only && !tracks_[t].moving) p.containment_weight = 0.0f;
  return p;
}

float Tracker::pair_score(std::size_t t, const ClusterFeatures& c, bool* gated) const noexcept {
  const ClusterFeatures& p = predicted_[t];
  *gated = false;
  if (params_.associator == Associator::kWeightedSimilarity) {
    const float d2max = params_.d_thres_m * params_.d_thres_m;
    const auto score = [&](const ClusterFeatures& q) {
      const float dx = q.px_m - p.px_m, dy = q.py_m - p.py_m;
      return dx * dx + dy * dy > d2max ? 0.0f : similarity(p, q, track_sim(t)).total;
    };
    float s = score(c);
    // Extent match (extent_reads_, set per track in step()): the cluster may also be a partial
    // view of the track's object. Compared with its hidden side completed from the track's
    // remembered extent (as the update completes it), a car's front face matches the track of
    // the whole car; the better reading counts. A fast track (a vehicle) also tries the
    // completion toward its predicted box along x: crossing at broadside, a piece of a car's side
    // may be any part of it.
    for (std::uint8_t k = 0; k < extent_reads_[t]; ++k) {
      ClusterFeatures cc = c;
      apply_extent_memory(p, extent_keep_, &cc, k == 1);
      s = std::max(s, score(cc));
    }
    *gated = s >= params_.acceptance_gate && s > 0.0f;
    return s;
  }
  const float dx = c.px_m - p.px_m, dy = c.py_m - p.py_m;
  const float* si = &gnn_s_[3 * t];
  const float d2 = dx * dx * si[0] + 2.0f * dx * dy * si[1] + dy * dy * si[2];
  const float score = params_.gnn_gate_chi2 - d2;
  *gated = score > 0.0f;
  return score;
}

std::size_t Tracker::bucket_of(float x) const noexcept {
  // Monotone non-decreasing in x (float subtraction and multiplication round monotonically), so
  // every cluster before bucket_start_[bucket_of(x)] has px < x.
  if (!(x > bucket_x0_)) return 0;
  const float f = (x - bucket_x0_) * bucket_inv_cell_;
  if (!(f < static_cast<float>(n_buckets_))) return n_buckets_;
  return static_cast<std::size_t>(f);
}

std::ptrdiff_t Tracker::first_cluster_at(float x, std::size_t nc) const noexcept {
  // The same position as std::lower_bound over sorted_px_, found from the bucket index.
  if (nc == 0) return 0;
  std::size_t k = static_cast<std::size_t>(bucket_start_[bucket_of(x)]);
  while (k < nc && sorted_px_[k] < x) ++k;
  return static_cast<std::ptrdiff_t>(k);
}

void Tracker::find_candidates(std::size_t nc, TrackFrame* out) noexcept {
  (void)out;
  const ClusterFeatures* cl = clusters_;
  // Clusters sorted by (px, index), as (key, index) pairs: no indirection in the comparisons.
  for (std::size_t i = 0; i < nc; ++i)
    sort_keys_[i] = KeyIndex{cl[i].px_m, static_cast<std::int32_t>(i)};
  std::sort(sort_keys_.begin(), sort_keys_.begin() + static_cast<std::ptrdiff_t>(nc),
            [](const KeyIndex& a, const KeyIndex& b) {
              if (a.key != b.key) return a.key < b.key;
              return a.index < b.index;
            });
  for (std::size_t k = 0; k < nc; ++k) {
    order_[k] = sort_keys_[k].index;
    sorted_px_[k] = sort_keys_[k].key;
    sorted_py_[k] = cl[static_cast<std::size_t>(sort_keys_[k].index)].py_m;
  }
  // Bucket index over the sorted px (about one cluster per bucket): first_cluster_at() starts its
  // scan at its bucket instead of a binary search.
  n_buckets_ = nc;
  bucket_x0_ = nc > 0 ? sorted_px_[0] : 0.0f;
  const float span = nc > 0 ? sorted_px_[nc - 1] - bucket_x0_ : 0.0f;
  bucket_inv_cell_ = span > 0.0f ? static_cast<float>(n_buckets_) / span : 0.0f;
  {
    std::size_t k = 0;
    for (std::size_t b = 0; b <= n_buckets_; ++b) {
      while (k < nc && bucket_of(sorted_px_[k]) < b) ++k;
      bucket_start_[b] = static_cast<std::int32_t>(k);
    }
  }
  pairs_.clear();
  const std::size_t nt = tracks_.size();
  for (std::size_t t = 0; t < nt; ++t) {
    const float r = search_radius_[t];
    const float x0 = predicted_[t].px_m - r, x1 = predicted_[t].px_m + r;
    const float y0 = predicted_[t].py_m - r, y1 = predicted_[t].py_m + r;
    // The window test reads the contiguous sorted coordinates; only clusters inside it are
    // looked up.
    for (std::size_t k = static_cast<std::size_t>(first_cluster_at(x0, nc)); k < nc; ++k) {
      if (sorted_px_[k] > x1) break;
      if (sorted_py_[k] < y0 || sorted_py_[k] > y1) continue;
      const std::int32_t ci = order_[k];
      bool gated = false;
      const float score = pair_score(t, cl[ci], &gated);
      if (!gated) continue;
      pairs_.push_back(Pair{static_cast<std::int32_t>(t), ci, score});  // never full: nt*nc
      track_gated_[t] = 1;
      cluster_gated_[static_cast<std::size_t>(ci)] = 1;
    }
  }
}

std::int32_t Tracker::find_root(std::int32_t v) noexcept {
  std::int32_t r = v;
  while (uf_parent_[static_cast<std::size_t>(r)] != r) r = uf_parent_[static_cast<std::size_t>(r)];
  while (uf_parent_[static_cast<std::size_t>(v)] != r) {
    const std::int32_t next = uf_parent_[static_cast<std::size_t>(v)];
    uf_parent_[static_cast<std::size_t>(v)] = r;
    v = next;
  }
  return r;
}

void Tracker::assign_optimal(std::size_t nt, std::size_t nc, TrackFrame* out) noexcept {
  // Independent components of the bipartite graph of gated pairs (union-find), each solved on
  // its own small dense matrix: the cost stays far below cubic in the number of tracks.
  const std::size_t nodes = nt + nc;
  for (std::size_t v = 0; v < nodes; ++v) uf_parent_[v] = static_cast<std::int32_t>(v);
  for (const Pair& p : pairs_) {
    const std::int32_t a = find_root(p.track);
    const std::int32_t b = find_root(static_cast<std::int32_t>(nt) + p.cluster);
    if (a != b) uf_parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  // Bucket the gated nodes by component (counting sort by root); rows come before columns.
  for (std::size_t v = 0; v < nodes; ++v) comp_count_[v] = 0;
  for (std::size_t v = 0; v < nodes; ++v) {
    const bool used = v < nt ? track_gated_[v] != 0 : cluster_gated_[v - nt] != 0;
    if (used) comp_count_[static_cast<std::size_t>(find_root(static_cast<std::int32_t>(v)))]++;
  }
  comp_start_[0] = 0;
  for (std::size_t v = 0; v < nodes; ++v) comp_start_[v + 1] = comp_start_[v] + comp_count_[v];
  for (std::size_t v = 0; v < nodes; ++v) comp_count_[v] = 0;
  for (std::size_t v = 0; v < nodes; ++v) {
    const bool used = v < nt ? track_gated_[v] != 0 : cluster_gated_[v - nt] != 0;
    if (!used) continue;
    const std::size_t r = static_cast<std::size_t>(find_root(static_cast<std::int32_t>(v)));
    comp_nodes_[static_cast<std::size_t>(comp_start_[r] + comp_count_[r]++)] =
        static_cast<std::int32_t>(v);
  }
  // pairs_ is built track by track, so each track's pairs are contiguous.
  {
    std::size_t k = 0;
    for (std::size_t t = 0; t < nt; ++t) {
      track_first_pair_[t] = static_cast<std::int32_t>(k);
      while (k < pairs_.size() && static_cast<std::size_t>(pairs_[k].track) == t) ++k;
    }
    track_first_pair_[nt] = static_cast<std::int32_t>(pairs_.size());
  }
  for (std::size_t r = 0; r < nodes; ++r) {
    if (comp_start_[r + 1] == comp_start_[r]) continue;
    std::size_t nr = 0, ncol = 0;
    for (std::int32_t k = comp_start_[r]; k < comp_start_[r + 1]; ++k) {
      const std::int32_t v = comp_nodes_[static_cast<std::size_t>(k)];
      if (static_cast<std::size_t>(v) < nt) {
        local_index_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(nr);
        comp_rows_[nr++] = v;
      } else {
        local_index_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(ncol);
        comp_cols_[ncol++] = v - static_cast<std::int32_t>(nt);
      }
    }
    out->stats.components++;
    out->stats.largest_component = std::max(out->stats.largest_component, nr * ncol);
    if (nr == 1 && ncol == 1) {
      track_match_[static_cast<std::size_t>(comp_rows_[0])] = comp_cols_[0];
      cluster_match_[static_cast<std::size_t>(comp_cols_[0])] = comp_rows_[0];
      continue;
    }
    // Maximise the total score: cost = -score on gated pairs, 0 elsewhere (a 0-cost pair is the
    // same as no match, and is dropped below).
    for (std::size_t k = 0; k < nr * ncol; ++k) cost_[k] = 0.0;
    for (std::size_t i = 0; i < nr; ++i) {
      const std::size_t t = static_cast<std::size_t>(comp_rows_[i]);
      for (std::int32_t k = track_first_pair_[t]; k < track_first_pair_[t + 1]; ++k) {
        const Pair& p = pairs_[static_cast<std::size_t>(k)];
        const std::size_t j =
            static_cast<std::size_t>(local_index_[nt + static_cast<std::size_t>(p.cluster)]);
        cost_[i * ncol + j] = -static_cast<double>(p.score);
      }
    }
    if (!solver_.solve(cost_.data(), nr, ncol, comp_assign_.data()).is_ok()) continue;
    for (std::size_t i = 0; i < nr; ++i) {
      const std::int32_t j = comp_assign_[i];
      if (j < 0 || cost_[i * ncol + static_cast<std::size_t>(j)] >= 0.0) continue;
      const std::int32_t t = comp_rows_[i], c = comp_cols_[static_cast<std::size_t>(j)];
      track_match_[static_cast<std::size_t>(t)] = c;
      cluster_match_[static_cast<std::size_t>(c)] = t;
    }
  }
}

void Tracker::assign_greedy() noexcept {
  const ClusterFeatures* cl = clusters_;
  std::sort(pairs_.begin(), pairs_.end(), [cl](const Pair& a, const Pair& b) {
    if (a.score != b.score) return a.score > b.score;
    if (a.track != b.track) return a.track < b.track;
    return feature_less(cl[a.cluster], cl[b.cluster]);
  });
  for (const Pair& p : pairs_) {
    if (track_match_[static_cast<std::size_t>(p.track)] >= 0) continue;
    if (cluster_match_[static_cast<std::size_t>(p.cluster)] >= 0) continue;
    track_match_[static_cast<std::size_t>(p.track)] = p.cluster;
    cluster_match_[static_cast<std::size_t>(p.cluster)] = p.track;
  }
}

bool Tracker::init_track(const ClusterFeatures& c, double time_s, Track* t) noexcept {
  float range = 0.0f, az = 0.0f;
  xy_to_polar(c.px_m, c.py_m, &range, &az);
  TrackState x;
  x << c.px_m, c.py_m, c.vr_mps * std::sin(az), c.vr_mps * std::cos(az), c.bx_max_m, c.bx_min_m,
      c.by_max_m, c.by_min_m;
  TrackCov P = TrackCov::Zero();
  const float vp = params_.init_pos_sigma_m * params_.init_pos_sigma_m;
  const float vb = params_.init_box_sigma_m * params_.init_box_sigma_m;
  P(kPx, kPx) = vp;
  P(kPy, kPy) = vp;
  float cxx, cxy, cyy;
  polar_velocity_covariance(az, params_.meas_vr_sigma_mps, params_.tangential_prior_sigma_mps, &cxx,
                            &cxy, &cyy);
  P(kVx, kVx) = cxx;
  P(kVx, kVy) = cxy;
  P(kVy, kVx) = cxy;
  P(kVy, kVy) = cyy;
  for (int k = kBxMax; k <= kByMin; ++k) P(k, k) = vb;
  if (!t->kf.init(x, P).is_ok()) return false;
  t->status = params_.confirm_hits <= 1 ? TrackStatus::kConfirmed : TrackStatus::kTentative;
  t->amplitude_db = c.amplitude_db;
  t->last_centroid = PreviousCentroid{range, az, time_s};
  t->hit_history = 1u;
  t->age = 1;
  t->hits = 1;
  t->misses = 0;
  t->moving = false;
  return true;
}

void Tracker::fill_diagnostics(std::size_t nt, std::size_t nc, TrackFrame* out) noexcept {
  TrackDiagnostics& d = out->diagnostics;
  d.rows = nt;
  d.cols = nc;
  for (std::size_t t = 0; t < nt; ++t) {
    d.row_ids[t] = tracks_[t].id;
    for (std::size_t c = 0; c < nc; ++c) {
      const std::size_t k = t * nc + c;
      const SimilarityTerms s = similarity(predicted_[t], clusters_[c], track_sim(t));
      d.distance[k] = s.distance;
      d.velocity[k] = s.velocity;
      d.area[k] = s.area;
      d.overlap[k] = s.overlap;
      d.amplitude[k] = s.amplitude;
      bool gated = false;
      const float score = pair_score(t, clusters_[c], &gated);
      d.total[k] = params_.associator == Associator::kWeightedSimilarity ? s.total : score;
      d.gated[k] = gated ? 1 : 0;
    }
    d.track_reason[t] = track_match_[t] >= 0 ? MatchReason::kMatched
                        : track_gated_[t]    ? MatchReason::kLostConflict
                                             : MatchReason::kNoCandidate;
  }
}

Status Tracker::step(const ClusterFeatures* clusters, std::size_t n, double time_s,
                     const EgoMotion* ego, TrackFrame* out) noexcept {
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

  out->stats = TrackerStats();
  out->stats.clusters_in = n;
  out->stats.clusters_ignored = n - nc;
  out->time_s = time_s;
  StageLaps laps(clock_, timings_);
  // From here on the tracker sees each cluster at its measurement point (box_centre_weight).
  for (std::size_t i = 0; i < nc; ++i) {
    adjusted_[i] = clusters[i];
    apply_box_centre(params_.box_centre_weight, &adjusted_[i]);
  }
  clusters = adjusted_.data();
  clusters_ = clusters;
  const double dt = have_time_ ? time_s - last_time_s_ : 0.0;
  const float dtf = static_cast<float>(dt);
  extent_keep_ = params_.extent_memory_s > 0.0f ? std::exp(-dtf / params_.extent_memory_s) : 0.0f;

  // Radar pose in the world frame (the radar frame at the first frame).
  if (ego != nullptr && dt > 0.0) {
    const double c = std::cos(pose_yaw_), s = std::sin(pose_yaw_);
    pose_x_ += (c * ego->vx_mps - s * ego->vy_mps) * dt;
    pose_y_ += (s * ego->vx_mps + c * ego->vy_mps) * dt;
    pose_yaw_ += ego->yaw_rate_rad_per_s * dt;
  }

  // Steps 1-2: predict.
  const std::size_t nt = tracks_.size();
  if (dt > 0.0) {
    const TrackCov Q =
        cv_process_noise(dtf, params_.accel_psd_m2_per_s3, params_.shape_psd_m2_per_s);
    // A x and A P A^T by row/column operations (cv_apply), equal to cv_transition(dt) products.
    const auto transition = [dtf](TrackState* x, TrackCov* P) { cv_apply(dtf, x, P); };
    for (std::size_t t = 0; t < nt; ++t)
      if (!tracks_[t].kf.predict_with(transition, Q).is_ok()) out->stats.filter_failures++;
  }
  for (std::size_t t = 0; t < nt; ++t) {
    predicted_[t] = predicted_features(tracks_[t]);
    track_match_[t] = -1;
    track_gated_[t] = 0;
    {
      // Static (for the merging of long static objects): predicted ground speed below
      // static_merge_speed_mps.
      const auto& x = tracks_[t].kf.state();
      float vx = x(kVx), vy = x(kVy);
      if (ego != nullptr) {
        vx += ego->vx_mps - ego->yaw_rate_rad_per_s * x(kPy);
        vy += ego->vy_mps + ego->yaw_rate_rad_per_s * x(kPx);
      }
      const float vs = params_.static_merge_speed_mps;
      track_static_[t] = params_.static_merge_margin_m > 0.0f && vx * vx + vy * vy < vs * vs;
    }
    {
      // Extent-match readings for this track's pairs: none for a small box or a slow mover (a
      // track that spans a pedestrian and a post beside it would keep matching both); the
      // radar-side completion; and for a fast track also the one toward the prediction.
      const ClusterFeatures& p = predicted_[t];
      const auto& x = tracks_[t].kf.state();
      const float area = (p.bx_max_m - p.bx_min_m) * (p.by_max_m - p.by_min_m);
      const float speed2 = x(kVx) * x(kVx) + x(kVy) * x(kVy);
      const float vmin = params_.extent_match_min_speed_mps;
      const float va = params_.extent_match_anchor_speed_mps;
      const bool slow_mover = tracks_[t].moving && speed2 < vmin * vmin;
      std::uint8_t reads = 0;
      if (!slow_mover && params_.extent_match_min_area_m2 > 0.0f &&
          area >= params_.extent_match_min_area_m2)
        reads = va > 0.0f && speed2 >= va * va ? 2 : 1;
      extent_reads_[t] = reads;
    }
    if (params_.associator == Associator::kMahalanobisGnn) {
      const TrackCov& P = tracks_[t].kf.covariance();
      const float r2 = params_.meas_pos_sigma_m * params_.meas_pos_sigma_m;
      const float sxx = P(kPx, kPx) + r2, sxy = P(kPx, kPy), syy = P(kPy, kPy) + r2;
      const float det = sxx * syy - sxy * sxy;
      gnn_s_[3 * t] = syy / det;
      gnn_s_[3 * t + 1] = -sxy / det;
      gnn_s_[3 * t + 2] = sxx / det;
      search_radius_[t] = std::sqrt(params_.gnn_gate_chi2 * (sxx + syy));
    } else {
      search_radius_[t] = params_.d_thres_m;
    }
  }
  for (std::size_t c = 0; c < nc; ++c) {
    cluster_match_[c] = -1;
    cluster_gated_[c] = 0;
  }

  laps.mark(StageId::kPredict);

  // Steps 3-4: similarity, gate, global assignment.
  find_candidates(nc, out);
  out->stats.candidate_pairs = pairs_.size();
  if (params_.solver == AssignmentSolver::kOptimal) {
    assign_optimal(nt, nc, out);
  } else {
    assign_greedy();
  }
  if (capacity_.diagnostics) fill_diagnostics(nt, nc, out);

  // Fragments: an unassigned cluster whose centroid lies inside the predicted box (grown by
  // fragment_margin_m) of a matched track is another piece of that track's object (an extended
  // target split by the clustering): it joins the track's measurement and seeds nothing.
  for (std::size_t t = 0; t < nt; ++t)
    if (track_match_[t] >= 0) merged_[t] = clusters[static_cast<std::size_t>(track_match_[t])];
  for (std::size_t c = 0; c < nc; ++c) {
    fragment_of_[c] = -1;
    fragment_d2_[c] = 0.0f;
  }
  if (params_.fragment_margin_m > 0.0f || params_.static_merge_margin_m > 0.0f ||
      params_.moving_merge_margin_m > 0.0f) {
    const float mf = params_.fragment_margin_m;
    for (std::size_t t = 0; t < nt; ++t) {
      has_fragment_[t] = 0;
      if (track_match_[t] < 0) continue;
      const bool st = track_static_[t] != 0;
      const float m = st                  ? std::max(mf, params_.static_merge_margin_m)
                      : tracks_[t].moving ? std::max(mf, params_.moving_merge_margin_m)
                                          : mf;
      if (m <= 0.0f) continue;
      const ClusterFeatures& p = predicted_[t];
      const auto& xs = tracks_[t].kf.state();
      const float x0 = p.bx_min_m - m, x1 = p.bx_max_m + m;
      const float y0 = p.by_min_m - m, y1 = p.by_max_m + m;
      for (std::size_t k = static_cast<std::size_t>(first_cluster_at(x0, nc)); k < nc; ++k) {
        if (sorted_px_[k] > x1) break;
        if (sorted_py_[k] < y0 || sorted_py_[k] > y1) continue;
        const std::size_t c = static_cast<std::size_t>(order_[k]);
        if (cluster_match_[c] >= 0) continue;
        const ClusterFeatures& f = clusters[c];
        const bool near = mf > 0.0f && f.px_m >= p.bx_min_m - mf && f.px_m <= p.bx_max_m + mf &&
                          f.py_m >= p.by_min_m - mf && f.py_m <= p.by_max_m + mf;
        // A slow moving track (a pedestrian) does not take a near cluster that looks static while
        // its own velocity says a piece of it there would show Doppler (a post beside it, a
        // planted foot); the cluster seeds no track either (kHeldOut). Not for fast tracks: near
        // broadside a car's own pieces look static, and a small error in its velocity would hold
        // them out.
        // The radial velocity the track's velocity gives at the cluster (rigid body), and a
        // static point's there.
        const float vr = radial_velocity(xs(kVx), xs(kVy), f.px_m, f.py_m);
        const float vr_static = static_radial_velocity(ego, f.px_m, f.py_m);
        const float dmin = params_.moving_merge_min_doppler_mps;
        const bool looks_static = std::fabs(f.vr_mps - vr_static) < dmin;
        const float vh = params_.hold_out_max_speed_mps;
        if (vh > 0.0f && near && tracks_[t].moving && !st && params_.moving_merge_margin_m > 0.0f &&
            xs(kVx) * xs(kVx) + xs(kVy) * xs(kVy) < vh * vh && looks_static &&
            std::fabs(f.vr_mps - vr) >= dmin) {
          if (fragment_of_[c] < 0) fragment_of_[c] = kHeldOut;
          continue;
        }
        if (!near) {
          // Beyond fragment_margin_m (static or moving tracks): the cluster's radial velocity
          // must be the one the track's velocity gives at its position.
          const float tol = st ? params_.duplicate_speed_mps : params_.moving_merge_speed_mps;
          if (!(std::fabs(f.vr_mps - vr) < tol)) continue;
          // A moving track takes only clusters whose own Doppler says they move: at broadside,
          // where v . u_r ~ 0, the test above cannot tell a post from a piece of the object.
          if (!st && looks_static) continue;
        }
        const float dx = f.px_m - p.px_m, dy = f.py_m - p.py_m;
        const float d2 = dx * dx + dy * dy;
        // The nearest track wins; ties go to the lower track index (older track).
        if (fragment_of_[c] < 0 || d2 < fragment_d2_[c]) {
          fragment_of_[c] = static_cast<std::int32_t>(t);
          fragment_d2_[c] = d2;
        }
      }
    }
    // Merge in a canonical order (by track, then by cluster content) so that the float sums do
    // not depend on the input order.
    std::size_t nf = 0;
    for (std::size_t c = 0; c < nc; ++c)
      if (fragment_of_[c] >= 0) births_[nf++] = static_cast<std::int32_t>(c);
    const std::int32_t* owner = fragment_of_.data();
    std::sort(births_.begin(), births_.begin() + static_cast<std::ptrdiff_t>(nf),
              [clusters, owner](std::int32_t a, std::int32_t b) {
                if (owner[a] != owner[b]) return owner[a] < owner[b];
                return feature_less(clusters[a], clusters[b]);
              });
    for (std::size_t k = 0; k < nf; ++k) {
      const std::size_t c = static_cast<std::size_t>(births_[k]);
      merge_features(clusters[c], &merged_[static_cast<std::size_t>(fragment_of_[c])]);
      has_fragment_[static_cast<std::size_t>(fragment_of_[c])] = 1;
      out->stats.fragments_merged++;
    }
    // The merged measurement's point: from its union box, as for a single cluster.
    for (std::size_t t = 0; t < nt; ++t)
      if (has_fragment_[t]) apply_box_centre(params_.box_centre_weight, &merged_[t]);
  }

  laps.mark(StageId::kAssociate);

  // Steps 5-10: update the matched tracks; the others coast.
  const float keep =
      params_.extent_memory_s > 0.0f ? std::exp(-dtf / params_.extent_memory_s) : 0.0f;
  for (std::size_t t = 0; t < nt; ++t) {
    Track& tr = tracks_[t];
    const std::int32_t c = track_match_[t];
    tr.cluster = c;
    bool hit = false;
    if (c >= 0) {
      ClusterFeatures cf = merged_[t];
      if (params_.extent_memory_s > 0.0f) apply_extent_memory(predicted_[t], keep, &cf);
      ClusterFeatures polar = cf;
      xy_to_polar(cf.px_m, cf.py_m, &polar.range_m, &polar.azimuth_rad);
      TrackState z;
      TrackCov R;
      cluster_measurement(polar, tr.last_centroid, time_s, noise_, &z, &R);
      if (tr.kf.update_identity(z, R).is_ok()) {
        hit = true;
        tr.last_centroid = PreviousCentroid{polar.range_m, polar.azimuth_rad, time_s};
        tr.amplitude_db += params_.amplitude_alpha * (cf.amplitude_db - tr.amplitude_db);
        out->stats.matched++;
      } else {
        out->stats.filter_failures++;
      }
    }
    if (hit) {
      manager_.on_hit(&tr);
    } else {
      manager_.on_miss(&tr);
    }
  }
  // Moving flag from the ground speed: relative velocity + ego velocity + omega x p.
  for (std::size_t t = 0; t < nt; ++t) {
    Track& tr = tracks_[t];
    const auto& x = tr.kf.state();
    float vx = x(kVx), vy = x(kVy);
    if (ego != nullptr) {
      vx += ego->vx_mps - ego->yaw_rate_rad_per_s * x(kPy);
      vy += ego->vy_mps + ego->yaw_rate_rad_per_s * x(kPx);
    }
    manager_.update_moving(&tr, vx, vy);
  }

  // Hidden tracks (merged_coast_s > 0): an unmatched confirmed track whose predicted centroid
  // lies inside the measured box (grown by fragment_margin_m) of another track's matched cluster
  // is most likely merged into that cluster (two objects close together), not gone.
  for (std::size_t t = 0; t < nt; ++t) hidden_[t] = 0;
  if (params_.merged_coast_s > 0.0f) {
    const float g = params_.fragment_margin_m;
    for (std::size_t t = 0; t < nt; ++t) {
      if (track_match_[t] >= 0 || tracks_[t].status == TrackStatus::kTentative) continue;
      const float px = predicted_[t].px_m, py = predicted_[t].py_m;
      for (std::size_t u = 0; u < nt && !hidden_[t]; ++u) {
        if (u == t || track_match_[u] < 0) continue;
        const ClusterFeatures& m = merged_[u];
        hidden_[t] = px >= m.bx_min_m - g && px <= m.bx_max_m + g && py >= m.by_min_m - g &&
                     py <= m.by_max_m + g;
      }
    }
  }
  laps.mark(StageId::kUpdate);

  // Unassigned clusters near an unmatched track's prediction seed no track.
  for (std::size_t c = 0; c < nc; ++c) cluster_suppressed_[c] = 0;
  if (params_.birth_exclusion_m > 0.0f) {
    const float r = params_.birth_exclusion_m;
    for (std::size_t t = 0; t < nt; ++t) {
      if (track_match_[t] >= 0) continue;
      const float px = predicted_[t].px_m, py = predicted_[t].py_m;
      for (std::size_t k = static_cast<std::size_t>(first_cluster_at(px - r, nc)); k < nc; ++k) {
        if (sorted_px_[k] > px + r) break;
        const float dx = sorted_px_[k] - px, dy = sorted_py_[k] - py;
        if (dx * dx + dy * dy <= r * r)
          cluster_suppressed_[static_cast<std::size_t>(order_[k])] = 1;
      }
    }
  }

  // Duplicates: a track whose box (grown by fragment_margin_m) overlaps the grown box of an older
  // confirmed track moving alike (|dV| < duplicate_speed_mps) is the same object (two fragments
  // that seeded two tracks); the younger one goes.
  for (std::size_t t = 0; t < nt; ++t) duplicate_[t] = 0;
  if ((params_.fragment_margin_m > 0.0f || params_.static_merge_margin_m > 0.0f ||
       params_.moving_merge_margin_m > 0.0f) &&
      nt > 1) {
    for (std::size_t t = 0; t < nt; ++t)
      track_keys_[t] = KeyIndex{tracks_[t].kf.state()(kPx), static_cast<std::int32_t>(t)};
    std::sort(track_keys_.begin(), track_keys_.begin() + static_cast<std::ptrdiff_t>(nt),
              [](const KeyIndex& a, const KeyIndex& b) {
                if (a.key != b.key) return a.key < b.key;
                return a.index < b.index;  // same order as ids: tracks_ is kept in id order
              });
    for (std::size_t k = 0; k < nt; ++k) {
      track_order_[k] = track_keys_[k].index;
      sorted_track_px_[k] = track_keys_[k].key;
    }
    const float v2 = params_.duplicate_speed_mps * params_.duplicate_speed_mps;
    // Each box is grown by fragment_margin_m, or for two static tracks by half of
    // static_merge_margin_m (boxes within static_merge_margin_m of each other), if larger.
    const float mf = params_.fragment_margin_m;
    const float ms = std::max(mf, 0.5f * params_.static_merge_margin_m);
    const float mm = std::max(mf, 0.5f * params_.moving_merge_margin_m);
    const float m = std::max(ms, mm);  // bounds the sweep
    const float tol = params_.moving_merge_speed_mps;
    float reach = 0.0f;  // widest box half-extent in x: bounds the sweep
    for (std::size_t t = 0; t < nt; ++t) {
      const auto& x = tracks_[t].kf.state();
      reach = std::max(reach, std::max(x(kBxMax) - x(kPx), x(kPx) - x(kBxMin)));
    }
    for (std::size_t i = 0; i < nt; ++i) {
      const Track& a = tracks_[i];
      if (a.status == TrackStatus::kTentative || duplicate_[i]) continue;
      const auto& xa = a.kf.state();
      auto it = track_order_.begin() +
                (std::lower_bound(sorted_track_px_.begin(),
                                  sorted_track_px_.begin() + static_cast<std::ptrdiff_t>(nt),
                                  xa(kBxMin) - 2.0f * m - reach) -
                 sorted_track_px_.begin());
      for (; it != track_order_.begin() + static_cast<std::ptrdiff_t>(nt); ++it) {
        const std::size_t j = static_cast<std::size_t>(*it);
        const auto& xb = tracks_[j].kf.state();
        if (xb(kPx) > xa(kBxMax) + 2.0f * m + reach) break;
        if (j == i || tracks_[j].id < a.id || duplicate_[j]) continue;
        // The two boxes, each grown by the margin, overlap.
        // Rigid-body duplicates: both moving, the younger one still young (two mature tracks
        // moving apart at the same radial velocity, e.g. two pedestrians crossing, stay two).
        const bool rigid = params_.moving_merge_margin_m > 0.0f && a.moving && tracks_[j].moving &&
                           tracks_[j].hits < params_.moving_duplicate_max_hits;
        const float g = track_static_[i] && track_static_[j] ? ms : rigid ? mm : mf;
        if (g <= 0.0f) continue;
        if (xb(kBxMin) - g > xa(kBxMax) + g || xb(kBxMax) + g < xa(kBxMin) - g) continue;
        if (xb(kByMin) - g > xa(kByMax) + g || xb(kByMax) + g < xa(kByMin) - g) continue;
        const float dvx = xb(kVx) - xa(kVx), dvy = xb(kVy) - xa(kVy);
        if (dvx * dvx + dvy * dvy < v2) {
          duplicate_[j] = 1;
        } else if (rigid) {
          // Two moving pieces of one rigid object: each track's velocity gives the other's
          // radial velocity (the radial part is measured; the tangential part of a young
          // track is not yet).
          const float ra = std::hypot(xa(kPx), xa(kPy)), rb = std::hypot(xb(kPx), xb(kPy));
          if (ra > 0.0f && rb > 0.0f) {
            const float at_b = (dvx * xb(kPx) + dvy * xb(kPy)) / rb;
            const float at_a = (dvx * xa(kPx) + dvy * xa(kPy)) / ra;
            // ... and both show Doppler of their own (a static rail's jittery pieces do not).
            const float dmin = params_.moving_merge_min_doppler_mps;
            const auto doppler = [ego](const TrackState& x) {
              return std::fabs(radial_velocity(x(kVx), x(kVy), x(kPx), x(kPy)) -
                               static_radial_velocity(ego, x(kPx), x(kPy)));
            };
            if (std::fabs(at_b) < tol && std::fabs(at_a) < tol && doppler(xa) >= dmin &&
                doppler(xb) >= dmin)
              duplicate_[j] = 1;
          }
        }
      }
    }
  }

  // Deletions, keeping the id order.
  std::size_t w = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    if (duplicate_[t]) {
      out->stats.duplicates_removed++;
      out->stats.deleted++;
      continue;
    }
    if (manager_.should_delete(tracks_[t], time_s, hidden_[t] != 0)) {
      out->stats.deleted++;
      continue;
    }
    if (w != t) tracks_[w] = tracks_[t];
    ++w;
  }
  tracks_.truncate(w);

  // Births: every unassigned cluster, in a canonical order (by content), except those near a
  // track left unmatched this frame (most likely that track's object on a poor-similarity frame:
  // the track coasts instead of being duplicated).
  std::size_t nb = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (cluster_match_[c] >= 0 || cluster_suppressed_[c] || fragment_of_[c] >= 0 ||
        fragment_of_[c] == kHeldOut)
      continue;
    if (!manager_.in_fov(clusters[c].px_m, clusters[c].py_m)) continue;
    births_[nb++] = static_cast<std::int32_t>(c);
  }
  // Sorted by feature_less, whose first key is px: compared on a (px, index) copy first.
  for (std::size_t k = 0; k < nb; ++k)
    sort_keys_[k] = KeyIndex{clusters[static_cast<std::size_t>(births_[k])].px_m, births_[k]};
  std::sort(sort_keys_.begin(), sort_keys_.begin() + static_cast<std::ptrdiff_t>(nb),
            [clusters](const KeyIndex& a, const KeyIndex& b) {
              if (a.key != b.key) return a.key < b.key;
              return feature_less(clusters[a.index], clusters[b.index]);
            });
  for (std::size_t k = 0; k < nb; ++k) births_[k] = sort_keys_[k].index;
  for (std::size_t k = 0; k < nb; ++k) {
    const ClusterFeatures& cf = clusters[static_cast<std::size_t>(births_[k])];
    if (tracks_.full()) {
      out->stats.births_dropped += nb - k;
      break;
    }
    Track tr;
    if (!init_track(cf, time_s, &tr)) continue;
    tr.id = next_id_++;
    tr.cluster = births_[k];
    const auto& x = tr.kf.state();
    manager_.update_moving(&tr, x(kVx), x(kVy));
    tracks_.push_back(tr);
    out->stats.born++;
  }
  if (capacity_.diagnostics) {
    TrackDiagnostics& d = out->diagnostics;
    for (std::size_t c = 0; c < nc; ++c) {
      d.cluster_reason[c] = cluster_match_[c] >= 0 ? MatchReason::kMatched
                            : fragment_of_[c] >= 0 ? MatchReason::kMergedFragment
                            : cluster_suppressed_[c] || fragment_of_[c] == kHeldOut
                                ? MatchReason::kBirthSuppressed
                            : cluster_gated_[c] ? MatchReason::kLostConflict
                                                : MatchReason::kNoCandidate;
    }
    for (std::size_t k = 0; k < nb; ++k) {
      bool born = false;
      for (const Track& tr : tracks_)
        if (tr.age == 1 && tr.cluster == births_[k]) born = true;
      if (!born) d.cluster_reason[static_cast<std::size_t>(births_[k])] = MatchReason::kCapacity;
    }
  }

  // Output, ordered by id (tracks_ is kept in creation order).
  const double cy = std::cos(pose_yaw_), sy = std::sin(pose_yaw_);
  out->tracks.resize_within_capacity(tracks_.size());  // tracks_ never exceeds max_tracks
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    const Track& tr = tracks_[k];
    TrackRecord& rec = out->tracks[k];
    rec.id = tr.id;
    rec.status = tr.status;
    rec.moving = tr.moving;
    const auto& x = tr.kf.state();
    Eigen::Map<TrackState>(rec.state) = x;
    // P is symmetric, so its column-major storage is also its row-major one.
    Eigen::Map<TrackCov>(rec.covariance) = tr.kf.covariance();
    rec.world_x_m = static_cast<float>(pose_x_ + cy * x(kPx) - sy * x(kPy));
    rec.world_y_m = static_cast<float>(pose_y_ + sy * x(kPx) + cy * x(kPy));
    rec.amplitude_db = tr.amplitude_db;
    rec.age = tr.age;
    rec.hits = tr.hits;
    rec.misses = tr.misses;
    rec.cluster = tr.cluster;
  }
  have_time_ = true;
  last_time_s_ = time_s;
  laps.mark(StageId::kManage);
  return Status::ok();
}

}  // namespace fmcwtrack
