// fmcwtrack._core: the tracker (TrackerParams, TrackerCapacity, Tracker) and the assignment solver.
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/pipeline.hpp"
#include "fmcwtrack/track/assignment.hpp"
#include "fmcwtrack/track/tracker.hpp"
#include "track_arrays.hpp"

namespace fmcwtrack::bindings {

py::dict track_arrays(const TrackFrame& frame) {
  const std::size_t m = frame.tracks.size();
  py::array_t<std::uint64_t> id(m);
  py::array_t<std::uint8_t> status(m);
  py::array_t<bool> moving(m);
  py::array_t<float> state({m, std::size_t{8}});
  py::array_t<float> cov({m, std::size_t{8}, std::size_t{8}});
  py::array_t<float> world({m, std::size_t{2}});
  py::array_t<float> amp(m);
  py::array_t<std::int32_t> age(m), hits(m), misses(m), cluster(m);
  for (std::size_t i = 0; i < m; ++i) {
    const TrackRecord& r = frame.tracks[i];
    id.mutable_at(i) = r.id;
    status.mutable_at(i) = static_cast<std::uint8_t>(r.status);
    moving.mutable_at(i) = r.moving;
    std::memcpy(state.mutable_data(i, 0), r.state, sizeof(r.state));
    std::memcpy(cov.mutable_data(i, 0, 0), r.covariance, sizeof(r.covariance));
    world.mutable_at(i, 0) = r.world_x_m;
    world.mutable_at(i, 1) = r.world_y_m;
    amp.mutable_at(i) = r.amplitude_db;
    age.mutable_at(i) = r.age;
    hits.mutable_at(i) = r.hits;
    misses.mutable_at(i) = r.misses;
    cluster.mutable_at(i) = r.cluster;
  }
  py::dict d;
  d["id"] = id;
  d["status"] = status;
  d["moving"] = moving;
  d["state"] = state;
  d["covariance"] = cov;
  d["world"] = world;
  d["amplitude"] = amp;
  d["age"] = age;
  d["hits"] = hits;
  d["misses"] = misses;
  d["cluster"] = cluster;
  return d;
}

namespace {

const char* associator_name(Associator a) {
  return a == Associator::kMahalanobisGnn ? "mahalanobis_gnn" : "weighted_similarity";
}
const char* solver_name(AssignmentSolver s) {
  return s == AssignmentSolver::kGreedy ? "greedy" : "optimal";
}

// Columns of the (n, 12) feature arrays exchanged with Python, in ClusterFeatures order.
constexpr int kFeatureColumns = 12;

class PyTracker {
 public:
  PyTracker(const TrackerCapacity& capacity, const TrackerParams& params,
            const ClusterParams& cluster_params) {
    cluster_capacity_.max_plots = 1024;
    cluster_capacity_.max_clusters = capacity.max_clusters;
    const Status s = pipeline_.configure(cluster_capacity_, cluster_params, capacity, params);
    check(s, "Tracker");
    frame_.configure(capacity);
    buffer_.resize(capacity.max_clusters);
  }

  // One frame of plots: clustering (Algorithm 1) then tracking, both in C++.
  py::dict step_plots(py::array_t<float, py::array::c_style | py::array::forcecast> x,
                      py::array_t<float, py::array::c_style | py::array::forcecast> y,
                      py::array_t<float, py::array::c_style | py::array::forcecast> velocity,
                      py::array_t<float, py::array::c_style | py::array::forcecast> amplitude,
                      double time_s, py::object ego) {
    const std::size_t n = static_cast<std::size_t>(x.size());
    if (x.ndim() != 1 || y.ndim() != 1 || velocity.ndim() != 1 || amplitude.ndim() != 1 ||
        static_cast<std::size_t>(y.size()) != n || static_cast<std::size_t>(velocity.size()) != n ||
        static_cast<std::size_t>(amplitude.size()) != n)
      raise_status(Status::invalid("plots", "x, y, velocity, amplitude: 1-D, same length"));
    if (n > cluster_capacity_.max_plots) {
      std::size_t cap = cluster_capacity_.max_plots;
      while (cap < n) cap *= 2;
      cluster_capacity_.max_plots = cap;
      check(pipeline_.resize_clusterer(cluster_capacity_), "Tracker");
    }
    if (plots_.size() < n) plots_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      plots_[i] = Plot{x.data()[i], y.data()[i], amplitude.data()[i], velocity.data()[i]};
    EgoMotion e;
    const EgoMotion* ep = parse_ego(ego, &e);
    Status s;
    {
      py::gil_scoped_release release;
      const auto t0 = std::chrono::steady_clock::now();
      s = pipeline_.step(plots_.data(), n, time_s, ep, &frame_);
      last_step_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now() - t0)
                          .count();
    }
    check(s, "Tracker.step");
    py::dict d = result();
    const auto& labels = pipeline_.clusters().labels;
    d["labels"] = py::array_t<std::int32_t>(labels.size(), labels.data());
    d["num_clusters"] = pipeline_.clusters().features.size();
    return d;
  }

  static const EgoMotion* parse_ego(py::object ego, EgoMotion* e) {
    if (ego.is_none()) return nullptr;
    const auto v = ego.cast<std::vector<double>>();
    if (v.size() != 3) raise_status(Status::invalid("ego", "must be (vx, vy, yaw_rate)"));
    e->vx_mps = static_cast<float>(v[0]);
    e->vy_mps = static_cast<float>(v[1]);
    e->yaw_rate_rad_per_s = static_cast<float>(v[2]);
    return e;
  }

  py::dict step(py::array_t<double, py::array::c_style | py::array::forcecast> features,
                double time_s, py::object ego) {
    if (features.ndim() != 2 || features.shape(1) != kFeatureColumns)
      raise_status(Status::invalid("features", "must be an (n, 12) array of cluster features"));
    const std::size_t n = static_cast<std::size_t>(features.shape(0));
    if (n > buffer_.size()) buffer_.resize(n);
    const double* f = features.data();
    for (std::size_t i = 0; i < n; ++i) {
      const double* r = f + i * kFeatureColumns;
      ClusterFeatures& c = buffer_[i];
      c.px_m = static_cast<float>(r[0]);
      c.py_m = static_cast<float>(r[1]);
      c.vr_mps = static_cast<float>(r[2]);
      c.area_m2 = static_cast<float>(r[3]);
      c.amplitude_db = static_cast<float>(r[4]);
      c.bx_max_m = static_cast<float>(r[5]);
      c.bx_min_m = static_cast<float>(r[6]);
      c.by_max_m = static_cast<float>(r[7]);
      c.by_min_m = static_cast<float>(r[8]);
      c.count = std::isfinite(r[9]) ? static_cast<std::int32_t>(r[9]) : 0;
      c.range_m = static_cast<float>(r[10]);
      c.azimuth_rad = static_cast<float>(r[11]);
    }
    EgoMotion e;
    const EgoMotion* ep = parse_ego(ego, &e);
    Status s;
    {
      py::gil_scoped_release release;
      const auto t0 = std::chrono::steady_clock::now();
      s = pipeline_.tracker().step(buffer_.data(), n, time_s, ep, &frame_);
      last_step_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now() - t0)
                          .count();
    }
    check(s, "Tracker.step");
    return result();
  }

  py::dict result() const {
    const TrackerStats& st = frame_.stats;
    py::dict stats;
    stats["clusters_in"] = st.clusters_in;
    stats["clusters_ignored"] = st.clusters_ignored;
    stats["candidate_pairs"] = st.candidate_pairs;
    stats["components"] = st.components;
    stats["largest_component"] = st.largest_component;
    stats["matched"] = st.matched;
    stats["born"] = st.born;
    stats["births_dropped"] = st.births_dropped;
    stats["deleted"] = st.deleted;
    stats["filter_failures"] = st.filter_failures;
    stats["fragments_merged"] = st.fragments_merged;
    stats["duplicates_removed"] = st.duplicates_removed;
    py::dict d = track_arrays(frame_);
    d["stats"] = stats;
    return d;
  }

  py::dict diagnostics() const {
    if (!pipeline_.tracker().capacity().diagnostics)
      raise_status(Status::invalid("diagnostics", "tracker was built without diagnostics=True"));
    const TrackDiagnostics& dg = frame_.diagnostics;
    const std::size_t r = dg.rows, c = dg.cols;
    py::dict d;
    auto mat = [&](const std::vector<float>& v) {
      py::array_t<float> a({r, c});
      if (r * c > 0) std::memcpy(a.mutable_data(), v.data(), r * c * sizeof(float));
      return a;
    };
    d["track_ids"] = py::array_t<std::uint64_t>(r, dg.row_ids.data());
    d["distance"] = mat(dg.distance);
    d["velocity"] = mat(dg.velocity);
    d["area"] = mat(dg.area);
    d["overlap"] = mat(dg.overlap);
    d["amplitude"] = mat(dg.amplitude);
    d["total"] = mat(dg.total);
    py::array_t<bool> gated({r, c});
    for (std::size_t k = 0; k < r * c; ++k) gated.mutable_data()[k] = dg.gated[k] != 0;
    d["gated"] = gated;
    py::array_t<std::uint8_t> tr(r), cr(c);
    for (std::size_t k = 0; k < r; ++k)
      tr.mutable_at(k) = static_cast<std::uint8_t>(dg.track_reason[k]);
    for (std::size_t k = 0; k < c; ++k)
      cr.mutable_at(k) = static_cast<std::uint8_t>(dg.cluster_reason[k]);
    d["track_reason"] = tr;
    d["cluster_reason"] = cr;
    return d;
  }

  void reset() { pipeline_.tracker().reset(); }
  long long last_step_ns() const { return last_step_ns_; }
  std::size_t num_tracks() const { return pipeline_.tracker().num_tracks(); }
  std::uint64_t next_id() const { return pipeline_.tracker().next_id(); }

 private:
  Pipeline pipeline_;
  ClusterCapacity cluster_capacity_;
  TrackFrame frame_;
  std::vector<Plot> plots_;
  std::vector<ClusterFeatures> buffer_;
  long long last_step_ns_ = 0;
};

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

  py::class_<PyTracker>(m, "Tracker",
                        "The C++ pipeline: clustering + tracking (step_plots), or tracking of "
                        "(n, 12) cluster-feature arrays (step).")
      .def(py::init([](const TrackerCapacity& cap, const TrackerParams& params) {
             return new PyTracker(cap, params, ClusterParams());
           }),
           py::arg("capacity"), py::arg("params"))
      .def(py::init<const TrackerCapacity&, const TrackerParams&, const ClusterParams&>(),
           py::arg("capacity"), py::arg("params"), py::arg("cluster_params"))
      .def("step_plots", &PyTracker::step_plots, py::arg("x"), py::arg("y"), py::arg("velocity"),
           py::arg("amplitude"), py::arg("time"), py::arg("ego") = py::none(),
           "One frame of plots: clusters them (Algorithm 1) and tracks the clusters.")
      .def("step", &PyTracker::step, py::arg("features"), py::arg("time"),
           py::arg("ego") = py::none(),
           "One frame: features (n, 12) in ClusterFeatures order (px, py, vr, area, amplitude, "
           "bx_max, bx_min, by_max, by_min, count, range, azimuth). Returns a dict of arrays.")
      .def("diagnostics", &PyTracker::diagnostics)
      .def("reset", &PyTracker::reset)
      .def_property_readonly("num_tracks", &PyTracker::num_tracks)
      .def_property_readonly("next_id", &PyTracker::next_id)
      .def_property_readonly("last_step_ns", &PyTracker::last_step_ns,
                             "Wall time of the last C++ step() alone (benchmarks).");

  m.def("linear_sum_assignment", &linear_sum_assignment, py::arg("cost"),
        py::arg("maximize") = false,
        "Optimal rectangular assignment (Jonker-Volgenant), same contract as "
        "scipy.optimize.linear_sum_assignment: returns (row_ind, col_ind).");
}

}  // namespace fmcwtrack::bindings
