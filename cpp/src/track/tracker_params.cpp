#include "fmcwtrack/track/tracker_params.hpp"

#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

namespace {
bool finite(float v) { return std::isfinite(v); }
}  // namespace

Status TrackerParams::validate() const noexcept {
  const float w[5] = {w_distance, w_velocity, w_area, w_overlap, w_amplitude};
  const char* names[5] = {"w_distance", "w_velocity", "w_area", "w_overlap", "w_amplitude"};
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) {
    if (!finite(w[i]) || w[i] < 0.0f) return Status::invalid(names[i], "weight must be >= 0");
    sum += static_cast<double>(w[i]);
  }
  if (std::fabs(sum - 1.0) > 1e-4)
    return Status::invalid("w_distance+w_velocity+w_area+w_overlap+w_amplitude",
                           "weights must sum to 1");
  if (!finite(d_thres_m) || d_thres_m <= 0.0f) return Status::invalid("d_thres_m", "must be > 0");
  if (!finite(v_thres_mps) || v_thres_mps <= 0.0f)
    return Status::invalid("v_thres_mps", "must be > 0");
  if (!finite(area_thres_m2) || area_thres_m2 <= 0.0f)
    return Status::invalid("area_thres_m2", "must be > 0");
  if (!finite(acceptance_gate) || acceptance_gate <= 0.0f || acceptance_gate > 1.0f)
    return Status::invalid("acceptance_gate", "must be in (0, 1]");
  if (associator != Associator::kWeightedSimilarity && associator != Associator::kMahalanobisGnn)
    return Status::invalid("associator", "unknown associator");
  if (solver != AssignmentSolver::kOptimal && solver != AssignmentSolver::kGreedy)
    return Status::invalid("solver", "unknown solver");
  if (!finite(gnn_gate_chi2) || gnn_gate_chi2 <= 0.0f)
    return Status::invalid("gnn_gate_chi2", "must be > 0");
  if (!finite(accel_psd_m2_per_s3) || accel_psd_m2_per_s3 <= 0.0f)
    return Status::invalid("accel_psd_m2_per_s3", "must be > 0");
  if (!finite(shape_psd_m2_per_s) || shape_psd_m2_per_s < 0.0f)
    return Status::invalid("shape_psd_m2_per_s", "must be >= 0");
  const float pos[] = {meas_pos_sigma_m,           meas_vr_sigma_mps, meas_box_sigma_m,
                       tangential_prior_sigma_mps, init_pos_sigma_m,  init_box_sigma_m};
  const char* pos_names[] = {"meas_pos_sigma_m",           "meas_vr_sigma_mps", "meas_box_sigma_m",
                             "tangential_prior_sigma_mps", "init_pos_sigma_m",  "init_box_sigma_m"};
  for (int i = 0; i < 6; ++i)
    if (!finite(pos[i]) || pos[i] <= 0.0f) return Status::invalid(pos_names[i], "must be > 0");
  if (!finite(xi) || xi < 0.0f || xi > 1.0f) return Status::invalid("xi", "must be in [0, 1]");
  if (!finite(meas_azimuth_sigma_rad) || meas_azimuth_sigma_rad < 0.0f ||
      meas_azimuth_sigma_rad > 1.0f)
    return Status::invalid("meas_azimuth_sigma_rad", "must be in [0, 1]");
  if (confirm_hits < 1) return Status::invalid("confirm_hits", "must be >= 1");
  if (confirm_window < confirm_hits || confirm_window > 32)
    return Status::invalid("confirm_window", "must be in [confirm_hits, 32]");
  if (delete_misses < 1) return Status::invalid("delete_misses", "must be >= 1");
  if (!finite(max_coast_s) || max_coast_s <= 0.0f)
    return Status::invalid("max_coast_s", "must be > 0");
  if (!finite(merged_coast_s) || merged_coast_s < 0.0f || merged_coast_s > 60.0f)
    return Status::invalid("merged_coast_s", "must be in [0, 60]");
  if (!finite(fov_min_range_m) || fov_min_range_m < 0.0f)
    return Status::invalid("fov_min_range_m", "must be >= 0");
  if (!finite(fov_max_range_m) || fov_max_range_m <= fov_min_range_m)
    return Status::invalid("fov_max_range_m", "must be > fov_min_range_m");
  if (!finite(fov_max_azimuth_rad) || fov_max_azimuth_rad <= 0.0f ||
      fov_max_azimuth_rad > static_cast<float>(kPi))
    return Status::invalid("fov_max_azimuth_rad", "must be in (0, pi]");
  if (!finite(moving_speed_mps) || moving_speed_mps < 0.0f)
    return Status::invalid("moving_speed_mps", "must be >= 0");
  if (!finite(moving_significance) || moving_significance < 0.0f)
    return Status::invalid("moving_significance", "must be >= 0 and finite");
  if (!finite(moving_hysteresis_mps) || moving_hysteresis_mps < 0.0f ||
      moving_hysteresis_mps > moving_speed_mps)
    return Status::invalid("moving_hysteresis_mps", "must be in [0, moving_speed_mps]");
  if (!finite(amplitude_alpha) || amplitude_alpha <= 0.0f || amplitude_alpha > 1.0f)
    return Status::invalid("amplitude_alpha", "must be in (0, 1]");
  if (!finite(birth_exclusion_m) || birth_exclusion_m < 0.0f)
    return Status::invalid("birth_exclusion_m", "must be >= 0");
  if (!finite(duplicate_speed_mps) || duplicate_speed_mps < 0.0f)
    return Status::invalid("duplicate_speed_mps", "must be >= 0");
  if (!finite(fragment_margin_m) || fragment_margin_m < 0.0f)
    return Status::invalid("fragment_margin_m", "must be >= 0");
  if (!finite(box_centre_weight) || box_centre_weight < 0.0f || box_centre_weight > 1.0f)
    return Status::invalid("box_centre_weight", "must be in [0, 1]");
  if (!finite(static_merge_margin_m) || static_merge_margin_m < 0.0f)
    return Status::invalid("static_merge_margin_m", "must be >= 0");
  if (!finite(moving_merge_margin_m) || moving_merge_margin_m < 0.0f)
    return Status::invalid("moving_merge_margin_m", "must be >= 0");
  if (!finite(moving_merge_speed_mps) || moving_merge_speed_mps < 0.0f)
    return Status::invalid("moving_merge_speed_mps", "must be >= 0");
  if (!finite(moving_merge_min_doppler_mps) || moving_merge_min_doppler_mps < 0.0f)
    return Status::invalid("moving_merge_min_doppler_mps", "must be >= 0");
  if (!finite(hold_out_max_speed_mps) || hold_out_max_speed_mps < 0.0f)
    return Status::invalid("hold_out_max_speed_mps", "must be >= 0");
  if (moving_duplicate_max_hits < 0)
    return Status::invalid("moving_duplicate_max_hits", "must be >= 0");
  if (!finite(extent_match_min_area_m2) || extent_match_min_area_m2 < 0.0f)
    return Status::invalid("extent_match_min_area_m2", "must be >= 0");
  if (!finite(extent_match_min_speed_mps) || extent_match_min_speed_mps < 0.0f)
    return Status::invalid("extent_match_min_speed_mps", "must be >= 0");
  if (!finite(extent_match_anchor_speed_mps) || extent_match_anchor_speed_mps < 0.0f)
    return Status::invalid("extent_match_anchor_speed_mps", "must be >= 0");
  if (!finite(static_merge_speed_mps) || static_merge_speed_mps < 0.0f)
    return Status::invalid("static_merge_speed_mps", "must be >= 0");
  if (!finite(extent_memory_s) || extent_memory_s < 0.0f)
    return Status::invalid("extent_memory_s", "must be >= 0");
  if (!finite(containment_weight) || containment_weight < 0.0f || containment_weight > 1.0f)
    return Status::invalid("containment_weight", "must be in [0, 1]");
  if (!finite(containment_min_area_m2) || containment_min_area_m2 < 0.0f)
    return Status::invalid("containment_min_area_m2", "must be >= 0");
  return Status::ok();
}

}  // namespace fmcwtrack
