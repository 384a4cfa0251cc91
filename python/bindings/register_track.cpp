// fmcwtrack._core: the tracker's parameters (TrackerParams, TrackerCapacity) and the assignment
// solver; the tracker runs inside PerceptionChain (register_chain.cpp).
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/track/assignment.hpp"
#include "fmcwtrack/track/tracker.hpp"

namespace fmcwtrack::bindings {

namespace {

const char* associator_name(Associator a) {
  return a == Associator::kMahalanobisGnn ? "mahalanobis_gnn" : "weighted_similarity";
}
const char* solver_name(AssignmentSolver s) {
  return s == AssignmentSolver::kGreedy ? "greedy" : "optimal";
}

py::tuple linear_sum_assignment(py::array_t<double, py::array::c_style | py::array::forcecast> cost,
                                bool maximize) {
  if (cost.ndim() != 2) raise_status(Status::invalid("cost", "must be a 2-D array"));
  const std::size_t nr = static_cast<std::size_t>(cost.shape(0));
  const std::size_t nc = static_cast<std::size_t>(cost.shape(1));
  std::vector<double> c(cost.data(), cost.data() + nr * nc);
  if (maximize)
    for (double& v : c) v = -v;
  std::vector<std::int32_t> a(nr, -1);
  if (nr > 0 && nc > 0) {
    LinearAssignment la;
    check(la.configure(nr, nc), "linear_sum_assignment");
    Status s;
    {
      py::gil_scoped_release release;
      s = la.solve(c.data(), nr, nc, a.data());
    }
    check(s, "linear_sum_assignment");
  }
  std::vector<std::int64_t> rows, cols;
  for (std::size_t i = 0; i < nr; ++i) {
    if (a[i] < 0) continue;
    rows.push_back(static_cast<std::int64_t>(i));
    cols.push_back(a[i]);
  }
  return py::make_tuple(py::array_t<std::int64_t>(rows.size(), rows.data()),
                        py::array_t<std::int64_t>(cols.size(), cols.data()));
}

}  // namespace

void register_track(py::module_& m) {
  py::class_<TrackerParams> p(m, "TrackerParams",
                              "Tunables of the tracker (cpp/include/fmcwtrack/track/"
                              "tracker_params.hpp); defaults are the C++ defaults.");
  p.def(py::init<>())
      .def_readwrite("w_distance", &TrackerParams::w_distance)
      .def_readwrite("w_velocity", &TrackerParams::w_velocity)
      .def_readwrite("w_area", &TrackerParams::w_area)
      .def_readwrite("w_overlap", &TrackerParams::w_overlap)
      .def_readwrite("w_amplitude", &TrackerParams::w_amplitude)
      .def_readwrite("d_thres_m", &TrackerParams::d_thres_m)
      .def_readwrite("v_thres_mps", &TrackerParams::v_thres_mps)
      .def_readwrite("area_thres_m2", &TrackerParams::area_thres_m2)
      .def_readwrite("acceptance_gate", &TrackerParams::acceptance_gate)
      .def_property(
          "associator",
          [](const TrackerParams& t) { return std::string(associator_name(t.associator)); },
          [](TrackerParams& t, const std::string& v) {
            if (v == "weighted_similarity") {
              t.associator = Associator::kWeightedSimilarity;
            } else if (v == "mahalanobis_gnn") {
              t.associator = Associator::kMahalanobisGnn;
            } else {
              raise_status(Status::invalid("associator",
                                           "must be 'weighted_similarity' or 'mahalanobis_gnn'"));
            }
          })
      .def_property(
          "solver", [](const TrackerParams& t) { return std::string(solver_name(t.solver)); },
          [](TrackerParams& t, const std::string& v) {
            if (v == "optimal") {
              t.solver = AssignmentSolver::kOptimal;
            } else if (v == "greedy") {
              t.solver = AssignmentSolver::kGreedy;
            } else {
              raise_status(Status::invalid("solver", "must be 'optimal' or 'greedy'"));
            }
          })
      .def_readwrite("gnn_gate_chi2", &TrackerParams::gnn_gate_chi2)
      .def_readwrite("accel_psd_m2_per_s3", &TrackerParams::accel_psd_m2_per_s3)
      .def_readwrite("shape_psd_m2_per_s", &TrackerParams::shape_psd_m2_per_s)
      .def_readwrite("meas_pos_sigma_m", &TrackerParams::meas_pos_sigma_m)
      .def_readwrite("meas_vr_sigma_mps", &TrackerParams::meas_vr_sigma_mps)
      .def_readwrite("meas_box_sigma_m", &TrackerParams::meas_box_sigma_m)
      .def_readwrite("tangential_prior_sigma_mps", &TrackerParams::tangential_prior_sigma_mps)
      .def_readwrite("xi", &TrackerParams::xi)
      .def_readwrite("meas_azimuth_sigma_rad", &TrackerParams::meas_azimuth_sigma_rad)
      .def_readwrite("init_pos_sigma_m", &TrackerParams::init_pos_sigma_m)
      .def_readwrite("init_box_sigma_m", &TrackerParams::init_box_sigma_m)
      .def_readwrite("confirm_hits", &TrackerParams::confirm_hits)
      .def_readwrite("confirm_window", &TrackerParams::confirm_window)
      .def_readwrite("delete_misses", &TrackerParams::delete_misses)
      .def_readwrite("max_coast_s", &TrackerParams::max_coast_s)
      .def_readwrite("merged_coast_s", &TrackerParams::merged_coast_s)
      .def_readwrite("fov_min_range_m", &TrackerParams::fov_min_range_m)
      .def_readwrite("fov_max_range_m", &TrackerParams::fov_max_range_m)
      .def_readwrite("fov_max_azimuth_rad", &TrackerParams::fov_max_azimuth_rad)
      .def_readwrite("moving_speed_mps", &TrackerParams::moving_speed_mps)
      .def_readwrite("moving_hysteresis_mps", &TrackerParams::moving_hysteresis_mps)
      .def_readwrite("moving_significance", &TrackerParams::moving_significance)
      .def_readwrite("amplitude_alpha", &TrackerParams::amplitude_alpha)
      .def_readwrite("birth_exclusion_m", &TrackerParams::birth_exclusion_m)
      .def_readwrite("fragment_margin_m", &TrackerParams::fragment_margin_m)
      .def_readwrite("duplicate_speed_mps", &TrackerParams::duplicate_speed_mps)
      .def_readwrite("box_centre_weight", &TrackerParams::box_centre_weight)
      .def_readwrite("static_merge_margin_m", &TrackerParams::static_merge_margin_m)
      .def_readwrite("static_merge_speed_mps", &TrackerParams::static_merge_speed_mps)
      .def_readwrite("moving_merge_margin_m", &TrackerParams::moving_merge_margin_m)
      .def_readwrite("moving_merge_speed_mps", &TrackerParams::moving_merge_speed_mps)
      .def_readwrite("moving_duplicate_max_hits", &TrackerParams::moving_duplicate_max_hits)
      .def_readwrite("moving_merge_min_doppler_mps", &TrackerParams::moving_merge_min_doppler_mps)
      .def_readwrite("hold_out_max_speed_mps", &TrackerParams::hold_out_max_speed_mps)
      .def_readwrite("extent_match_min_area_m2", &TrackerParams::extent_match_min_area_m2)
      .def_readwrite("extent_match_min_speed_mps", &TrackerParams::extent_match_min_speed_mps)
      .def_readwrite("extent_match_anchor_speed_mps", &TrackerParams::extent_match_anchor_speed_mps)
      .def_readwrite("extent_memory_s", &TrackerParams::extent_memory_s)
      .def_readwrite("containment_weight", &TrackerParams::containment_weight)
      .def_readwrite("containment_min_area_m2", &TrackerParams::containment_min_area_m2)
      .def_readwrite("containment_moving_only", &TrackerParams::containment_moving_only)
      .def(
          "validate", [](const TrackerParams& t) { check(t.validate(), "TrackerParams"); },
          "Raises StatusError naming the first invalid field.");

  py::class_<TrackerCapacity>(m, "TrackerCapacity", "Sizes fixed when the tracker is built.")
      .def(py::init<>())
      .def_readwrite("max_tracks", &TrackerCapacity::max_tracks)
      .def_readwrite("max_clusters", &TrackerCapacity::max_clusters)
      .def_readwrite("diagnostics", &TrackerCapacity::diagnostics);

  m.def("linear_sum_assignment", &linear_sum_assignment, py::arg("cost"),
        py::arg("maximize") = false,
        "Optimal rectangular assignment (Jonker-Volgenant), same contract as "
        "scipy.optimize.linear_sum_assignment: returns (row_ind, col_ind).");
}

}  // namespace fmcwtrack::bindings
