// fmcwtrack._core.PerceptionChain: the chain of stages (cpp/include/fmcwtrack/chain.hpp) that the
// Python Tracker and the CLI run: [detection] -> [ego motion] -> clustering -> tracking.
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/chain.hpp"

namespace fmcwtrack::bindings {

namespace {

// {"id", "status", "moving", "motion" (MotionState), "state" (m, 8), "covariance" (m, 8, 8),
// "world" (m, 2),
//  "amplitude", "age", "hits", "misses", "cluster"}: one row per live track.
py::dict track_arrays(const TrackFrame& frame) {
  const std::size_t m = frame.tracks.size();
  py::array_t<std::uint64_t> id(m);
  py::array_t<std::uint8_t> status(m);
  py::array_t<bool> moving(m);
  py::array_t<std::uint8_t> motion(m);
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
    motion.mutable_at(i) = static_cast<std::uint8_t>(r.motion);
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
  d["motion"] = motion;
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

using F32 = py::array_t<float, py::array::c_style | py::array::forcecast>;
using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Columns of the (n, 12) feature arrays exchanged with Python, in ClusterFeatures order.
constexpr int kFeatureColumns = 12;

const EgoMotion* parse_ego(const py::object& ego, EgoMotion* e) {
  if (ego.is_none()) return nullptr;
  const auto v = ego.cast<std::vector<double>>();
  if (v.size() != 3) raise_status(Status::invalid("ego", "must be (vx, vy, yaw_rate)"));
  e->vx_mps = static_cast<float>(v[0]);
  e->vy_mps = static_cast<float>(v[1]);
  e->yaw_rate_rad_per_s = static_cast<float>(v[2]);
  return e;
}

class PyChain {
 public:
  PyChain(const TrackerCapacity& capacity, const TrackerParams& params,
          const ClusterParams& cluster_params, const py::object& ego_params,
          std::size_t max_plots) {
    cfg_.cluster = cluster_params;
    cfg_.cluster_capacity.max_plots = max_plots;
    cfg_.cluster_capacity.max_clusters = capacity.max_clusters;
    cfg_.track = params;
    cfg_.track_capacity = capacity;
    if (!ego_params.is_none()) {
      cfg_.use_ego_motion = true;
      cfg_.ego = ego_params.cast<EgoParams>();
    }
    check(chain_.configure(cfg_), "PerceptionChain");
    chain_.make_frame(&frame_);
    buffer_.resize(capacity.max_clusters);
  }

  // One frame of plots: [ego motion ->] clustering (Algorithm 1) -> tracking, all in C++.
  py::dict step_plots(const F32& x, const F32& y, const F32& velocity, const F32& amplitude,
                      double time_s, const py::object& ego) {
    const std::size_t n = static_cast<std::size_t>(x.size());
    if (x.ndim() != 1 || y.ndim() != 1 || velocity.ndim() != 1 || amplitude.ndim() != 1 ||
        static_cast<std::size_t>(y.size()) != n || static_cast<std::size_t>(velocity.size()) != n ||
        static_cast<std::size_t>(amplitude.size()) != n)
      raise_status(Status::invalid("plots", "x, y, velocity, amplitude: 1-D, same length"));
    const std::size_t cap = chain_.config().cluster_capacity.max_plots;
    if (n > cap) {
      if (cfg_.use_ego_motion)
        raise_status(Status(StatusCode::kCapacityExceeded, "detections",
                            "more plots in one frame than max_plots"));
      std::size_t grown = cap;
      while (grown < n) grown *= 2;
      check(chain_.reserve_plots(grown), "PerceptionChain");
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
      s = chain_.step(plots_.data(), n, time_s, ep, &frame_);
      last_step_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now() - t0)
                          .count();
    }
    check(s, "PerceptionChain.step");
    return cfg_.use_ego_motion ? ego_result(n) : plots_result();
  }

  // Tracking alone: one frame of (n, 12) cluster features.
  py::dict step(const F64& features, double time_s, const py::object& ego) {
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
      s = chain_.step_clusters(buffer_.data(), n, time_s, ep, &frame_);
      last_step_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now() - t0)
                          .count();
    }
    check(s, "PerceptionChain.step");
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

  py::dict plots_result() const {
    py::dict d = result();
    const auto& labels = chain_.clusters().labels;
    d["labels"] = py::array_t<std::int32_t>(labels.size(), labels.data());
    d["num_clusters"] = chain_.clusters().features.size();
    return d;
  }

  // The ego stage's outputs, one entry per input plot (plots beyond max_plots: not moving, -1).
  py::dict ego_result(std::size_t n) const {
    const auto& moving = chain_.plot_moving();
    const auto& moving_doppler = chain_.plot_moving_doppler();
    const auto& labels_in = chain_.clusters().labels;
    const auto& compensated = chain_.plots();
    py::array_t<bool> plot_moving(static_cast<py::ssize_t>(n));
    py::array_t<bool> plot_moving_doppler(static_cast<py::ssize_t>(n));
    py::array_t<std::int32_t> labels(static_cast<py::ssize_t>(n));
    py::array_t<double> vc(static_cast<py::ssize_t>(n));
    for (std::size_t i = 0; i < n; ++i) {
      plot_moving.mutable_at(i) = i < moving.size() && moving[i] != 0;
      plot_moving_doppler.mutable_at(i) = i < moving_doppler.size() && moving_doppler[i] != 0;
      labels.mutable_at(i) = i < labels_in.size() ? labels_in[i] : -1;
      vc.mutable_at(i) =
          i < compensated.size() ? compensated[i].velocity_mps : plots_[i].velocity_mps;
    }
    const EgoFrame& ef = chain_.ego_frame();
    py::dict ego;
    ego["vx"] = ef.ego.vx_mps;
    ego["vy"] = ef.ego.vy_mps;
    ego["yaw_rate"] = ef.ego.yaw_rate_rad_per_s;
    ego["valid"] = ef.ego_valid;
    ego["estimated"] = ef.ego_estimated;
    ego["inliers"] = ef.fit.inliers;
    ego["unreliable"] = ef.fit.unreliable();
    ego["pose"] = py::make_tuple(ef.pose.x_m, ef.pose.y_m, ef.pose.yaw_rad);
    ego["moving_plots"] = ef.separation.moving;
    py::dict d = track_arrays(frame_);
    d["plot_moving"] = plot_moving;
    d["plot_moving_doppler"] = plot_moving_doppler;
    d["labels"] = labels;
    d["compensated_velocity"] = vc;
    d["ego"] = ego;
    return d;
  }

  py::dict diagnostics() const {
    if (!chain_.tracker().capacity().diagnostics)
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

  void reset() { chain_.reset(); }
  long long last_step_ns() const { return last_step_ns_; }
  std::size_t num_tracks() const { return chain_.tracker().num_tracks(); }
  std::uint64_t next_id() const { return chain_.tracker().next_id(); }
  bool ego_motion() const { return cfg_.use_ego_motion; }
  std::size_t max_plots() const { return chain_.config().cluster_capacity.max_plots; }

 private:
  ChainConfig cfg_;
  PerceptionChain chain_;
  TrackFrame frame_;
  std::vector<Plot> plots_;
  std::vector<ClusterFeatures> buffer_;
  long long last_step_ns_ = 0;
};

}  // namespace

void register_chain(py::module_& m) {
  py::class_<PyChain>(m, "PerceptionChain", R"doc(
The chain of stages for one radar (cpp/include/fmcwtrack/chain.hpp): [ego motion] -> clustering
(Algorithm 1) -> tracking (Algorithm 2). ``step_plots`` runs a frame of plots through it; ``step``
tracks (n, 12) cluster-feature arrays alone. With ``ego_params`` (an EgoParams) the ego-motion
stage is on: radial velocities compensated before the clustering, the filter in the world (or
radar) frame, moving flags from the plots; without it the ego motion given to a step goes
straight to the tracker.)doc")
      .def(py::init<const TrackerCapacity&, const TrackerParams&, const ClusterParams&,
                    const py::object&, std::size_t>(),
           py::arg("capacity"), py::arg("params"),
           py::arg_v("cluster_params", ClusterParams(), "ClusterParams()"),
           py::arg("ego_params") = py::none(), py::arg("max_plots") = 1024)
      .def("step_plots", &PyChain::step_plots, py::arg("x"), py::arg("y"), py::arg("velocity"),
           py::arg("amplitude"), py::arg("time"), py::arg("ego") = py::none(),
           "One frame of plots; ego (vx, vy, yaw_rate) or None. Returns a dict of arrays.")
      .def("step", &PyChain::step, py::arg("features"), py::arg("time"),
           py::arg("ego") = py::none(),
           "One frame: features (n, 12) in ClusterFeatures order (px, py, vr, area, amplitude, "
           "bx_max, bx_min, by_max, by_min, count, range, azimuth). Returns a dict of arrays.")
      .def("diagnostics", &PyChain::diagnostics,
           "Similarity split by term for the last frame (needs capacity.diagnostics).")
      .def("reset", &PyChain::reset, "Drops every track, the ego state and the time base.")
      .def_property_readonly("num_tracks", &PyChain::num_tracks)
      .def_property_readonly("next_id", &PyChain::next_id)
      .def_property_readonly("ego_motion", &PyChain::ego_motion,
                             "Whether the ego-motion stage is on.")
      .def_property_readonly("max_plots", &PyChain::max_plots,
                             "Plots per frame the clustering holds now.")
      .def_property_readonly("last_step_ns", &PyChain::last_step_ns,
                             "Wall time of the last C++ step alone (benchmarks).");
}

}  // namespace fmcwtrack::bindings
