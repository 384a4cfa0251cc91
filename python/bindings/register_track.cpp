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
                              "tracker_params.hpp) by their flat names; defaults are the C++ "
                              "defaults.");
  p.def(py::init<>());
  // One property per flat name of tracker_param_fields() (the nested C++ field behind it).
  std::size_t n_fields = 0;
  const TrackerParamField* fields = tracker_param_fields(&n_fields);
  for (std::size_t i = 0; i < n_fields; ++i) {
    const TrackerParamField f = fields[i];
    switch (f.kind) {
      case TrackerParamField::kFloat:
        p.def_property(
            f.name, [f](TrackerParams& t) { return *static_cast<float*>(f.ref(t)); },
            [f](TrackerParams& t, float v) { *static_cast<float*>(f.ref(t)) = v; });
        break;
      case TrackerParamField::kInt:
        p.def_property(
            f.name, [f](TrackerParams& t) { return *static_cast<int*>(f.ref(t)); },
            [f](TrackerParams& t, int v) { *static_cast<int*>(f.ref(t)) = v; });
        break;
      case TrackerParamField::kBool:
        p.def_property(
            f.name, [f](TrackerParams& t) { return *static_cast<bool*>(f.ref(t)); },
            [f](TrackerParams& t, bool v) { *static_cast<bool*>(f.ref(t)) = v; });
        break;
      case TrackerParamField::kAssociator:
        p.def_property(
            f.name,
            [f](TrackerParams& t) {
              return std::string(associator_name(*static_cast<Associator*>(f.ref(t))));
            },
            [f](TrackerParams& t, const std::string& v) {
              Associator* a = static_cast<Associator*>(f.ref(t));
              if (v == "weighted_similarity") {
                *a = Associator::kWeightedSimilarity;
              } else if (v == "mahalanobis_gnn") {
                *a = Associator::kMahalanobisGnn;
              } else {
                raise_status(Status::invalid("associator",
                                             "must be 'weighted_similarity' or 'mahalanobis_gnn'"));
              }
            });
        break;
      case TrackerParamField::kSolver:
        p.def_property(
            f.name,
            [f](TrackerParams& t) {
              return std::string(solver_name(*static_cast<AssignmentSolver*>(f.ref(t))));
            },
            [f](TrackerParams& t, const std::string& v) {
              AssignmentSolver* s = static_cast<AssignmentSolver*>(f.ref(t));
              if (v == "optimal") {
                *s = AssignmentSolver::kOptimal;
              } else if (v == "greedy") {
                *s = AssignmentSolver::kGreedy;
              } else {
                raise_status(Status::invalid("solver", "must be 'optimal' or 'greedy'"));
              }
            });
        break;
    }
  }
  p.def_static("paper", &TrackerParams::paper,
               "The paper's Algorithm 2 alone: every extended-object rule disabled.")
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
