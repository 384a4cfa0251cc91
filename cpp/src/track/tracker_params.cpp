#include "fmcwtrack/track/tracker_params.hpp"

#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

namespace {
bool finite(float v) { return std::isfinite(v); }

// One table row: flat name, kind, the field of a TrackerParams.
#define FMCWTRACK_FIELD(name, kind, member)                                              \
  {                                                                                      \
#name, TrackerParamField::kind, [](TrackerParams & p) -> void* { return &p.member; } \
  }

const TrackerParamField kFields[] = {
    FMCWTRACK_FIELD(w_distance, kFloat, association.w_distance),
    FMCWTRACK_FIELD(w_velocity, kFloat, association.w_velocity),
    FMCWTRACK_FIELD(w_area, kFloat, association.w_area),
    FMCWTRACK_FIELD(w_overlap, kFloat, association.w_overlap),
    FMCWTRACK_FIELD(w_amplitude, kFloat, association.w_amplitude),
    FMCWTRACK_FIELD(d_thres_m, kFloat, association.d_thres_m),
    FMCWTRACK_FIELD(v_thres_mps, kFloat, association.v_thres_mps),
    FMCWTRACK_FIELD(area_thres_m2, kFloat, association.area_thres_m2),
    FMCWTRACK_FIELD(acceptance_gate, kFloat, association.acceptance_gate),
    FMCWTRACK_FIELD(associator, kAssociator, association.associator),
    FMCWTRACK_FIELD(solver, kSolver, association.solver),
    FMCWTRACK_FIELD(gnn_gate_chi2, kFloat, association.gnn_gate_chi2),
    FMCWTRACK_FIELD(accel_psd_m2_per_s3, kFloat, filter.accel_psd_m2_per_s3),
    FMCWTRACK_FIELD(shape_psd_m2_per_s, kFloat, filter.shape_psd_m2_per_s),
    FMCWTRACK_FIELD(meas_pos_sigma_m, kFloat, filter.meas_pos_sigma_m),
    FMCWTRACK_FIELD(meas_vr_sigma_mps, kFloat, filter.meas_vr_sigma_mps),
    FMCWTRACK_FIELD(meas_box_sigma_m, kFloat, filter.meas_box_sigma_m),
    FMCWTRACK_FIELD(tangential_prior_sigma_mps, kFloat, filter.tangential_prior_sigma_mps),
    FMCWTRACK_FIELD(xi, kFloat, filter.xi),
    FMCWTRACK_FIELD(meas_azimuth_sigma_rad, kFloat, filter.meas_azimuth_sigma_rad),
    FMCWTRACK_FIELD(init_pos_sigma_m, kFloat, filter.init_pos_sigma_m),
    FMCWTRACK_FIELD(init_box_sigma_m, kFloat, filter.init_box_sigma_m),
    FMCWTRACK_FIELD(amplitude_tau_s, kFloat, filter.amplitude_tau_s),
    FMCWTRACK_FIELD(confirm_hits, kInt, management.confirm_hits),
    FMCWTRACK_FIELD(confirm_window, kInt, management.confirm_window),
    FMCWTRACK_FIELD(confirm_max_s, kFloat, management.confirm_max_s),
    FMCWTRACK_FIELD(max_coast_s, kFloat, management.max_coast_s),
    FMCWTRACK_FIELD(fov_min_range_m, kFloat, management.fov_min_range_m),
    FMCWTRACK_FIELD(fov_max_range_m, kFloat, management.fov_max_range_m),
    FMCWTRACK_FIELD(fov_max_azimuth_rad, kFloat, management.fov_max_azimuth_rad),
    FMCWTRACK_FIELD(moving_speed_mps, kFloat, management.moving_speed_mps),
    FMCWTRACK_FIELD(moving_hysteresis_mps, kFloat, management.moving_hysteresis_mps),
    FMCWTRACK_FIELD(moving_significance, kFloat, management.moving_significance),
    FMCWTRACK_FIELD(box_centre_enabled, kBool, box_centre.enabled),
    FMCWTRACK_FIELD(box_centre_weight, kFloat, box_centre.weight),
    FMCWTRACK_FIELD(extent_memory_enabled, kBool, extent_memory.enabled),
    FMCWTRACK_FIELD(extent_memory_s, kFloat, extent_memory.memory_s),
    FMCWTRACK_FIELD(extent_match_enabled, kBool, extent_match.enabled),
    FMCWTRACK_FIELD(extent_match_min_area_m2, kFloat, extent_match.min_area_m2),
    FMCWTRACK_FIELD(extent_match_min_speed_mps, kFloat, extent_match.min_speed_mps),
    FMCWTRACK_FIELD(extent_match_anchor_speed_mps, kFloat, extent_match.anchor_speed_mps),
    FMCWTRACK_FIELD(containment_enabled, kBool, containment.enabled),
    FMCWTRACK_FIELD(containment_weight, kFloat, containment.weight),
    FMCWTRACK_FIELD(containment_moving_only, kBool, containment.moving_only),
    FMCWTRACK_FIELD(containment_min_area_m2, kFloat, containment.min_area_m2),
    FMCWTRACK_FIELD(fragments_enabled, kBool, fragments.enabled),
    FMCWTRACK_FIELD(fragment_margin_m, kFloat, fragments.margin_m),
    FMCWTRACK_FIELD(static_merge_enabled, kBool, static_merge.enabled),
    FMCWTRACK_FIELD(static_merge_margin_m, kFloat, static_merge.margin_m),
    FMCWTRACK_FIELD(static_merge_speed_mps, kFloat, static_merge.speed_mps),
    FMCWTRACK_FIELD(static_extent_enabled, kBool, static_extent.enabled),
    FMCWTRACK_FIELD(static_extent_max_length_m, kFloat, static_extent.max_length_m),
    FMCWTRACK_FIELD(static_extent_max_width_m, kFloat, static_extent.max_width_m),
    FMCWTRACK_FIELD(static_extent_min_length_m, kFloat, static_extent.min_length_m),
    FMCWTRACK_FIELD(static_extent_gap_m, kFloat, static_extent.gap_m),
    FMCWTRACK_FIELD(static_extent_line_width_m, kFloat, static_extent.line_width_m),
    FMCWTRACK_FIELD(static_extent_doppler_mps, kFloat, static_extent.doppler_mps),
    FMCWTRACK_FIELD(moving_merge_enabled, kBool, moving_merge.enabled),
    FMCWTRACK_FIELD(moving_merge_margin_m, kFloat, moving_merge.margin_m),
    FMCWTRACK_FIELD(moving_merge_speed_mps, kFloat, moving_merge.speed_mps),
    FMCWTRACK_FIELD(moving_duplicate_max_hits, kInt, moving_merge.duplicate_max_hits),
    FMCWTRACK_FIELD(moving_merge_min_doppler_mps, kFloat, moving_merge.min_doppler_mps),
    FMCWTRACK_FIELD(hold_out_enabled, kBool, hold_out.enabled),
    FMCWTRACK_FIELD(hold_out_max_speed_mps, kFloat, hold_out.max_speed_mps),
    FMCWTRACK_FIELD(duplicates_enabled, kBool, duplicates.enabled),
    FMCWTRACK_FIELD(duplicate_speed_mps, kFloat, duplicates.speed_mps),
    FMCWTRACK_FIELD(birth_exclusion_enabled, kBool, birth_exclusion.enabled),
    FMCWTRACK_FIELD(birth_exclusion_m, kFloat, birth_exclusion.radius_m),
    FMCWTRACK_FIELD(merged_coast_enabled, kBool, merged_coast.enabled),
    FMCWTRACK_FIELD(merged_coast_s, kFloat, merged_coast.coast_s),
    FMCWTRACK_FIELD(motion_enabled, kBool, motion.enabled),
    FMCWTRACK_FIELD(motion_start_travel_m, kFloat, motion.start_travel_m),
    FMCWTRACK_FIELD(motion_stopped_coast_s, kFloat, motion.stopped_coast_s),
    FMCWTRACK_FIELD(motion_static_coast_s, kFloat, motion.static_coast_s),
    FMCWTRACK_FIELD(motion_stopped_accel_psd_m2_per_s3, kFloat, motion.stopped_accel_psd_m2_per_s3),
    FMCWTRACK_FIELD(motion_static_accel_psd_m2_per_s3, kFloat, motion.static_accel_psd_m2_per_s3),
    FMCWTRACK_FIELD(motion_velocity_sigma_scale, kFloat, motion.velocity_sigma_scale),
    FMCWTRACK_FIELD(motion_occupied_radius_m, kFloat, motion.occupied_radius_m),
    FMCWTRACK_FIELD(stop_model_enabled, kBool, stop_model.enabled),
    FMCWTRACK_FIELD(stop_model_velocity_sigma_mps, kFloat, stop_model.velocity_sigma_mps),
    FMCWTRACK_FIELD(stop_model_min_age_s, kFloat, stop_model.min_age_s),
};
#undef FMCWTRACK_FIELD

Status check_association(const AssociationParams& a) noexcept {
  const float w[5] = {a.w_distance, a.w_velocity, a.w_area, a.w_overlap, a.w_amplitude};
  const char* names[5] = {"w_distance", "w_velocity", "w_area", "w_overlap", "w_amplitude"};
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) {
    if (!finite(w[i]) || w[i] < 0.0f) return Status::invalid(names[i], "weight must be >= 0");
    sum += static_cast<double>(w[i]);
  }
  if (std::fabs(sum - 1.0) > 1e-4)
    return Status::invalid("w_distance+w_velocity+w_area+w_overlap+w_amplitude",
                           "weights must sum to 1");
  if (!finite(a.d_thres_m) || a.d_thres_m <= 0.0f)
    return Status::invalid("d_thres_m", "must be > 0");
  if (!finite(a.v_thres_mps) || a.v_thres_mps <= 0.0f)
    return Status::invalid("v_thres_mps", "must be > 0");
  if (!finite(a.area_thres_m2) || a.area_thres_m2 <= 0.0f)
    return Status::invalid("area_thres_m2", "must be > 0");
  if (!finite(a.acceptance_gate) || a.acceptance_gate <= 0.0f || a.acceptance_gate > 1.0f)
    return Status::invalid("acceptance_gate", "must be in (0, 1]");
  if (a.associator != Associator::kWeightedSimilarity &&
      a.associator != Associator::kMahalanobisGnn)
    return Status::invalid("associator", "unknown associator");
  if (a.solver != AssignmentSolver::kOptimal && a.solver != AssignmentSolver::kGreedy)
    return Status::invalid("solver", "unknown solver");
  if (!finite(a.gnn_gate_chi2) || a.gnn_gate_chi2 <= 0.0f)
    return Status::invalid("gnn_gate_chi2", "must be > 0");
  return Status::ok();
}

Status check_filter(const FilterParams& f) noexcept {
  if (!finite(f.accel_psd_m2_per_s3) || f.accel_psd_m2_per_s3 <= 0.0f)
    return Status::invalid("accel_psd_m2_per_s3", "must be > 0");
  if (!finite(f.shape_psd_m2_per_s) || f.shape_psd_m2_per_s < 0.0f)
    return Status::invalid("shape_psd_m2_per_s", "must be >= 0");
  const float pos[] = {f.meas_pos_sigma_m,           f.meas_vr_sigma_mps, f.meas_box_sigma_m,
                       f.tangential_prior_sigma_mps, f.init_pos_sigma_m,  f.init_box_sigma_m};
  const char* pos_names[] = {"meas_pos_sigma_m",           "meas_vr_sigma_mps", "meas_box_sigma_m",
                             "tangential_prior_sigma_mps", "init_pos_sigma_m",  "init_box_sigma_m"};
  for (int i = 0; i < 6; ++i)
    if (!finite(pos[i]) || pos[i] <= 0.0f) return Status::invalid(pos_names[i], "must be > 0");
  if (!finite(f.xi) || f.xi < 0.0f || f.xi > 1.0f)
    return Status::invalid("xi", "must be in [0, 1]");
  if (!finite(f.meas_azimuth_sigma_rad) || f.meas_azimuth_sigma_rad < 0.0f ||
      f.meas_azimuth_sigma_rad > 1.0f)
    return Status::invalid("meas_azimuth_sigma_rad", "must be in [0, 1]");
  return Status::ok();
}

Status check_management(const ManagementParams& m) noexcept {
  if (m.confirm_hits < 1) return Status::invalid("confirm_hits", "must be >= 1");
  if (m.confirm_window < m.confirm_hits || m.confirm_window > 32)
    return Status::invalid("confirm_window", "must be in [confirm_hits, 32]");
  if (!finite(m.confirm_max_s) || m.confirm_max_s <= 0.0f)
    return Status::invalid("confirm_max_s", "must be > 0");
  if (!finite(m.max_coast_s) || m.max_coast_s <= 0.0f)
    return Status::invalid("max_coast_s", "must be > 0");
  return Status::ok();
}

Status check_fov_and_moving(const ManagementParams& m) noexcept {
  if (!finite(m.fov_min_range_m) || m.fov_min_range_m < 0.0f)
    return Status::invalid("fov_min_range_m", "must be >= 0");
  if (!finite(m.fov_max_range_m) || m.fov_max_range_m <= m.fov_min_range_m)
    return Status::invalid("fov_max_range_m", "must be > fov_min_range_m");
  if (!finite(m.fov_max_azimuth_rad) || m.fov_max_azimuth_rad <= 0.0f ||
      m.fov_max_azimuth_rad > static_cast<float>(kPi))
    return Status::invalid("fov_max_azimuth_rad", "must be in (0, pi]");
  if (!finite(m.moving_speed_mps) || m.moving_speed_mps < 0.0f)
    return Status::invalid("moving_speed_mps", "must be >= 0");
  if (!finite(m.moving_significance) || m.moving_significance < 0.0f)
    return Status::invalid("moving_significance", "must be >= 0 and finite");
  if (!finite(m.moving_hysteresis_mps) || m.moving_hysteresis_mps < 0.0f ||
      m.moving_hysteresis_mps > m.moving_speed_mps)
    return Status::invalid("moving_hysteresis_mps", "must be in [0, moving_speed_mps]");
  return Status::ok();
}

Status check_motion(const MotionStateParams& m) noexcept {
  const struct {
    float v;
    const char* name;
  } positive[] = {
      {m.stopped_coast_s, "motion_stopped_coast_s"},
      {m.static_coast_s, "motion_static_coast_s"},
      {m.stopped_accel_psd_m2_per_s3, "motion_stopped_accel_psd_m2_per_s3"},
      {m.static_accel_psd_m2_per_s3, "motion_static_accel_psd_m2_per_s3"},
  };
  for (const auto& r : positive)
    if (!finite(r.v) || r.v <= 0.0f) return Status::invalid(r.name, "must be > 0");
  if (!finite(m.start_travel_m) || m.start_travel_m < 0.0f)
    return Status::invalid("motion_start_travel_m", "must be >= 0");
  if (!finite(m.occupied_radius_m) || m.occupied_radius_m < 0.0f)
    return Status::invalid("motion_occupied_radius_m", "must be >= 0");
  if (!finite(m.velocity_sigma_scale) || m.velocity_sigma_scale < 0.0f)
    return Status::invalid("motion_velocity_sigma_scale", "must be >= 0");
  return Status::ok();
}

Status check_stop_model(const StopModelParams& m) noexcept {
  if (!finite(m.velocity_sigma_mps) || m.velocity_sigma_mps <= 0.0f)
    return Status::invalid("stop_model_velocity_sigma_mps", "must be > 0");
  if (!finite(m.min_age_s) || m.min_age_s < 0.0f)
    return Status::invalid("stop_model_min_age_s", "must be >= 0");
  return Status::ok();
}

// A value >= 0 (finite); `upper` > 0 also bounds it.
Status non_negative(float v, const char* name, float upper = 0.0f) noexcept {
  if (upper > 0.0f) {
    if (!finite(v) || v < 0.0f || v > upper) {
      return Status::invalid(name, upper == 1.0f    ? "must be in [0, 1]"
                                   : upper == 60.0f ? "must be in [0, 60]"
                                                    : "out of range");
    }
    return Status::ok();
  }
  if (!finite(v) || v < 0.0f) return Status::invalid(name, "must be >= 0");
  return Status::ok();
}

}  // namespace

const TrackerParamField* tracker_param_fields(std::size_t* count) noexcept {
  *count = sizeof(kFields) / sizeof(kFields[0]);
  return kFields;
}

Status TrackerCapacity::validate() const noexcept {
  constexpr std::size_t kMaxElements = std::size_t{1} << 26;
  if (max_tracks < 1) return Status::invalid("max_tracks", "must be >= 1");
  if (max_clusters < 1) return Status::invalid("max_clusters", "must be >= 1");
  // Division, not a product: no overflow with a 32-bit size_t.
  if (max_tracks > 65536 || max_clusters > 65536 || max_tracks > kMaxElements / max_clusters)
    return Status::invalid("max_tracks", "max_tracks * max_clusters exceeds 2^26");
  return Status::ok();
}

TrackerParams TrackerParams::paper() noexcept {
  TrackerParams p;
  p.box_centre.enabled = false;
  p.extent_memory.enabled = false;
  p.extent_match.enabled = false;
  p.containment.enabled = false;
  p.fragments.enabled = false;
  p.static_merge.enabled = false;
  p.static_extent.enabled = false;
  p.moving_merge.enabled = false;
  p.hold_out.enabled = false;
  p.duplicates.enabled = false;
  p.birth_exclusion.enabled = false;
  p.merged_coast.enabled = false;
  p.motion.enabled = false;
  p.stop_model.enabled = false;
  return p;
}

Status TrackerParams::validate() const noexcept {
  FMCWTRACK_RETURN_IF_ERROR(check_association(association));
  FMCWTRACK_RETURN_IF_ERROR(check_filter(filter));
  FMCWTRACK_RETURN_IF_ERROR(check_management(management));
  FMCWTRACK_RETURN_IF_ERROR(non_negative(merged_coast.coast_s, "merged_coast_s", 60.0f));
  FMCWTRACK_RETURN_IF_ERROR(check_fov_and_moving(management));
  if (!finite(filter.amplitude_tau_s) || filter.amplitude_tau_s <= 0.0f)
    return Status::invalid("amplitude_tau_s", "must be > 0");
  FMCWTRACK_RETURN_IF_ERROR(check_motion(motion));
  FMCWTRACK_RETURN_IF_ERROR(check_stop_model(stop_model));
  const struct {
    float v;
    const char* name;
    float upper;
  } rules[] = {
      {birth_exclusion.radius_m, "birth_exclusion_m", 0.0f},
      {duplicates.speed_mps, "duplicate_speed_mps", 0.0f},
      {fragments.margin_m, "fragment_margin_m", 0.0f},
      {box_centre.weight, "box_centre_weight", 1.0f},
      {static_merge.margin_m, "static_merge_margin_m", 0.0f},
      {moving_merge.margin_m, "moving_merge_margin_m", 0.0f},
      {moving_merge.speed_mps, "moving_merge_speed_mps", 0.0f},
      {moving_merge.min_doppler_mps, "moving_merge_min_doppler_mps", 0.0f},
      {hold_out.max_speed_mps, "hold_out_max_speed_mps", 0.0f},
  };
  for (const auto& r : rules) FMCWTRACK_RETURN_IF_ERROR(non_negative(r.v, r.name, r.upper));
  if (moving_merge.duplicate_max_hits < 0)
    return Status::invalid("moving_duplicate_max_hits", "must be >= 0");
  const struct {
    float v;
    const char* name;
    float upper;
  } more[] = {
      {extent_match.min_area_m2, "extent_match_min_area_m2", 0.0f},
      {extent_match.min_speed_mps, "extent_match_min_speed_mps", 0.0f},
      {extent_match.anchor_speed_mps, "extent_match_anchor_speed_mps", 0.0f},
      {static_merge.speed_mps, "static_merge_speed_mps", 0.0f},
      {extent_memory.memory_s, "extent_memory_s", 0.0f},
      {containment.weight, "containment_weight", 1.0f},
      {containment.min_area_m2, "containment_min_area_m2", 0.0f},
      {static_extent.max_length_m, "static_extent_max_length_m", 0.0f},
      {static_extent.max_width_m, "static_extent_max_width_m", 0.0f},
      {static_extent.min_length_m, "static_extent_min_length_m", 0.0f},
      {static_extent.gap_m, "static_extent_gap_m", 0.0f},
      {static_extent.line_width_m, "static_extent_line_width_m", 0.0f},
      {static_extent.doppler_mps, "static_extent_doppler_mps", 0.0f},
  };
  for (const auto& r : more) FMCWTRACK_RETURN_IF_ERROR(non_negative(r.v, r.name, r.upper));
  if (static_extent.max_length_m > 0.0f && static_extent.max_width_m > static_extent.max_length_m)
    return Status::invalid("static_extent_max_width_m", "must be <= static_extent_max_length_m");
  return Status::ok();
}

}  // namespace fmcwtrack
