// Sizes (TrackerCapacity) and tunables (TrackerParams) of the Tracker, with their defaults.
// Defaults are tuned for automotive scenes at 20 Hz: pedestrians, bicycles and cars at 2-40 m,
// amplitudes in dB as SNR (docs/track.md explains the tuning).
//
// TrackerParams is nested by the stage that reads it (docs/track.md): the paper's similarity and
// gate, the measurement and filter noise, track management, and one struct per extended-object
// rule, each with an `enabled` flag (a disabled rule acts as its documented "0 = off").
// TrackerParams::paper() turns off every rule that is not in the paper, and the motion states.
// Every field also has a flat name (the TOML/Python name: the comment's first word), listed by
// tracker_param_fields().
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/core/motion.hpp"  // EgoMotion (one definition, shared)
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

struct TrackerCapacity {
  std::size_t max_tracks = 256;    // live tracks; when full, new clusters seed no track
  std::size_t max_clusters = 512;  // clusters per frame; extra clusters are ignored (counted)
  bool diagnostics = false;        // preallocate and fill the per-frame similarity diagnostics
  // Both >= 1, at most 65536 each and max_tracks * max_clusters <= 2^26.
  Status validate() const noexcept;
};

enum class Associator : std::uint8_t {
  kWeightedSimilarity = 0,  // eqs. (2)-(7), gated by acceptance_gate (the paper)
  kMahalanobisGnn = 1,      // chi-square gated global nearest neighbour on centroids (baseline)
};

enum class AssignmentSolver : std::uint8_t {
  kOptimal = 0,  // Jonker-Volgenant on each independent component of the gated pairs
  kGreedy = 1,   // best pair first
};

// --- The paper: association (eqs. 2-7, Algorithm 2 steps 3-4). Weights >= 0 summing to 1.
struct AssociationParams {
  float w_distance = 0.30f;      // w_distance: w1, S_dis
  float w_velocity = 0.30f;      // w_velocity: w2, S_vel
  float w_area = 0.10f;          // w_area: w3, S_area
  float w_overlap = 0.15f;       // w_overlap: w4, S_overlap (box IoU)
  float w_amplitude = 0.15f;     // w_amplitude: w5, S_amp
  float d_thres_m = 2.5f;        // d_thres_m: eq. (3); also a hard gate on the centroid distance
  float v_thres_mps = 1.5f;      // v_thres_mps: eq. (4)
  float area_thres_m2 = 8.0f;    // area_thres_m2: eq. (5)
  float acceptance_gate = 0.6f;  // acceptance_gate: Algorithm 2 step 4, minimum Sim to associate
  Associator associator = Associator::kWeightedSimilarity;  // associator
  AssignmentSolver solver = AssignmentSolver::kOptimal;     // solver
  float gnn_gate_chi2 = 9.21f;  // gnn_gate_chi2: baseline squared Mahalanobis gate (99 %, 2 dof)
};

// --- The paper: Kalman filter, eqs. (8)-(10), and the measurement noise.
struct FilterParams {
  float accel_psd_m2_per_s3 = 0.05f;        // accel_psd_m2_per_s3: white-acceleration PSD per axis
  float shape_psd_m2_per_s = 0.05f;         // shape_psd_m2_per_s: random walk of each box edge
  float meas_pos_sigma_m = 0.25f;           // meas_pos_sigma_m: cluster centroid noise
  float meas_vr_sigma_mps = 0.25f;          // meas_vr_sigma_mps: cluster radial velocity noise
  float meas_box_sigma_m = 0.4f;            // meas_box_sigma_m: box edge noise
  float tangential_prior_sigma_mps = 3.0f;  // tangential_prior_sigma_mps: typical tangential
                                            // speed (init and xi < 1)
  float xi = 1.0f;                          // xi: eqs. (9)-(10), in [0, 1]
  float meas_azimuth_sigma_rad = 0.0f;  // meas_azimuth_sigma_rad: cross-range noise r * sigma_az
                                        // (0 = off; measurement.hpp)
  float init_pos_sigma_m = 0.5f;        // init_pos_sigma_m: initial P of a new track
  float init_box_sigma_m = 0.5f;  // init_box_sigma_m: initial sigma of each box edge of a new track
  // Time constant of the track's amplitude smoothing: a matched amplitude gets the weight
  // 1 - exp(-dt / tau), dt the frame period (0.3 per frame at 20 Hz).
  float amplitude_tau_s = 0.14018366f;  // amplitude_tau_s
};

// --- The paper: track management (M/N/K, field of view) and the moving flag. The capacities
// are TrackerCapacity.
// M-of-N counts frames: N frames last N / rate seconds (0.25 s at 20 Hz, 0.5 s at 10 Hz), and
// confirm_max_s bounds them in seconds. Deletion after misses is in seconds only.
struct ManagementParams {
  int confirm_hits = 4;    // confirm_hits: M, confirmed after M hits ...
  int confirm_window = 5;  // confirm_window: N, ... within its first N frames (else deleted)
  // A tentative track still not confirmed this long after its birth is deleted: the bound of the
  // N-frame window in seconds (binds below N / confirm_max_s frames per second).
  float confirm_max_s = 1.0f;  // confirm_max_s
  // Coast of a confirmed track (a moving one with the motion states on): deleted when unmatched
  // this long (6 frames at 20 Hz).
  float max_coast_s = 0.3f;  // max_coast_s
  // Field of view: tracks nearer than this are deleted.
  float fov_min_range_m = 0.0f;  // fov_min_range_m
  // Field of view: tracks farther than this are deleted.
  float fov_max_range_m = 100.0f;     // fov_max_range_m
  float fov_max_azimuth_rad = 1.40f;  // fov_max_azimuth_rad: |azimuth| limit (80 deg)
  // Moving when the ground speed exceeds moving_speed_mps, static again below moving_speed_mps
  // - moving_hysteresis_mps. Turning on also needs the speed to be significant: above
  // moving_significance standard deviations of the filter's speed estimate (its velocity
  // covariance projected on the velocity direction; 0 = off). A young track of a static extended
  // object (a post, a rail) estimates up to ~0.7 m/s from centroid jitter with a large
  // covariance; the test keeps such tracks static without raising the speed threshold.
  // Moving when the ground speed exceeds moving_speed_mps, static again below moving_speed_mps -
  // moving_hysteresis_mps.
  float moving_speed_mps = 0.5f;  // moving_speed_mps
  // Static again below moving_speed_mps minus this.
  float moving_hysteresis_mps = 0.2f;  // moving_hysteresis_mps
  // Standard deviations of speed needed to turn on.
  float moving_significance = 3.0f;  // moving_significance
};

// --- Extended-object rules (docs/tuning.md), one struct each.

// The position the tracker measures from a cluster is (1 - w) * plot mean + w * box centre. The
// radar sees only the sides of an object that face it, and those sides hold most of the plots;
// the box of the visible sides is centred much nearer the object's centre than their plot mean
// (a car seen from the front: ~0.4 m instead of ~1.1 m). Applied to every cluster (also in the
// similarity) and again to a track's merged measurement. Off: the paper's mean (eq. 1).
struct BoxCentreRule {
  // The box centre rule on; false turns it off, as paper() does.
  bool enabled = true;  // box_centre_enabled
  float weight = 1.0f;  // box_centre_weight: w in [0, 1] (0 = off)
};

// Extent memory: an object seen from one side shows only part of its extent, and which part
// varies from frame to frame. When a measured box is smaller along an axis than the track's
// predicted box times exp(-dt / memory_s), it is extended to that size on its far side from the
// radar (the hidden side), keeping the edge nearest the radar.
struct ExtentMemoryRule {
  // The extent memory rule on; false turns it off, as paper() does.
  bool enabled = true;  // extent_memory_enabled
  // Extent memory: an object seen from one side shows only part of its extent, and which part
  // varies from frame to frame (0 = off).
  float memory_s = 0.5f;  // extent_memory_s
};

// Extent match: for a track whose predicted box has at least min_area_m2, the similarity compares
// a cluster after completing its hidden side with the track's remembered extent (as the update
// does, extent memory). A car tracked as a whole and then seen by its front face alone still
// matches. Small objects keep the paper's comparison.
struct ExtentMatchRule {
  // The extent match rule on; false turns it off, as paper() does.
  bool enabled = true;  // extent_match_enabled
  // Extent match: for a track whose predicted box has at least this area, the similarity compares a
  // cluster after completing its hidden side with the track's remembered extent, as the update does
  // (extent_memory_s) (0 = off).
  float min_area_m2 = 4.0f;       // extent_match_min_area_m2
  float min_speed_mps = 2.0f;     // extent_match_min_speed_mps: not for a track flagged moving
                                  // slower than this (pedestrians; 0 = every track)
  float anchor_speed_mps = 2.5f;  // extent_match_anchor_speed_mps: faster tracks also try the
                                  // completion along x toward the predicted box (0 = off)
};

// Contained views (similarity.hpp): weight c in [0, 1] that moves S_area and S_overlap from the
// area difference and IoU towards the containment |A n B| / min(|A|, |B|).
struct ContainmentRule {
  // The containment rule on; false turns it off, as paper() does.
  bool enabled = true;  // containment_enabled
  // Contained views (docs/tuning.md, similarity.hpp): weight c in [0, 1] that moves S_area and
  // S_overlap from the area difference and IoU towards the containment |A n B| / min(|A|, |B|), so
  // a track that saw one face of an object still matches the cluster of the whole object (and the
  // reverse). 0 = off (the paper's eqs. 5-6) (0 = off, the paper's eqs. 5-6).
  float weight = 0.0f;       // containment_weight
  bool moving_only = false;  // containment_moving_only: only for tracks flagged moving
  float min_area_m2 = 0.0f;  // containment_min_area_m2: only if the larger box has this area
};

// Fragments: an unassigned cluster inside a matched track's predicted box grown by margin_m joins
// its measurement and seeds nothing (an extended object split by the clustering).
struct FragmentRule {
  // The fragments rule on; false turns it off, as paper() does.
  bool enabled = true;  // fragments_enabled
  // Fragments: inside a matched track's box + this margin join its measurement (0 = off, also no
  // duplicate removal).
  float margin_m = 0.75f;  // fragment_margin_m
};

// A long static object (a guard rail, a fence) returns separate groups of plots metres apart.
// For a static track (ground speed below speed_mps), an unassigned cluster within its box grown
// by margin_m whose radial velocity agrees with the track's (within duplicate_speed_mps) is a
// fragment; two static tracks whose boxes come this close are duplicates.
struct StaticMergeRule {
  // The static merge rule on; false turns it off, as paper() does.
  bool enabled = true;  // static_merge_enabled
  // A long static object (a guard rail, a fence) returns separate groups of plots metres apart (0 =
  // off: fragment_margin_m applies).
  float margin_m = 0.0f;  // static_merge_margin_m
  // Ground speed below which a track is static here.
  float speed_mps = 0.5f;  // static_merge_speed_mps
};

// Static extent: a static object (a confirmed track in the static motion state, not flagged
// moving, with a static point's radial velocity) is one rigid body of at most max_length_m x
// max_width_m at any heading (a car). Its strongest point (a car's corner) and its weaker sides
// often arrive as separate clusters that seed separate tracks in the same frame. Two static
// tracks whose boxes lie within gap_m of each other are one object when the union of their
// boxes fits that size prior and at least one of them is extended (the longer side of its box
// at least min_length_m); a track that is not extended goes, even when it is the older (of two
// extended ones the one with fewer hits goes, at equal hits the younger). Two static tracks that
// fail the test are never duplicates of each other, however close: two parked cars 1 m apart (their
// union exceeds one car) and a pedestrian beside a post (neither is extended) stay two. Pairs of
// narrow sections (a guard rail, a fence; line_width_m) keep the duplicate rule.
struct StaticExtentRule {
  // The static extent rule on; false turns it off, as paper() does.
  bool enabled = true;  // static_extent_enabled
  // Size prior of one static object: its length [m] (0 = off).
  float max_length_m = 5.0f;  // static_extent_max_length_m
  // Size prior of one static object: its width [m].
  float max_width_m = 2.2f;  // static_extent_max_width_m
  // A track whose box's longer side is at least this is an extended object [m].
  float min_length_m = 1.2f;  // static_extent_min_length_m
  // Largest gap between the two boxes of one object's pieces [m].
  float gap_m = 0.75f;  // static_extent_gap_m
  // Two static tracks whose boxes are both at most this wide (their shorter side), one of them
  // at least min_length_m long, are sections of a long narrow structure (a guard rail, a fence):
  // the duplicate rule decides [m].
  float line_width_m = 1.5f;  // static_extent_line_width_m
  // A confirmed track in the static motion state is static here when its radial velocity is
  // within this of a static point's there [m/s].
  float doppler_mps = 0.25f;  // static_extent_doppler_mps
};

// A moving extended object splits too (a car's visible side has gaps wider than the clustering
// epsilon). For a track flagged moving, an unassigned cluster within its predicted box grown by
// margin_m whose radial velocity is the one the track's velocity gives at that position
// (rigid-body Doppler, within speed_mps) is a fragment. Two moving tracks whose boxes come within
// margin_m, each of whose velocities gives the other's radial velocity within speed_mps, are one
// object while the younger has fewer than duplicate_max_hits hits. Both use only clusters and
// tracks whose radial velocity differs from a static point's by at least min_doppler_mps.
struct MovingMergeRule {
  // The moving merge rule on; false turns it off, as paper() does.
  bool enabled = true;  // moving_merge_enabled
  // A moving extended object splits too: a car's visible side has gaps wider than the clustering
  // epsilon, and across a crossing car the radial velocity varies (~0.25 m/s per metre at 20 m), so
  // it often arrives as two or three clusters (0 = off).
  float margin_m = 3.0f;  // moving_merge_margin_m
  // Rigid-body Doppler agreement for a fragment [m/s].
  float speed_mps = 1.0f;  // moving_merge_speed_mps
  // A younger duplicate with fewer hits goes. A count of measurements (evidence), not a time:
  // 10 hits take at least 0.5 s at 20 Hz and 1 s at 10 Hz.
  int duplicate_max_hits = 10;  // moving_duplicate_max_hits
  // Both rules use only clusters and tracks whose radial velocity differs from a static point's by
  // at least this: Doppler evidence that they move.
  float min_doppler_mps = 0.25f;  // moving_merge_min_doppler_mps
};

// A moving track slower than max_speed_mps (a pedestrian) holds out a cluster within
// fragment_margin_m that looks static while the track's velocity predicts a radial velocity there
// that differs from the cluster's: a post beside a pedestrian. It is not merged and seeds no
// track while it is near. Needs the moving merge rule.
struct HoldOutRule {
  // The hold out rule on; false turns it off, as paper() does.
  bool enabled = true;  // hold_out_enabled
  // A moving track slower than this (a pedestrian) holds out a cluster within fragment_margin_m
  // that looks static (within moving_merge_min_doppler_mps of a static point's radial velocity)
  // while the track's velocity predicts a radial velocity there that differs from the cluster's by
  // at least as much: a post beside a pedestrian (0 = off, the default).
  float max_speed_mps = 0.0f;  // hold_out_max_speed_mps
};

// Duplicates: a track whose grown box overlaps an older confirmed track's, moving alike (velocity
// difference below speed_mps), is the same object; the younger goes. The boxes are grown by the
// fragment / static / moving margins.
struct DuplicateRule {
  // The duplicates rule on; false turns it off, as paper() does.
  bool enabled = true;  // duplicates_enabled
  // Tracks with overlapping (grown) boxes and velocities closer than this are one object: the
  // younger goes.
  float speed_mps = 0.5f;  // duplicate_speed_mps
};

// Birth exclusion: unassigned clusters this close to an unmatched track's prediction seed no new
// track (most likely that track's object on a poor-similarity frame).
struct BirthExclusionRule {
  // The birth exclusion rule on; false turns it off, as paper() does.
  bool enabled = true;  // birth_exclusion_enabled
  // Unassigned clusters this close to an unmatched track's prediction seed no new track (0 = off).
  float radius_m = 2.0f;  // birth_exclusion_m
};

// Merged coast: an unmatched confirmed track inside another track's matched cluster (grown by
// fragment_margin_m) survives coast_s after its last hit instead of its coast (max_coast_s or
// the motion state's).
struct MergedCoastRule {
  // The merged coast rule on; false turns it off, as paper() does.
  bool enabled = true;  // merged_coast_enabled
  // An unmatched confirmed track inside another track's matched cluster (+ fragment_margin_m)
  // survives this long after its last hit instead of its coast (0 = off).
  float coast_s = 0.0f;  // merged_coast_s
};

// --- Motion state per track (motion_state.hpp, docs/track.md): moving, stopped (was moving, now
// at rest) or static (never seen moving). The state sets the process noise, the tolerance of
// the velocity similarity and the coast before deletion of a confirmed track.
struct MotionStateParams {
  // The motion states on; false: every track uses the moving track's values (paper()).
  bool enabled = true;  // motion_enabled
  // A static or stopped track turns moving when the moving flag is on and it has travelled at
  // least this far from where it was at rest (its birth, or where it stopped): the centroid of
  // a static object jitters and slides over its extent, but does not travel.
  float start_travel_m = 2.0f;  // motion_start_travel_m
  // Coast of a stopped track before deletion while its place is occupied (a cluster within
  // occupied_radius_m of its prediction, e.g. merged with the post it stands beside); once the
  // place is empty it goes after max_coast_s.
  float stopped_coast_s = 4.0f;  // motion_stopped_coast_s
  // Coast of a static track before deletion, with the same occupied / empty rule.
  float static_coast_s = 4.0f;  // motion_static_coast_s
  // A stopped or static track's place is occupied when a cluster's measurement point is this
  // close to its predicted centroid.
  float occupied_radius_m = 1.0f;  // motion_occupied_radius_m
  // White-acceleration PSD of a stopped track: it may start again.
  float stopped_accel_psd_m2_per_s3 = 0.5f;  // motion_stopped_accel_psd_m2_per_s3
  // White-acceleration PSD of a static track: unlikely to start.
  float static_accel_psd_m2_per_s3 = 0.02f;  // motion_static_accel_psd_m2_per_s3
  // Velocity term of the similarity: V_thres grown by this many standard deviations of the
  // predicted radial velocity, in quadrature (scorers.hpp; 0 = the paper's V_thres; 2-3 made no
  // measured difference on the motion scenes, docs/tuning.md, hence off).
  float velocity_sigma_scale = 0.0f;  // motion_velocity_sigma_scale
};

// --- Stop model (MotionStateStage::stop_if_merged, docs/track.md): the second motion model of
// a track seen moving, "it stopped where it was last seen, beside an object at rest, and their
// plots merged into that object's cluster" (a person who stops beside a post), taken when the
// track is left unmatched and such a cluster lies nearer its last hit than its
// constant-velocity prediction.
struct StopModelParams {
  // The stop model on; false: an unmatched track always coasts on its prediction (paper()).
  // It acts only with the motion states on.
  bool enabled = true;  // stop_model_enabled
  // Velocity standard deviation of a track switched to the stop model (its velocity is 0) [m/s].
  float velocity_sigma_mps = 0.3f;  // stop_model_velocity_sigma_mps
  // Only a track at least this old (since its birth) takes the stop model [s]: a young track
  // that turned moving from the centroid of a rail or a parked car sliding over its extent is
  // deleted on its moving coast instead of standing on as a stopped ghost.
  float min_age_s = 1.0f;  // stop_model_min_age_s
};

struct TrackerParams {
  AssociationParams association;
  FilterParams filter;
  ManagementParams management;
  BoxCentreRule box_centre;
  ExtentMemoryRule extent_memory;
  ExtentMatchRule extent_match;
  ContainmentRule containment;
  FragmentRule fragments;
  StaticMergeRule static_merge;
  StaticExtentRule static_extent;
  MovingMergeRule moving_merge;
  HoldOutRule hold_out;
  DuplicateRule duplicates;
  BirthExclusionRule birth_exclusion;
  MergedCoastRule merged_coast;
  MotionStateParams motion;
  StopModelParams stop_model;

  // The paper's Algorithm 2 alone: the defaults with every extended-object rule disabled.
  static TrackerParams paper() noexcept;

  // Validates every field; the Status names the first bad one by its flat name.
  Status validate() const noexcept;
};

// The flat names: one entry per field, in declaration order. `kind` tells which accessor is set.
struct TrackerParamField {
  enum Kind : std::uint8_t { kFloat, kInt, kBool, kAssociator, kSolver };
  const char* name;
  Kind kind;                       // the type behind ref: float, int, bool or one of the enums
  void* (*ref)(TrackerParams& p);  // the field of p
};
// The table of every flat name (static storage) and its length.
const TrackerParamField* tracker_param_fields(std::size_t* count) noexcept;

}  // namespace fmcwtrack
