#include "fmcwtrack/cluster/dbscan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fmcwtrack {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::int32_t kUnassigned = -2;
constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());

// The noise judgment compares A with the frame's mean amplitude as q(A) * n >= sum q(A_i), with
// q(A) = round(A * 2^16) (1.5e-5 dB steps, |A| clamped to 2^18 dB): integer sums are exact and
// associative, so the judgment cannot depend on the order of the plots. Bounds: |q| < 2^34 and
// n <= 2^28, so q * n and the sum stay below 2^62.
constexpr double kAmpScale = 65536.0;
std::int64_t quantize_db(float a) noexcept {
  const double c = static_cast<double>(a) > 262144.0    ? 262144.0
                   : static_cast<double>(a) < -262144.0 ? -262144.0
                                                        : static_cast<double>(a);
  return static_cast<std::int64_t>(std::nearbyint(c * kAmpScale));
}

bool finite_plot(const Plot& p) noexcept {
  return std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.amplitude_db) &&
         std::isfinite(p.velocity_mps);
}

// >= 0 and not NaN (infinity allowed: a gate that never closes).
bool non_negative(float v) noexcept { return v >= 0.0f; }
bool finite_non_negative(float v) noexcept { return std::isfinite(v) && v >= 0.0f; }

}  // namespace

Status ClusterParams::validate() const noexcept {
  if (!std::isfinite(eps_m) || !(eps_m > 0.0f))
    return Status::invalid("eps_m", "must be > 0 and finite");
  if (min_pts < 1) return Status::invalid("min_pts", "must be >= 1");
  if (!non_negative(amplitude_threshold_db))
    return Status::invalid("amplitude_threshold_db", "must be >= 0");
  if (!non_negative(velocity_threshold_mps))
    return Status::invalid("velocity_threshold_mps", "must be >= 0");
  if (mode != ClusterMode::kPaper && mode != ClusterMode::kStandard)
    return Status::invalid("mode", "must be paper or standard");
  if (gate_reference != GateReference::kReaching && gate_reference != GateReference::kSeed)
    return Status::invalid("gate_reference", "must be reaching or seed");
  if (mode == ClusterMode::kPaper && amplitude_gate && amplitude_threshold_db == 0.0f)
    return Status::invalid("amplitude_threshold_db",
                           "must be > 0 while amplitude_gate is on (a zero gate joins nothing)");
  if (mode == ClusterMode::kPaper && velocity_gate && velocity_threshold_mps == 0.0f)
    return Status::invalid("velocity_threshold_mps",
                           "must be > 0 while velocity_gate is on (a zero gate joins nothing)");
  if (min_strong_cluster_size < 1)
    return Status::invalid("min_strong_cluster_size", "must be >= 1");
  if (velocity_scale_s.has_value() && !finite_non_negative(*velocity_scale_s))
    return Status::invalid("velocity_scale_s", "must be >= 0 and finite");
  if (!finite_non_negative(min_box_range_m))
    return Status::invalid("min_box_range_m", "must be >= 0 and finite");
  if (!finite_non_negative(min_box_azimuth_rad))
    return Status::invalid("min_box_azimuth_rad", "must be >= 0 and finite");
  return Status::ok();
}

Status Clusterer::configure(const ClusterCapacity& capacity, const ClusterParams& params) {
  configured_ = false;
  if (capacity.max_plots < 1) return Status::invalid("max_plots", "must be >= 1");
  if (capacity.max_clusters < 1) return Status::invalid("max_clusters", "must be >= 1");
  FMCWTRACK_RETURN_IF_ERROR(params.validate());
  FMCWTRACK_RETURN_IF_ERROR(grid_.configure(capacity.max_plots));
  const std::size_t n = capacity.max_plots;
  wp_.assign(n, Plot());
  worig_.assign(n, 0);
  sp_.assign(n, SortedPlot{0.0f, 0.0f, 0.0f, 0.0f, 0.0f});
  core_.assign(n, 0);
  closed_.assign(n, 0);
  label_.assign(n, -1);
  claimer_.assign(n, kNone);
  claim_d2_.assign(n, 0.0);
  stack_.assign(n, 0);
  seeds_.assign(n, 0);
  cluster_size_.assign(n, 0);
  remap_.assign(n, kUnassigned);
  acc_.assign(capacity.max_clusters, FeatureAccumulator());
  capacity_ = capacity;
  params_ = params;
  configured_ = true;
  return Status::ok();
}

Status Clusterer::set_params(const ClusterParams& params) noexcept {
  FMCWTRACK_RETURN_IF_ERROR(params.validate());
  params_ = params;
  return Status::ok();
}

// Canonical seed order: amplitude descending, then (x, y, V) ascending, then input order (which
// only separates identical plots, so it cannot change the partition).
bool Clusterer::seed_before(std::uint32_t a, std::uint32_t b) const noexcept {
  if (sp_[a].a != sp_[b].a) return sp_[a].a > sp_[b].a;
  if (key_less(a, b)) return true;
  if (key_less(b, a)) return false;
  return worig_[grid_.order()[a]] < worig_[grid_.order()[b]];
}

// A non-core plot q, within eps of `from` and through the gates, is offered to `label`.
void Clusterer::consider_border(std::uint32_t q, std::uint32_t from, double d2,
                                std::int32_t label) noexcept {
  if (label_[q] < 0) {
    label_[q] = label;
    claimer_[q] = from;
    claim_d2_[q] = d2;
    return;
  }
  if (label_[q] < steal_from_ || claimer_[q] == q) return;  // earlier phase, or a seed
  if (d2 < claim_d2_[q] || (d2 == claim_d2_[q] && key_less(from, claimer_[q]))) {
    label_[q] = label;
    claimer_[q] = from;
    claim_d2_[q] = d2;
  }
}

void Clusterer::grow_core_cluster(std::uint32_t seed, std::int32_t label) noexcept {
  // Raw pointers: writes through the uint8 arrays could alias the vectors' own pointers and
  // force reloads in the inner loop.
  const SortedPlot* sp = sp_.data();
  const std::uint8_t* core = core_.data();
  std::uint8_t* closed = closed_.data();  // core and labelled: nothing left to do
  std::int32_t* lab = label_.data();
  std::uint32_t* stack = stack_.data();
  const double eps2 = eps2_;
  const bool seed_ref = use_seed_ref_;
  std::size_t top = 0;
  lab[seed] = label;
  closed[seed] = 1;
  claimer_[seed] = seed;
  claim_d2_[seed] = 0.0;
  stack[top++] = seed;
  while (top > 0) {
    const std::uint32_t p = stack[--top];
    const std::uint32_t ref = seed_ref ? seed : p;
    const double px = sp[p].x, py = sp[p].y, pz = sp[p].z;
    std::uint32_t rb[GridIndex::kMaxRuns], re[GridIndex::kMaxRuns];
    const int nruns = grid_.neighbour_runs(p, rb, re);
    for (int c = 0; c < nruns; ++c) {
      const std::uint32_t end = re[c];
      for (std::uint32_t t = rb[c]; t < end; ++t) {
        if (closed[t]) continue;  // also skips p itself
        const double dx = static_cast<double>(sp[t].x) - px, dy = static_cast<double>(sp[t].y) - py,
                     dz = static_cast<double>(sp[t].z) - pz;
        const double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > eps2 || !gates_pass(t, ref)) continue;
        if (core[t]) {
          lab[t] = label;
          closed[t] = 1;
          claimer_[t] = t;
          claim_d2_[t] = 0.0;
          stack[top++] = t;
        } else {
          consider_border(t, p, d2, label);
        }
      }
    }
  }
}

void Clusterer::grow_strong_cluster(std::uint32_t seed, std::int32_t label) noexcept {
  label_[seed] = label;
  claimer_[seed] = seed;
  claim_d2_[seed] = 0.0;
  const double px = sp_[seed].x, py = sp_[seed].y, pz = sp_[seed].z;
  std::uint32_t rb[GridIndex::kMaxRuns], re[GridIndex::kMaxRuns];
  const int nruns = grid_.neighbour_runs(seed, rb, re);
  for (int c = 0; c < nruns; ++c) {
    const std::uint32_t end = re[c];
    for (std::uint32_t t = rb[c]; t < end; ++t) {
      if (t == seed || core_[t]) continue;
      const double dx = static_cast<double>(sp_[t].x) - px, dy = static_cast<double>(sp_[t].y) - py,
                   dz = static_cast<double>(sp_[t].z) - pz;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > eps2_ || !gates_pass(t, seed)) continue;
      consider_border(t, seed, d2, label);
    }
  }
}

Status Clusterer::process(const Plot* plots, std::size_t n, ClusterFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "clusterer", "configure() first");
  if (out == nullptr) return Status::invalid("out", "is null");
  if (n > 0 && plots == nullptr) return Status::invalid("plots", "is null");
  if (out->labels.capacity() < capacity_.max_plots ||
      out->features.capacity() < capacity_.max_clusters)
    return Status::invalid("out", "reserve() it with the clusterer's capacity first");

  const bool paper = params_.mode == ClusterMode::kPaper;
  use_vgate_ = paper && params_.velocity_gate;
  use_agate_ = paper && params_.amplitude_gate;
  use_amp_rule_ = paper && params_.amplitude_noise_rule;
  use_seed_ref_ =
      paper && (use_vgate_ || use_agate_) && params_.gate_reference == GateReference::kSeed;
  const double eps = params_.eps_m;
  eps2_ = eps * eps;
  alpha_ = params_.effective_velocity_scale_s();
  const std::size_t min_pts = static_cast<std::size_t>(params_.min_pts);

  ClusterStats& st = out->stats;
  st = ClusterStats();
  out->features.clear();
  st.input_plots = n;
  const std::size_t m = n < capacity_.max_plots ? n : capacity_.max_plots;
  if (m < n) {
    st.plot_overflow = true;
    st.plots_dropped = n - m;
  }
  out->labels.resize_within_capacity(m);
  std::int32_t* labels = out->labels.data();

  // Finite plots, in input order, and the frame's mean amplitude.
  std::size_t nw = 0;
  std::int64_t sum_q = 0;  // amplitudes in fixed point: an exact, order-free sum
  for (std::size_t i = 0; i < m; ++i) {
    labels[i] = -1;
    const Plot& p = plots[i];
    if (!finite_plot(p)) {
      ++st.skipped_nonfinite;
      continue;
    }
    wp_[nw] = p;
    worig_[nw] = static_cast<std::uint32_t>(i);
    sum_q += quantize_db(p.amplitude_db);
    ++nw;
  }
  st.processed_plots = nw;
  if (nw == 0) return Status::ok();
  const auto n_q = static_cast<std::int64_t>(nw);
  st.mean_amplitude_db =
      static_cast<float>(static_cast<double>(sum_q) / static_cast<double>(nw) / kAmpScale);

  if (!grid_.build(wp_.data(), nw, eps * (1.0 + GridIndex::kCellMargin)))
    return Status::invalid("eps_m", "grid build failed");  // unreachable: validated
  // Scatter (sequential reads, independent writes) rather than gather: cheaper when the
  // frame does not fit in cache.
  const std::uint32_t* position = grid_.position();
  for (std::size_t w = 0; w < nw; ++w) {
    const Plot& p = wp_[w];
    // Clamped so that an absurd alpha * V cannot become Inf (Inf - Inf would hide a plot
    // from its own neighbourhood).
    const double z = std::min(std::max(alpha_ * p.velocity_mps, -kFloatMax), kFloatMax);
    sp_[position[w]] =
        SortedPlot{p.x_m, p.y_m, static_cast<float>(z), p.velocity_mps, p.amplitude_db};
  }
  std::fill(label_.begin(), label_.begin() + static_cast<std::ptrdiff_t>(nw), -1);
  std::fill(claimer_.begin(), claimer_.begin() + static_cast<std::ptrdiff_t>(nw), kNone);
  std::fill(closed_.begin(), closed_.begin() + static_cast<std::ptrdiff_t>(nw), std::uint8_t{0});

  // Core points: |N(p)| >= min_pts, p included; counting stops after the run that reaches
  // min_pts (the point's own row of cells comes first).
  std::size_t num_core = 0;
  for (std::uint32_t s = 0; s < nw; ++s) {
    const double px = sp_[s].x, py = sp_[s].y, pz = sp_[s].z;
    std::uint32_t rb[GridIndex::kMaxRuns], re[GridIndex::kMaxRuns];
    const int nruns = grid_.neighbour_runs(s, rb, re);
    std::size_t count = 0;
    for (int c = 0; c < nruns && count < min_pts; ++c) {
      const std::uint32_t end = re[c];
      std::size_t in_run = 0;  // branch-free: the compiler can vectorise it
      for (std::uint32_t t = rb[c]; t < end; ++t) {
        const double dx = static_cast<double>(sp_[t].x) - px,
                     dy = static_cast<double>(sp_[t].y) - py,
                     dz = static_cast<double>(sp_[t].z) - pz;
        in_run += dx * dx + dy * dy + dz * dz <= eps2_ ? 1u : 0u;
      }
      count += in_run;
    }
    core_[s] = count >= min_pts ? 1 : 0;
    num_core += core_[s];
  }
  st.core_plots = num_core;

  // Phase 1: clusters grown from core points.
  std::int32_t next = 0;
  steal_from_ = 0;
  if (use_seed_ref_) {
    std::size_t ns = 0;
    for (std::uint32_t s = 0; s < nw; ++s)
      if (core_[s]) seeds_[ns++] = s;
    std::sort(seeds_.begin(), seeds_.begin() + static_cast<std::ptrdiff_t>(ns),
              [this](std::uint32_t a, std::uint32_t b) { return seed_before(a, b); });
    for (std::size_t k = 0; k < ns; ++k)
      if (label_[seeds_[k]] < 0) grow_core_cluster(seeds_[k], next++);
  } else {
    for (std::uint32_t s = 0; s < nw; ++s)
      if (core_[s] && label_[s] < 0) grow_core_cluster(s, next++);
  }
  const std::int32_t first_strong = next;

  // Phase 2 (noise judgment): free, sparse plots with A >= mean A seed clusters of their own.
  if (use_amp_rule_) {
    std::size_t ns = 0;
    for (std::uint32_t s = 0; s < nw; ++s)
      if (!core_[s] && label_[s] < 0 && quantize_db(sp_[s].a) * n_q >= sum_q) seeds_[ns++] = s;
    std::sort(seeds_.begin(), seeds_.begin() + static_cast<std::ptrdiff_t>(ns),
              [this](std::uint32_t a, std::uint32_t b) { return seed_before(a, b); });
    steal_from_ = first_strong;
    for (std::size_t k = 0; k < ns; ++k)
      if (label_[seeds_[k]] < 0) grow_strong_cluster(seeds_[k], next++);
  }

  // Sizes; strong clusters below the minimum become noise.
  for (std::int32_t k = 0; k < next; ++k) {
    cluster_size_[static_cast<std::size_t>(k)] = 0;
    remap_[static_cast<std::size_t>(k)] = kUnassigned;
  }
  for (std::size_t s = 0; s < nw; ++s)
    if (label_[s] >= 0) ++cluster_size_[static_cast<std::size_t>(label_[s])];
  for (std::int32_t k = first_strong; k < next; ++k) {
    if (cluster_size_[static_cast<std::size_t>(k)] < params_.min_strong_cluster_size) {
      remap_[static_cast<std::size_t>(k)] = -1;
      ++st.dissolved_clusters;
    }
  }

  // Output labels, numbered by first plot in input order; clusters beyond capacity dropped.
  const auto max_clusters = static_cast<std::int32_t>(capacity_.max_clusters);
  std::int32_t next_out = 0;
  for (std::size_t w = 0; w < nw; ++w) {
    const std::int32_t l = label_[position[w]];
    std::int32_t out_label = -1;
    if (l >= 0) {
      std::int32_t& r = remap_[static_cast<std::size_t>(l)];
      if (r == kUnassigned) r = next_out++;
      out_label = r;
    }
    if (out_label >= max_clusters) {
      ++st.plots_in_dropped_clusters;
      out_label = -1;
    } else if (out_label < 0) {
      ++st.noise_plots;
    }
    labels[worig_[w]] = out_label;
  }
  const std::int32_t kept = next_out < max_clusters ? next_out : max_clusters;
  if (next_out > max_clusters) {
    st.cluster_overflow = true;
    st.clusters_dropped = static_cast<std::size_t>(next_out - max_clusters);
  }
  st.clusters = static_cast<std::size_t>(kept);

  out->features.resize_within_capacity(static_cast<std::size_t>(kept));
  compute_features(plots, labels, m, static_cast<std::size_t>(kept), params_.feature_params(),
                   acc_.data(), out->features.data());
  return Status::ok();
}

}  // namespace fmcwtrack
