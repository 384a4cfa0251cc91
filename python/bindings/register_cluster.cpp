// fmcwtrack._core: ClusterParams, ClusterStats, Clusterer and the features dtype.
#include <pybind11/stl.h>

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/cluster/dbscan.hpp"
#include "fmcwtrack/cluster/features.hpp"

namespace fmcwtrack::bindings {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using LabelArray = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>;

// The structured dtype that mirrors ClusterFeatures byte for byte (one memcpy per frame).
py::dtype features_dtype() {
  // Leaked on purpose: a static py::object would be destroyed after the interpreter.
  static py::object* dt = nullptr;
  if (dt == nullptr) {
    py::list names, formats, offsets;
    auto add = [&](const char* name, const char* fmt, std::size_t off) {
      names.append(name);
      formats.append(fmt);
      offsets.append(off);
    };
    add("px", "<f4", offsetof(ClusterFeatures, px_m));
    add("py", "<f4", offsetof(ClusterFeatures, py_m));
    add("vr", "<f4", offsetof(ClusterFeatures, vr_mps));
    add("area", "<f4", offsetof(ClusterFeatures, area_m2));
    add("amplitude", "<f4", offsetof(ClusterFeatures, amplitude_db));
    add("bx_max", "<f4", offsetof(ClusterFeatures, bx_max_m));
    add("bx_min", "<f4", offsetof(ClusterFeatures, bx_min_m));
    add("by_max", "<f4", offsetof(ClusterFeatures, by_max_m));
    add("by_min", "<f4", offsetof(ClusterFeatures, by_min_m));
    add("count", "<i4", offsetof(ClusterFeatures, count));
    add("range", "<f4", offsetof(ClusterFeatures, range_m));
    add("azimuth", "<f4", offsetof(ClusterFeatures, azimuth_rad));
    py::dict d;
    d["names"] = names;
    d["formats"] = formats;
    d["offsets"] = offsets;
    d["itemsize"] = sizeof(ClusterFeatures);
    dt = new py::object(py::dtype::from_args(d));
  }
  return py::reinterpret_borrow<py::dtype>(*dt);
}

py::array features_array(const ClusterFeatures* f, std::size_t k) {
  py::array out(features_dtype(), std::vector<py::ssize_t>{static_cast<py::ssize_t>(k)});
  if (k > 0) std::memcpy(out.mutable_data(), f, k * sizeof(ClusterFeatures));
  return out;
}

std::size_t check_columns(const FloatArray& x, const FloatArray& y, const FloatArray& v,
                          const FloatArray& a) {
  const char* names[4] = {"x", "y", "velocity", "amplitude"};
  const FloatArray* cols[4] = {&x, &y, &v, &a};
  for (int i = 0; i < 4; ++i)
    if (cols[i]->ndim() != 1) raise_status(Status::invalid(names[i], "must be a 1-D array"));
  const auto n = static_cast<std::size_t>(x.size());
  for (int i = 1; i < 4; ++i)
    if (static_cast<std::size_t>(cols[i]->size()) != n)
      raise_status(Status::invalid(names[i], "must have as many entries as x"));
  return n;
}

// Owns a configured Clusterer, its output frame and a packing buffer: one per stream of frames.
class PyClusterer {
 public:
  PyClusterer(std::size_t max_plots, std::size_t max_clusters, const ClusterParams& params) {
    capacity_ = ClusterCapacity{max_plots, max_clusters};
    check(clusterer_.configure(capacity_, params), "Clusterer");
    frame_.reserve(capacity_);
    buffer_.resize(max_plots);
  }

  void set_params(const ClusterParams& params) {
    check(clusterer_.set_params(params), "Clusterer");
  }

  py::tuple process(const FloatArray& x, const FloatArray& y, const FloatArray& v,
                    const FloatArray& a) {
    const std::size_t n = check_columns(x, y, v, a);
    const std::size_t m = n < capacity_.max_plots ? n : capacity_.max_plots;
    const float* px = x.data();
    const float* py_ = y.data();
    const float* pv = v.data();
    const float* pa = a.data();
    Status s;
    {
      py::gil_scoped_release release;
      for (std::size_t i = 0; i < m; ++i) buffer_[i] = Plot{px[i], py_[i], pa[i], pv[i]};
      s = clusterer_.process(buffer_.data(), n, &frame_);
    }
    check(s, "Clusterer.process");
    LabelArray labels(static_cast<py::ssize_t>(n));
    std::int32_t* out = labels.mutable_data();
    const std::size_t k = frame_.labels.size();
    if (k > 0) std::memcpy(out, frame_.labels.data(), k * sizeof(std::int32_t));
    for (std::size_t i = k; i < n; ++i) out[i] = -1;
    return py::make_tuple(labels, features_array(frame_.features.data(), frame_.features.size()),
                          frame_.stats);
  }

  const ClusterCapacity& capacity() const { return capacity_; }
  const ClusterParams& params() const { return clusterer_.params(); }

 private:
  ClusterCapacity capacity_;
  Clusterer clusterer_;
  ClusterFrame frame_;
  std::vector<Plot> buffer_;
};

}  // namespace

void register_cluster(py::module_& m) {
  py::class_<ClusterParams> p(m, "ClusterParams", R"doc(
Tunables of Algorithm 1 / DBSCAN (see cpp/include/fmcwtrack/cluster/dbscan.hpp for the rules).
mode is "paper" or "standard"; gate_reference is "reaching" or "seed".)doc");
  p.def(py::init<>())
      .def_readwrite("eps_m", &ClusterParams::eps_m)
      .def_readwrite("min_pts", &ClusterParams::min_pts)
      .def_readwrite("amplitude_threshold_db", &ClusterParams::amplitude_threshold_db)
      .def_readwrite("velocity_threshold_mps", &ClusterParams::velocity_threshold_mps)
      .def_property(
          "mode",
          [](const ClusterParams& c) {
            return std::string(c.mode == ClusterMode::kStandard ? "standard" : "paper");
          },
          [](ClusterParams& c, const std::string& s) {
            if (s == "paper")
              c.mode = ClusterMode::kPaper;
            else if (s == "standard")
              c.mode = ClusterMode::kStandard;
            else
              raise_status(Status::invalid("mode", "must be 'paper' or 'standard'"));
          })
      .def_readwrite("amplitude_noise_rule", &ClusterParams::amplitude_noise_rule)
      .def_readwrite("velocity_gate", &ClusterParams::velocity_gate)
      .def_readwrite("amplitude_gate", &ClusterParams::amplitude_gate)
      .def_property(
          "gate_reference",
          [](const ClusterParams& c) {
            return std::string(c.gate_reference == GateReference::kSeed ? "seed" : "reaching");
          },
          [](ClusterParams& c, const std::string& s) {
            if (s == "reaching")
              c.gate_reference = GateReference::kReaching;
            else if (s == "seed")
              c.gate_reference = GateReference::kSeed;
            else
              raise_status(Status::invalid("gate_reference", "must be 'reaching' or 'seed'"));
          })
      .def_readwrite("min_strong_cluster_size", &ClusterParams::min_strong_cluster_size)
      .def_readwrite("velocity_scale_s", &ClusterParams::velocity_scale_s,
                     "Velocity scale alpha (s), or None for the mode's default (4 s in paper "
                     "mode, 0 in standard mode).")
      .def_readwrite("min_box_range_m", &ClusterParams::min_box_range_m)
      .def_readwrite("min_box_azimuth_rad", &ClusterParams::min_box_azimuth_rad)
      .def(
          "validate", [](const ClusterParams& c) { check(c.validate(), "ClusterParams"); },
          "Raises StatusError naming the first invalid field.");

  py::class_<ClusterStats>(m, "ClusterStats", "Counts and overflow flags of one clustered frame.")
      .def_readonly("input_plots", &ClusterStats::input_plots)
      .def_readonly("processed_plots", &ClusterStats::processed_plots)
      .def_readonly("skipped_nonfinite", &ClusterStats::skipped_nonfinite)
      .def_readonly("plots_dropped", &ClusterStats::plots_dropped)
      .def_readonly("plot_overflow", &ClusterStats::plot_overflow)
      .def_readonly("core_plots", &ClusterStats::core_plots)
      .def_readonly("noise_plots", &ClusterStats::noise_plots)
      .def_readonly("dissolved_clusters", &ClusterStats::dissolved_clusters)
      .def_readonly("clusters", &ClusterStats::clusters)
      .def_readonly("clusters_dropped", &ClusterStats::clusters_dropped)
      .def_readonly("plots_in_dropped_clusters", &ClusterStats::plots_in_dropped_clusters)
      .def_readonly("cluster_overflow", &ClusterStats::cluster_overflow)
      .def_readonly("mean_amplitude_db", &ClusterStats::mean_amplitude_db)
      .def("__repr__", [](const ClusterStats& s) {
        return "ClusterStats(plots=" + std::to_string(s.input_plots) +
               ", clusters=" + std::to_string(s.clusters) +
               ", noise=" + std::to_string(s.noise_plots) +
               ", skipped_nonfinite=" + std::to_string(s.skipped_nonfinite) +
               ", plot_overflow=" + (s.plot_overflow ? "True" : "False") +
               ", cluster_overflow=" + (s.cluster_overflow ? "True" : "False") + ")";
      });

  py::class_<PyClusterer>(m, "Clusterer", R"doc(
A configured clusterer: capacities fixed at construction, one process() call per frame.)doc")
      .def(py::init<std::size_t, std::size_t, const ClusterParams&>(), py::arg("max_plots"),
           py::arg("max_clusters"), py::arg("params"))
      .def("set_params", &PyClusterer::set_params, py::arg("params"))
      .def("process", &PyClusterer::process, py::arg("x"), py::arg("y"), py::arg("velocity"),
           py::arg("amplitude"),
           "Clusters one frame: returns (labels int32, features structured array, stats).")
      .def_property_readonly("max_plots",
                             [](const PyClusterer& c) { return c.capacity().max_plots; })
      .def_property_readonly("max_clusters",
                             [](const PyClusterer& c) { return c.capacity().max_clusters; })
      .def_property_readonly("params", &PyClusterer::params);

  m.def("cluster_features_dtype", &features_dtype,
        "The structured dtype of cluster feature rows (mirrors the C++ ClusterFeatures).");
  m.def(
      "compute_cluster_features",
      [](const FloatArray& x, const FloatArray& y, const FloatArray& v, const FloatArray& a,
         const LabelArray& labels, std::size_t num_clusters, float min_box_range_m,
         float min_box_azimuth_rad) {
        const std::size_t n = check_columns(x, y, v, a);
        if (labels.ndim() != 1 || static_cast<std::size_t>(labels.size()) != n)
          raise_status(Status::invalid("labels", "must be 1-D with as many entries as x"));
        const FeatureParams fp{min_box_range_m, min_box_azimuth_rad};
        std::vector<Plot> plots(n);
        for (std::size_t i = 0; i < n; ++i)
          plots[i] = Plot{x.data()[i], y.data()[i], a.data()[i], v.data()[i]};
        std::vector<FeatureAccumulator> acc(num_clusters);
        std::vector<ClusterFeatures> out(num_clusters);
        compute_features(plots.data(), labels.data(), n, num_clusters, fp, acc.data(), out.data());
        return features_array(out.data(), num_clusters);
      },
      py::arg("x"), py::arg("y"), py::arg("velocity"), py::arg("amplitude"), py::arg("labels"),
      py::arg("num_clusters"), py::arg("min_box_range_m"), py::arg("min_box_azimuth_rad"),
      "Eq. (1) features of labelled plots (label k < num_clusters; others ignored).");
}

}  // namespace fmcwtrack::bindings
