// Sizes (TrackerCapacity) and tunables (TrackerParams) of the Tracker, with their defaults.
// Defaults are tuned for automotive scenes at 20 Hz: pedestrians, bicycles and cars at 2-40 m,
// amplitudes in dB as SNR (docs/track.md explains the tuning).
#pragma once

#include <cstddef>
#include <cstdint>

#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/ego/ego_motion_state.hpp"  // EgoMotion (one definition, shared)

namespace fmcwtrack {

struct TrackerCapacity {
  std::size_t max_tracks = 256;    // live tracks; when full, new clusters seed no track
  std::size_t max_clusters = 512;  // clusters per frame; extra clusters are ignored (counted)
  bool diagnostics = false;        // preallocate and fill the per-frame similarity diagnostics
};

enum class Associator : std::uint8_t {
  kWeightedSimilarity = 0,  // eqs. (2)-(7), gated by acceptance_gate (the paper)
  kMahalanobisGnn = 1,      // chi-square gated global nearest neighbour on centroids (baseline)
};

enum class AssignmentSolver : std::uint8_t {
  kOptimal = 0,  // Jonker-Volgenant on each independent component of the gated pairs
  kGreedy = 1,   // best pair first
};

struct TrackerParams {
  // --- Similarity, eqs. (2)-(7). Weights >= 0 summing to 1.
  float w_distance = 0.30f;      // w1, S_dis
  float w_velocity = 0.30f;      // w2, S_vel
  float w_area = 0.10f;          // w3, S_area
  float w_overlap = 0.15f;       // w4, S_overlap (box IoU)
  float w_amplitude = 0.15f;     // w5, S_amp
  float d_thres_m = 2.5f;        // eq. (3); also a hard gate: pairs farther apart never match
  float v_thres_mps = 1.5f;      // eq. (4)
  float area_thres_m2 = 8.0f;    // eq. (5)
  float acceptance_gate = 0.6f;  // Algorithm 2 step 4: minimum Sim to associate
  // "weighted_similarity" (eqs. 2-7) or "mahalanobis_gnn" (the GNN baseline).
  Associator associator = Associator::kWeightedSimilarity;
  AssignmentSolver solver = AssignmentSolver::kOptimal;  // "optimal" or "greedy" (best pair first)
  float gnn_gate_chi2 = 9.21f;  // baseline: squared Mahalanobis gate (99 %, 2 dof)

  // --- Kalman filter (Algorithm 2, eqs. 8-10).
  float accel_psd_m2_per_s3 = 0.05f;        // white-acceleration spectral density per axis
  float shape_psd_m2_per_s = 0.05f;         // random walk of each box edge
  float meas_pos_sigma_m = 0.25f;           // cluster centroid noise
  float meas_vr_sigma_mps = 0.25f;          // cluster radial velocity noise
  float meas_box_sigma_m = 0.4f;            // box edge noise
  float tangential_prior_sigma_mps = 3.0f;  // typical tangential speed (init and xi < 1)
  float xi = 1.0f;                          // eqs. (9)-(10), in [0, 1]
  float meas_azimuth_sigma_rad = 0.0f;  // cross-range noise r * sigma_az (0 = off; measurement.hpp)
  float init_pos_sigma_m = 0.5f;        // initial P of a new track
  float init_box_sigma_m = 0.5f;        // initial sigma of each box edge of a new track

  // --- Track management.
  int confirm_hits = 4;      // M: confirmed after M hits ...
  int confirm_window = 5;    // N: ... within N frames; a tentative that cannot make it is deleted
  int delete_misses = 6;     // K: consecutive misses that delete a confirmed track
  float max_coast_s = 0.5f;  // also deleted when unmatched for this long (dropped frames)
  float merged_coast_s = 0.0f;        // an unmatched confirmed track inside another track's matched
                                      // cluster (+ fragment_margin_m) survives this long after its
                                      // last hit instead of K / max_coast_s (0 = off)
  float fov_min_range_m = 0.0f;       // field of view: tracks nearer than this are deleted
  float fov_max_range_m = 100.0f;     // field of view: tracks farther than this are deleted
  float fov_max_azimuth_rad = 1.40f;  // |azimuth| limit of the field of view (80 deg)
  // Moving when the ground speed exceeds moving_speed_mps, static again below moving_speed_mps
  // - moving_hysteresis_mps. Turning on also needs the speed to be significant: above
  // moving_significance standard deviations of the filter's speed estimate (its velocity
  // covariance projected on the velocity direction; 0 = off). A young track of a static extended
  // object (a post, a rail) estimates up to ~0.7 m/s from centroid jitter with a large
  // covariance; the test keeps such tracks static without raising the speed threshold.
  float moving_speed_mps = 0.5f;
  float moving_hysteresis_mps = 0.2f;  // static again below moving_speed_mps minus this
  float moving_significance = 3.0f;    // standard deviations of speed needed to turn on
  float amplitude_alpha = 0.3f;        // smoothing weight of a new amplitude, in (0, 1]
  float birth_exclusion_m = 2.0f;      // unassigned clusters this close to an unmatched
                                       // track's prediction seed no new track (0 = off)

  float fragment_margin_m = 0.75f;  // fragments: inside a matched track's box + this margin
                                    // join its measurement (0 = off, also no duplicate removal)

  float duplicate_speed_mps = 0.5f;  // tracks with overlapping (grown) boxes and velocities
                                     // closer than this are one object: the younger goes

  // --- Extended targets (docs/tuning.md). The position the tracker measures from a cluster is
  // (1 - w) * plot mean + w * box centre, w = box_centre_weight in [0, 1]. The radar sees only
  // the sides of an object that face it, and those sides hold most of the plots; the box of the
  // visible sides is centred much nearer the object's centre than their plot mean (a car seen
  // from the front: ~0.4 m instead of ~1.1 m). Applied to every cluster (also in the
  // similarity) and again to a track's merged measurement. 0 = the paper's mean (eq. 1).
  float box_centre_weight = 1.0f;
  // A long static object (a guard rail, a fence) returns separate groups of plots metres apart.
  // For a static track (ground speed below static_merge_speed_mps), an unassigned cluster within
  // its box grown by static_merge_margin_m whose radial velocity agrees with the track's (within
  // duplicate_speed_mps) is a fragment; two static tracks whose boxes come this close are
  // duplicates. 0 = off (then fragment_margin_m applies to static tracks too).
  float static_merge_margin_m = 0.0f;
  float static_merge_speed_mps = 0.5f;  // ground speed below which a track is static here
  // A moving extended object splits too: a car's visible side has gaps wider than the clustering
  // epsilon, and across a crossing car the radial velocity varies (~0.25 m/s per metre at 20 m),
  // so it often arrives as two or three clusters. For a track flagged moving, an unassigned
  // cluster within its predicted box grown by moving_merge_margin_m whose radial velocity is the
  // one the track's velocity gives at that cluster's position (rigid-body Doppler, v . u_r, within
  // moving_merge_speed_mps) is a fragment, and seeds no track. Two moving tracks whose boxes come
  // within moving_merge_margin_m, each of whose velocities gives the other's radial velocity
  // within moving_merge_speed_mps, are one object while the younger has fewer than
  // moving_duplicate_max_hits hits (the younger goes). 0 = off.
  float moving_merge_margin_m = 3.0f;
  float moving_merge_speed_mps = 1.0f;  // rigid-body Doppler agreement for a fragment [m/s]
  int moving_duplicate_max_hits = 10;   // a younger duplicate with fewer hits goes
  // Both rules use only clusters and tracks whose radial velocity differs from a static point's
  // by at least this: Doppler evidence that they move. A crossing object at broadside shows none
  // (v . u_r ~ 0), and there the Doppler test cannot tell a post beside a pedestrian, or a piece
  // of a guard rail, from a piece of the object.
  float moving_merge_min_doppler_mps = 0.25f;
  // A moving track slower than this (a pedestrian) holds out a cluster within fragment_margin_m
  // that looks static (within moving_merge_min_doppler_mps of a static point's radial velocity)
  // while the track's velocity predicts a radial velocity there that differs from the cluster's
  // by at least as much: a post beside a pedestrian. It is not merged and seeds no track while
  // it is near. 0 = off (the default: it helps the pedestrian next to a post but costs the demo
  // scene, docs/tuning.md); also off with moving_merge_margin_m = 0.
  float hold_out_max_speed_mps = 0.0f;
  // Extent match: for a track whose predicted box has at least this area, the similarity compares
  // a cluster after completing its hidden side with the track's remembered extent, as the update
  // does (extent_memory_s). A car tracked as a whole and then seen by its front face alone still
  // matches. Small objects keep the paper's comparison. 0 = off.
  float extent_match_min_area_m2 = 4.0f;
  // ... but not for a track flagged moving slower than this (pedestrians): a track that spans a
  // pedestrian and a post beside it would keep matching both. 0 = every track.
  float extent_match_min_speed_mps = 2.0f;
  // ... and for a track faster than this, a third reading: completed along x toward the
  // predicted box instead of away from the radar (a piece of a crossing car's side may be any
  // part of it). 0 = off.
  float extent_match_anchor_speed_mps = 2.5f;
  // Extent memory: an object seen from one side shows only part of its extent, and which part
  // varies from frame to frame. When a measured box is smaller along an axis than the track's
  // predicted box times exp(-dt / extent_memory_s), it is extended to that size on its far side
  // from the radar (the hidden side), keeping the edge nearest the radar. The prior: the visible
  // edge nearest the radar is the object's edge, the hidden part lies behind it. 0 = off.
  float extent_memory_s = 0.5f;
  // Contained views (docs/tuning.md, similarity.hpp): weight c in [0, 1] that moves S_area and
  // S_overlap from the area difference and IoU towards the containment |A n B| / min(|A|, |B|),
  // so a track that saw one face of an object still matches the cluster of the whole object (and
  // the reverse). 0 = off (the paper's eqs. 5-6).
  float containment_weight = 0.0f;
  bool containment_moving_only = false;  // ... only for tracks flagged moving
  float containment_min_area_m2 = 0.0f;  // ... only if the larger box has this area (0 = all)
  // Validates every field; the Status names the first bad one.
  Status validate() const noexcept;
};

}  // namespace fmcwtrack
