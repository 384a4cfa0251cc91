// Clusterer: Algorithm 1 of the paper (a DBSCAN variant on plots p = (x, y, A, V)), and standard
// DBSCAN, over a uniform grid (grid_index.hpp): expected O(n) at radar densities, no distance
// matrix, no heap allocation in process().
//
// Definitions (both modes)
// - Distance: Euclidean on (x, y), or on (x, y, alpha*V) when the velocity scale alpha > 0
//   (alpha*V rounded to float). alpha is velocity_scale_s when set, else the mode's default:
//   kPaperVelocityScaleS in paper mode, 0 in standard mode. The squared distance is summed in
//   double and compared with eps^2 in double, so on float32 data results match float64
//   references (sklearn) exactly.
// - Neighbourhood: N(p) = { q : dist(p, q) <= eps }, p itself included (as scikit-learn does;
//   the paper's "< eps" and "<= eps" differ only at exact ties, and "<=" lets standard mode
//   equal sklearn.cluster.DBSCAN). p is a core point when |N(p)| >= min_pts.
//
// Standard mode: plain DBSCAN. Core points within eps of each other share a cluster; a non-core
// point within eps of a core point is a border point of that cluster; the rest is noise (-1).
// Gates, amplitude rule and min_strong_cluster_size are ignored; distances are on (x, y) unless
// velocity_scale_s is set, so that ClusterParams{mode = kStandard} is scikit-learn's DBSCAN.
//
// Paper mode (Algorithm 1), with each open case settled as follows:
// - Noise judgment (step 2): p cannot seed a cluster when |N(p)| < min_pts AND A_p < mean A of
//   the frame's (finite, processed) plots (compared in exact fixed point, 2^-16 dB steps, so
//   the judgment is independent of plot order). Such a "noise" plot may still join a cluster as a
//   border point (otherwise standard DBSCAN would not be the rules-off special case). A sparse
//   plot with A_p >= mean A is "strong": it may seed a cluster of its own (a small obstacle).
// - Expansion (step 4): a neighbour q of p joins p's cluster only if |V_q - V_ref| < V_thres
//   and |A_q - A_ref| < A_thres (strict, as in the paper; each gate can be switched off). q
//   expands the cluster further only if it is a core point.
// - Gate reference: by default the neighbour that reaches q (ref = p). Then a cluster's core
//   points are exactly the connected components of "core pairs within eps that pass the gates",
//   independent of visiting order; velocity may drift smoothly across an extended target (a car
//   seen at an angle) while a target 2 m/s apart is still cut off. Option: the seed of the
//   cluster (ref = seed), which forbids drift but depends on which plot seeds; seeds are then
//   taken in a canonical order (amplitude descending, then x, y, V ascending), not input order.
// - Priority: all clusters that contain a core point are grown first; only the plots left over
//   can be taken by strong seeds. Strong seeds are taken in the canonical order above (the
//   strongest plot of an obstacle seeds it); their gated neighbours that are still free join;
//   nothing in such a cluster is core, so it grows by one hop from its seed.
// - Minimum size: a cluster with no core point ("strong cluster") survives only with at least
//   min_strong_cluster_size plots (default 2: a single strong plot is as often a clutter spike
//   or a sidelobe as an obstacle; two plots agreeing in V and A are evidence). Smaller ones
//   become noise. Clusters with a core point always survive.
// - Border points claimed by several clusters: a non-core plot goes to the cluster of its
//   nearest eligible core (or seed) neighbour; at equal distance, to the neighbour whose
//   (x, y, V, A) is lexicographically smallest. This is independent of input order, so a
//   permutation of the input permutes the labels but never changes the partition. (sklearn
//   gives such a point to the cluster found first: the only documented difference.)
//
// Labels: clusters are numbered 0, 1, ... in the order of their first plot in input order, so
// the numbering is deterministic; noise and skipped plots are -1.
//
// Bad input and capacity:
// - A plot with a non-finite x, y, A or V is skipped: label -1, counted in
//   stats.skipped_nonfinite, and left out of everything (including the mean amplitude).
// - More than max_plots plots: only the first max_plots are clustered; labels has max_plots
//   entries; stats.plot_overflow is set and stats.plots_dropped counts the rest.
// - More than max_clusters clusters: the first max_clusters (in label order) are kept; the
//   plots of the others get -1; stats.cluster_overflow, clusters_dropped and
//   plots_in_dropped_clusters say so. Nothing is ever written past a capacity.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/cluster/grid_index.hpp"
#include "fmcwtrack/cluster/plot.hpp"
#include "fmcwtrack/core/bounded_vector.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

// Sizes fixed at configure().
struct ClusterCapacity {
  std::size_t max_plots = 4096;    // plots per frame (detector output after pooling)
  std::size_t max_clusters = 512;  // clusters per frame
};

enum class ClusterMode : std::uint8_t { kPaper = 0, kStandard = 1 };
enum class GateReference : std::uint8_t { kReaching = 0, kSeed = 1 };

// Paper mode's velocity scale alpha when velocity_scale_s is unset: 4 s, so 0.5 m/s of
// radial-velocity difference counts as 2 m (docs/tuning.md).
inline constexpr float kPaperVelocityScaleS = 4.0f;

// Tunables. Defaults: tracking at the default radar (0.12 m range bins, 0.14 m/s Doppler bins,
// pooled plots; pedestrians, bikes and cars at 2-40 m).
struct ClusterParams {
  // eps: measured on (x, y, alpha*V) with the default alpha below. A car's visible plots at
  // 10-30 m and the support posts of a guard rail lie up to ~2 m apart at equal radial
  // velocity: 2 m joins them, while alpha keeps objects apart whose radial velocities differ
  // by more than ~0.5 m/s (two people crossing; docs/tuning.md).
  float eps_m = 2.0f;
  // MinPts, the point itself included (sklearn's min_samples).
  int min_pts = 3;
  // A_thres: a car's plots vary by ~10 dB across its body (specular points); a pedestrian
  // beside a car is usually 10-20 dB weaker.
  float amplitude_threshold_db = 10.0f;
  // V_thres: ~7 Doppler bins; a rigid target's plots agree within well under 1 m/s, two
  // road users rarely share a radial velocity within 1 m/s (the paper's example: 2 m/s).
  float velocity_threshold_mps = 1.0f;
  ClusterMode mode = ClusterMode::kPaper;
  // Paper-mode switches (ignored in standard mode).
  bool amplitude_noise_rule = true;  // step 2: sparse AND weak plots cannot seed
  bool velocity_gate = true;         // |dV| < V_thres to join
  bool amplitude_gate = true;        // |dA| < A_thres to join
  GateReference gate_reference = GateReference::kReaching;
  // >= 1; smallest surviving cluster without a core point. 1: a pedestrian or a post often
  // gives a single plot, and strong single plots (A >= the frame's mean) are kept; false
  // alarms are then left to the tracker's M-of-N confirmation (docs/tuning.md).
  int min_strong_cluster_size = 1;
  // alpha: distance on (x, y, alpha*V), seconds (metres per m/s); 0 = off. Unset: the mode's
  // default (effective_velocity_scale_s): kPaperVelocityScaleS in paper mode, 0 in standard
  // mode (plain DBSCAN on (x, y)). Set, it applies in either mode.
  std::optional<float> velocity_scale_s;
  // Box rule of the features (features.hpp).
  float min_box_range_m = 0.24f;
  float min_box_azimuth_rad = 0.03f;

  // The velocity scale in use: velocity_scale_s if set, else the mode's default.
  float effective_velocity_scale_s() const noexcept {
    if (velocity_scale_s.has_value()) return *velocity_scale_s;
    return mode == ClusterMode::kPaper ? kPaperVelocityScaleS : 0.0f;
  }

  FeatureParams feature_params() const noexcept {
    return FeatureParams{min_box_range_m, min_box_azimuth_rad};
  }
  // Checks every field; the Status names the first bad one.
  [[nodiscard]] Status validate() const noexcept;
};

struct ClusterStats {
  std::size_t input_plots = 0;        // n passed to process()
  std::size_t processed_plots = 0;    // finite plots within capacity
  std::size_t skipped_nonfinite = 0;  // label -1, not clustered
  std::size_t plots_dropped = 0;      // beyond max_plots, not clustered, no label
  bool plot_overflow = false;
  std::size_t core_plots = 0;
  std::size_t noise_plots = 0;         // processed plots labelled -1 (noise, dissolved clusters)
  std::size_t dissolved_clusters = 0;  // strong clusters below min_strong_cluster_size
  std::size_t clusters = 0;            // clusters returned
  std::size_t clusters_dropped = 0;    // beyond max_clusters
  std::size_t plots_in_dropped_clusters = 0;
  bool cluster_overflow = false;
  float mean_amplitude_db = 0.0f;  // the frame's mean A (noise judgment)
};

// One frame of output. reserve() allocates; Clusterer::process() only fills.
struct ClusterFrame {
  BoundedVector<std::int32_t> labels;       // per input plot (first max_plots), -1 = noise
  BoundedVector<ClusterFeatures> features;  // features[k] describes label k
  ClusterStats stats;

  void reserve(const ClusterCapacity& capacity) {
    labels.reset_capacity(capacity.max_plots);
    features.reset_capacity(capacity.max_clusters);
  }
};

class Clusterer {
 public:
  // Validates and allocates every buffer.
  [[nodiscard]] Status configure(const ClusterCapacity& capacity, const ClusterParams& params);
  // Changes the tunables without reallocating (validated; on error the old ones stay).
  [[nodiscard]] Status set_params(const ClusterParams& params) noexcept;
  const ClusterParams& params() const noexcept { return params_; }
  const ClusterCapacity& capacity() const noexcept { return capacity_; }
  bool configured() const noexcept { return configured_; }

  // Clusters one frame. `out` must have been reserved with at least this capacity. Returns
  // kNotConfigured, or kInvalidArgument for a null pointer or a too small `out`; overflow of
  // plots or clusters is not an error (see the policy above and out->stats).
  [[nodiscard]] Status process(const Plot* plots, std::size_t n, ClusterFrame* out) noexcept;

 private:
  // Defined here so that they inline (the core is also built as PIC).
  bool gates_pass(std::uint32_t a, std::uint32_t ref) const noexcept {
    if (use_vgate_ && !(std::fabs(static_cast<double>(sp_[a].v) - sp_[ref].v) <
                        static_cast<double>(params_.velocity_threshold_mps)))
      return false;
    if (use_agate_ && !(std::fabs(static_cast<double>(sp_[a].a) - sp_[ref].a) <
                        static_cast<double>(params_.amplitude_threshold_db)))
      return false;
    return true;
  }
  // (x, y, V, A) lexicographic.
  bool key_less(std::uint32_t a, std::uint32_t b) const noexcept {
    if (sp_[a].x != sp_[b].x) return sp_[a].x < sp_[b].x;
    if (sp_[a].y != sp_[b].y) return sp_[a].y < sp_[b].y;
    if (sp_[a].v != sp_[b].v) return sp_[a].v < sp_[b].v;
    return sp_[a].a < sp_[b].a;
  }
  bool seed_before(std::uint32_t a, std::uint32_t b) const noexcept;
  void consider_border(std::uint32_t q, std::uint32_t from, double d2, std::int32_t label) noexcept;
  void grow_core_cluster(std::uint32_t seed, std::int32_t label) noexcept;
  void grow_strong_cluster(std::uint32_t seed, std::int32_t label) noexcept;

  ClusterCapacity capacity_;
  ClusterParams params_;
  bool configured_ = false;
  // Per frame, derived from params_.
  bool use_vgate_ = false;
  bool use_agate_ = false;
  bool use_amp_rule_ = false;
  bool use_seed_ref_ = false;
  std::int32_t steal_from_ = 0;  // border plots with a label below this are final
  double eps2_ = 1.0;
  double alpha_ = 0.0;

  GridIndex grid_;
  // Working plots in input order (finite ones), then sorted by grid cell.
  // One sorted plot: what the neighbour loops read, 20 bytes (z = float(alpha * V)).
  // Differences and squares are taken in double (exact for float inputs up to the sum).
  struct SortedPlot {
    float x, y, z, v, a;
  };
  std::vector<Plot> wp_;              // finite plots, input order
  std::vector<std::uint32_t> worig_;  // working index -> input index
  std::vector<SortedPlot> sp_;        // sorted by grid cell
  std::vector<std::uint8_t> core_;
  std::vector<std::uint8_t> closed_;    // core point already in a cluster
  std::vector<std::int32_t> label_;     // sorted position -> internal label
  std::vector<std::uint32_t> claimer_;  // border plots: the core/seed neighbour that holds it
  std::vector<double> claim_d2_;
  std::vector<std::uint32_t> stack_;
  std::vector<std::uint32_t> seeds_;
  std::vector<std::int32_t> cluster_size_;  // internal label -> plots
  std::vector<std::int32_t> remap_;         // internal label -> output label
  std::vector<FeatureAccumulator> acc_;
};

}  // namespace fmcwtrack
