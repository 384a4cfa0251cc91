// Bindings of the detection front end: the Detector and each stage on its own, numpy in/out.
#include <pybind11/stl.h>

#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/config/ti_cfg_processing.hpp"
#include "fmcwtrack/detect/angle.hpp"
#include "fmcwtrack/detect/cfar.hpp"
#include "fmcwtrack/detect/detector.hpp"
#include "fmcwtrack/detect/fft.hpp"
#include "fmcwtrack/detect/range_doppler.hpp"
#include "fmcwtrack/detect/window.hpp"

namespace fmcwtrack::bindings {

namespace {

using CArray = py::array_t<std::complex<float>, py::array::c_style>;

// A complex64 C-contiguous array of exactly `shape`, or a StatusError naming `what`.
const cfloat* checked_cube(const py::array& a, std::size_t chirps, std::size_t rx,
                           std::size_t samples, const char* what) {
  if (a.dtype().kind() != 'c' || a.dtype().itemsize() != 8)
    raise_status(Status::invalid(what, "must be complex64 (numpy.complex64)"));
  if (a.ndim() != 3 || static_cast<std::size_t>(a.shape(0)) != chirps ||
      static_cast<std::size_t>(a.shape(1)) != rx ||
      static_cast<std::size_t>(a.shape(2)) != samples) {
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    got += ")";
    PyErr_SetString(status_error_type().ptr(),
                    (std::string(what) + ": shape " + got +
                     " does not match (chirp, rx, sample) = (" + std::to_string(chirps) + ", " +
                     std::to_string(rx) + ", " + std::to_string(samples) + ") of the radar config")
                        .c_str());
    throw py::error_already_set();
  }
  if (!(a.flags() & py::array::c_style))
    raise_status(Status::invalid(what, "must be C-contiguous (use numpy.ascontiguousarray)"));
  return static_cast<const cfloat*>(a.data());
}

py::dtype detection_dtype() {
  py::list names, formats, offsets;
  auto add = [&](const char* name, const char* fmt, std::size_t off) {
    names.append(name);
    formats.append(fmt);
    offsets.append(off);
  };
  add("range", "<f4", offsetof(Detection, range_m));
  add("azimuth", "<f4", offsetof(Detection, azimuth_rad));
  add("x", "<f4", offsetof(Detection, x_m));
  add("y", "<f4", offsetof(Detection, y_m));
  add("velocity", "<f4", offsetof(Detection, velocity_mps));
  add("amplitude", "<f4", offsetof(Detection, amplitude_db));
  add("snr", "<f4", offsetof(Detection, snr_db));
  add("range_bin", "<i4", offsetof(Detection, range_bin));
  add("doppler_bin", "<i4", offsetof(Detection, doppler_bin));
  add("angle_bin", "<i4", offsetof(Detection, angle_bin));
  add("elevation", "<f4", offsetof(Detection, elevation_rad));
  add("z", "<f4", offsetof(Detection, z_m));
  return py::dtype(names, formats, offsets, static_cast<py::ssize_t>(sizeof(Detection)));
}

py::array detections_to_numpy(const BoundedVector<Detection>& v) {
  py::array out(detection_dtype(), std::vector<py::ssize_t>{static_cast<py::ssize_t>(v.size())});
  if (v.size() > 0) std::memcpy(out.mutable_data(), v.data(), v.size() * sizeof(Detection));
  return out;
}

py::dict stats_to_dict(const DetectionStats& s) {
  py::dict d;
  d["cfar_hits"] = s.cfar_hits;
  d["peaks"] = s.peaks;
  d["peaks_kept"] = s.peaks_kept;
  d["suppressed"] = s.suppressed;
  d["detections"] = s.detections;
  d["nonfinite_samples"] = s.nonfinite_samples;
  d["capon_failures"] = s.capon_failures;
  d["overflow"] = s.overflow;
  return d;
}

// A read-only view of `n` elements of `ptr` with `shape`, kept alive by `owner`.
template <typename T>
py::array view(const T* ptr, std::vector<py::ssize_t> shape, py::object owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t st = sizeof(T);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = st;
    st *= shape[i];
  }
  py::array a(py::dtype::of<T>(), shape, strides, ptr, owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

class PyDetector {
 public:
  PyDetector(const RadarConfig& radar, const DetectorParams& params, const DetectorCapacity& cap) {
    check(det_.configure(radar, params, cap), "Detector");
    det_.make_frame(&frame_);
  }
  py::array process(const py::array& cube) {
    const RadarConfig& r = det_.radar();
    const cfloat* data = checked_cube(cube, static_cast<std::size_t>(r.chirps_per_frame()),
                                      static_cast<std::size_t>(r.num_rx),
                                      static_cast<std::size_t>(r.samples_per_chirp), "cube");
    Status s;
    {
      py::gil_scoped_release release;
      s = det_.process(data, det_.cube_size(), &frame_);
    }
    check(s, "Detector.process");
    ++frames_;
    return detections_to_numpy(frame_.detections);
  }
  Detector det_;
  DetectionFrame frame_;
  long frames_ = 0;
};

class PyRangeDoppler {
 public:
  PyRangeDoppler(const RadarConfig& radar, const DetectorParams& params) : radar_(radar) {
    check(rd_.configure(radar, params.range_doppler), "RangeDoppler");
  }
  const cfloat* check_in(const py::array& cube) {
    return checked_cube(cube, static_cast<std::size_t>(radar_.chirps_per_frame()),
                        static_cast<std::size_t>(radar_.num_rx),
                        static_cast<std::size_t>(radar_.samples_per_chirp), "cube");
  }
  RadarConfig radar_;
  RangeDoppler rd_;
};

WindowKind window_from(const std::string& name, const char* field) {
  WindowKind k{};
  check(parse_window(name.c_str(), field, &k), "DetectorParams");
  return k;
}

}  // namespace

void register_detect(py::module_& m) {
  py::class_<DetectorParams> p(m, "DetectorParams",
                               "Tunables of the detection chain (flat view of the C++ struct).");
  p.def(py::init<>());
#define FT_FIELD(name, member)                                 \
  p.def_property(                                              \
      #name, [](const DetectorParams& s) { return s.member; }, \
      [](DetectorParams& s, decltype(DetectorParams{}.member) v) { s.member = v; })
  p.def_property(
      "range_window",
      [](const DetectorParams& s) {
        return std::string(window_name(s.range_doppler.range_window));
      },
      [](DetectorParams& s, const std::string& v) {
        s.range_doppler.range_window = window_from(v, "range_window");
      });
  p.def_property(
      "doppler_window",
      [](const DetectorParams& s) {
        return std::string(window_name(s.range_doppler.doppler_window));
      },
      [](DetectorParams& s, const std::string& v) {
        s.range_doppler.doppler_window = window_from(v, "doppler_window");
      });
  FT_FIELD(static_clutter_removal, range_doppler.static_clutter_removal);
  p.def_property(
      "cfar_type",
      [](const DetectorParams& s) { return std::string(cfar_type_name(s.cfar.cfar_type)); },
      [](DetectorParams& s, const std::string& v) {
        check(parse_cfar_type(v.c_str(), &s.cfar.cfar_type), "DetectorParams");
      });
  p.def_property(
      "cfar_mode",
      [](const DetectorParams& s) { return std::string(cfar_mode_name(s.cfar.cfar_mode)); },
      [](DetectorParams& s, const std::string& v) {
        check(parse_cfar_mode(v.c_str(), &s.cfar.cfar_mode), "DetectorParams");
      });
  p.def_property(
      "cfar_threshold",
      [](const DetectorParams& s) {
        return std::string(cfar_threshold_name(s.cfar.cfar_threshold));
      },
      [](DetectorParams& s, const std::string& v) {
        check(parse_cfar_threshold(v.c_str(), &s.cfar.cfar_threshold), "DetectorParams");
      });
  FT_FIELD(cfar_window_range, cfar.cfar_window_range);
  FT_FIELD(cfar_guard_range, cfar.cfar_guard_range);
  FT_FIELD(cfar_window_doppler, cfar.cfar_window_doppler);
  FT_FIELD(cfar_guard_doppler, cfar.cfar_guard_doppler);
  FT_FIELD(cfar_pfa, cfar.cfar_pfa);
  FT_FIELD(cfar_threshold_db, cfar.cfar_threshold_db);
  FT_FIELD(cfar_os_rank, cfar.cfar_os_rank);
  FT_FIELD(pool_range, pooling.pool_range);
  FT_FIELD(pool_doppler, pooling.pool_doppler);
  p.def_property(
      "angle_method",
      [](const DetectorParams& s) { return std::string(angle_method_name(s.angle.angle_method)); },
      [](DetectorParams& s, const std::string& v) {
        check(parse_angle_method(v.c_str(), &s.angle.angle_method), "DetectorParams");
      });
  FT_FIELD(angle_bins, angle.angle_bins);
  FT_FIELD(fov_deg, angle.fov_deg);
  FT_FIELD(max_angles_per_cell, angle.max_angles_per_cell);
  FT_FIELD(multi_peak_db, angle.multi_peak_db);
  FT_FIELD(capon_loading, angle.capon_loading);
  FT_FIELD(capon_subarray, angle.capon_subarray);
  FT_FIELD(capon_forward_backward, angle.capon_forward_backward);
  FT_FIELD(capon_doppler_span, angle.capon_doppler_span);
  FT_FIELD(tdm_compensation, tdm_compensation);
  FT_FIELD(min_range_m, min_range_m);
  FT_FIELD(max_range_m, max_range_m);
  FT_FIELD(min_snr_db, min_snr_db);
  p.def_property(
      "peak_selection",
      [](const DetectorParams& s) {
        return std::string(peak_selection_name(s.peak.peak_selection));
      },
      [](DetectorParams& s, const std::string& v) {
        check(parse_peak_selection(v.c_str(), &s.peak.peak_selection), "DetectorParams");
      });
  FT_FIELD(sidelobe_margin_db, peak.sidelobe_margin_db);
  FT_FIELD(range_edge_near_bins, peak.range_edge_near_bins);
  FT_FIELD(range_edge_far_bins, peak.range_edge_far_bins);
  p.def_property(
      "dc_removal",
      [](const DetectorParams& s) {
        return std::string(dc_removal_name(s.range_doppler.range_dc.dc_removal));
      },
      [](DetectorParams& s, const std::string& v) {
        check(parse_dc_removal(v.c_str(), &s.range_doppler.range_dc.dc_removal), "DetectorParams");
      });
  FT_FIELD(dc_near_bins, range_doppler.range_dc.dc_near_bins);
  FT_FIELD(dc_far_bins, range_doppler.range_dc.dc_far_bins);
  FT_FIELD(dc_calibration_chirps, range_doppler.range_dc.dc_calibration_chirps);
#undef FT_FIELD

  py::class_<DetectorCapacity>(m, "DetectorCapacity", "Per-frame capacities of the detector.")
      .def(py::init<>())
      .def_readwrite("max_peaks", &DetectorCapacity::max_peaks)
      .def_readwrite("max_detections", &DetectorCapacity::max_detections);

  m.attr("DETECTION_DTYPE") = detection_dtype();

  m.def(
      "parse_ti_cfg_processing",
      [](const std::string& text, const std::string& source) {
        TiProcessingCfg c;
        const Status s = parse_ti_cfg_processing(text.data(), text.size(), &c);
        if (!s.is_ok()) {
          std::string ctx = source;
          if (s.line() > 0) ctx += ":" + std::to_string(s.line());
          raise_status(s, ctx);
        }
        py::dict d;
        if (c.has_clutter_removal) d["clutter_removal"] = c.clutter_removal;
        if (c.has_calib_dc) {
          d["calib_dc_enabled"] = c.calib_dc_enabled;
          d["calib_dc_negative_bin"] = c.calib_dc_negative_bin;
          d["calib_dc_positive_bin"] = c.calib_dc_positive_bin;
          d["calib_dc_num_avg"] = c.calib_dc_num_avg;
        }
        return d;
      },
      py::arg("text"), py::arg("source") = "<cfg>",
      "The clutterRemoval / calibDcRangeSig commands of a TI .cfg (present keys only).");

  py::class_<PyDetector>(m, "Detector",
                         "The detection chain, configured once; process() per frame.")
      .def(py::init<const RadarConfig&, const DetectorParams&, const DetectorCapacity&>(),
           py::arg("config"), py::arg_v("params", DetectorParams{}, "DetectorParams()"),
           py::arg_v("capacity", DetectorCapacity{}, "DetectorCapacity()"))
      .def("process", &PyDetector::process, py::arg("cube"),
           "complex64 (chirp, rx, sample) -> structured array of detections")
      .def_property_readonly("stats",
                             [](const PyDetector& d) { return stats_to_dict(d.frame_.stats); })
      .def_property_readonly("frames", [](const PyDetector& d) { return d.frames_; })
      .def(
          "sidelobe_envelopes",
          [](const PyDetector& d) {
            const auto& s = d.det_.range_doppler().shape();
            auto copy = [](const float* src, int n) {
              py::array_t<float> a(n);
              std::memcpy(a.mutable_data(), src, static_cast<std::size_t>(n) * sizeof(float));
              return a;
            };
            return py::make_tuple(
                copy(d.det_.peak_selection().range_envelope(), s.samples / 2 + 1),
                copy(d.det_.peak_selection().doppler_envelope(), s.loops / 2 + 1),
                copy(d.det_.angle_envelope(), d.det_.params().angle.angle_bins / 2 + 1));
          },
          "(range, Doppler, angle) worst-case sidelobe envelopes, linear power relative to the "
          "peak, by bin offset 0..n/2 (sidelobe mode; zeros in pooling mode).")
      .def(
          "reset_dc_calibration", [](PyDetector& d) { d.det_.range_doppler().range_dc().reset(); },
          "dc_removal = calibration: forget the measured DC signature.")
      .def(
          "range_doppler_map",
          [](py::object self) {
            auto& d = self.cast<PyDetector&>();
            const auto& s = d.det_.range_doppler().shape();
            return view(d.det_.range_doppler().power_db(), {s.samples, s.loops}, self);
          },
          "Zero-copy, read-only (range, Doppler) power map in dB of the last frame (unshifted "
          "Doppler axis); valid until the next process().")
      .def(
          "power_map",
          [](py::object self) {
            auto& d = self.cast<PyDetector&>();
            const auto& s = d.det_.range_doppler().shape();
            return view(d.det_.range_doppler().power(), {s.samples, s.loops}, self);
          },
          "Zero-copy linear power map of the last frame.")
      .def(
          "spectrum",
          [](py::object self) {
            auto& d = self.cast<PyDetector&>();
            const auto& s = d.det_.range_doppler().shape();
            return view(d.det_.range_doppler().spectrum(), {s.samples, s.elements, s.loops}, self);
          },
          "Zero-copy complex (range, element, Doppler) spectrum of the last frame.")
      .def(
          "cfar_mask",
          [](py::object self) {
            auto& d = self.cast<PyDetector&>();
            const auto& s = d.det_.range_doppler().shape();
            return view(d.det_.cfar_mask(), {s.samples, s.loops}, self);
          },
          "Zero-copy uint8 (range, Doppler) CFAR hit mask of the last frame.")
      .def(
          "noise_map",
          [](py::object self) {
            auto& d = self.cast<PyDetector&>();
            const auto& s = d.det_.range_doppler().shape();
            return view(d.det_.noise(), {s.samples, s.loops}, self);
          },
          "Zero-copy linear CFAR noise estimate of the last frame.");

  py::class_<PyRangeDoppler>(m, "RangeDoppler", "Steps 1-4 alone: windows, FFTs, integration.")
      .def(py::init<const RadarConfig&, const DetectorParams&>(), py::arg("config"),
           py::arg_v("params", DetectorParams{}, "DetectorParams()"))
      .def(
          "transform",
          [](PyRangeDoppler& r, const py::array& cube) {
            const cfloat* data = r.check_in(cube);
            Status s;
            std::size_t bad = 0;
            {
              py::gil_scoped_release release;
              s = r.rd_.transform(data, r.rd_.shape().cube_size(), &bad);
            }
            check(s, "RangeDoppler.transform");
            return bad;
          },
          "Windowed range and Doppler FFTs only; returns the count of non-finite samples.")
      .def("process",
           [](PyRangeDoppler& r, const py::array& cube) {
             const cfloat* data = r.check_in(cube);
             Status s;
             std::size_t bad = 0;
             {
               py::gil_scoped_release release;
               s = r.rd_.process(data, r.rd_.shape().cube_size(), &bad);
             }
             check(s, "RangeDoppler.process");
             return bad;
           })
      .def("spectrum",
           [](py::object self) {
             auto& r = self.cast<PyRangeDoppler&>();
             const auto& s = r.rd_.shape();
             return view(r.rd_.spectrum(), {s.samples, s.elements, s.loops}, self);
           })
      .def("power_db",
           [](py::object self) {
             auto& r = self.cast<PyRangeDoppler&>();
             const auto& s = r.rd_.shape();
             return view(r.rd_.power_db(), {s.samples, s.loops}, self);
           })
      .def("power",
           [](py::object self) {
             auto& r = self.cast<PyRangeDoppler&>();
             const auto& s = r.rd_.shape();
             return view(r.rd_.power(), {s.samples, s.loops}, self);
           })
      .def_property_readonly("range_window",
                             [](py::object self) {
                               auto& r = self.cast<PyRangeDoppler&>();
                               return view(r.rd_.range_window(), {r.rd_.shape().samples}, self);
                             })
      .def_property_readonly("doppler_window", [](py::object self) {
        auto& r = self.cast<PyRangeDoppler&>();
        return view(r.rd_.doppler_window(), {r.rd_.shape().loops}, self);
      });

  m.def(
      "make_window",
      [](const std::string& kind, int n) {
        if (n < 1) raise_status(Status::invalid("n", "must be >= 1"));
        py::array_t<float> out(n);
        make_window(window_from(kind, "kind"), n, out.mutable_data());
        return out;
      },
      py::arg("kind"), py::arg("n"));

  m.def(
      "cfar",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> power, int elements,
         const DetectorParams& params) {
        if (power.ndim() != 2)
          raise_status(Status::invalid("power", "must be 2-D (range, Doppler)"));
        const int N = static_cast<int>(power.shape(0)), L = static_cast<int>(power.shape(1));
        Cfar c;
        check(c.configure(N, L, elements, params.cfar), "cfar");
        py::array_t<std::uint8_t> hit({N, L});
        py::array_t<float> noise({N, L});
        c.process(power.data(), hit.mutable_data(), noise.mutable_data());
        return py::make_tuple(hit.attr("astype")("bool"), noise);
      },
      py::arg("power"), py::arg("elements"),
      py::arg_v("params", DetectorParams{}, "DetectorParams()"),
      "CFAR alone on a linear (range, Doppler) power map -> (hit mask, noise estimate).");
  m.def("ca_cfar_scale", &ca_cfar_scale, py::arg("pfa"), py::arg("cells"), py::arg("shape"));
  m.def("ca_cfar_pfa", &ca_cfar_pfa, py::arg("scale"), py::arg("cells"), py::arg("shape"));

  m.def(
      "angle_spectrum",
      [](const py::array& data, const DetectorParams& params) {
        py::array_t<std::complex<float>, py::array::c_style | py::array::forcecast> a(data);
        AngleEstimator est;
        const int V = static_cast<int>(a.shape(0));
        check(est.configure(V, params.angle), "angle_spectrum");
        py::array_t<float> db(params.angle.angle_bins);
        if (a.ndim() == 1) {
          est.fft_spectrum(a.data(), db.mutable_data());
        } else if (a.ndim() == 2 && a.shape(1) == a.shape(0)) {
          est.capon_spectrum(a.data(), db.mutable_data());
        } else {
          raise_status(Status::invalid("data", "must be a snapshot (V,) or a covariance (V, V)"));
        }
        return db;
      },
      py::arg("data"), py::arg_v("params", DetectorParams{}, "DetectorParams()"),
      "FFT beam power (snapshot (V,)) or Capon spectrum (covariance (V, V)) in dB on the grid "
      "sin_i = 2 (i - P/2) / P.");
  m.def(
      "estimate_angles",
      [](const py::array& data, const DetectorParams& params) {
        py::array_t<std::complex<float>, py::array::c_style | py::array::forcecast> a(data);
        AngleEstimator est;
        const int V = static_cast<int>(a.shape(0));
        check(est.configure(V, params.angle), "estimate_angles");
        AnglePeak pk[16];
        int n = 0;
        if (a.ndim() == 1) {
          n = est.estimate_fft(a.data(), pk, 16);
        } else if (a.ndim() == 2 && a.shape(1) == a.shape(0)) {
          n = est.estimate_capon(a.data(), pk, 16);
        } else {
          raise_status(Status::invalid("data", "must be a snapshot (V,) or a covariance (V, V)"));
        }
        py::list out;
        for (int i = 0; i < n; ++i)
          out.append(py::make_tuple(pk[i].sin_az, pk[i].rel_db, pk[i].bin));
        return out;
      },
      py::arg("data"), py::arg_v("params", DetectorParams{}, "DetectorParams()"),
      "Angle peaks [(sin_az, rel_db, bin)] of a snapshot (FFT) or a covariance (Capon).");
}

}  // namespace fmcwtrack::bindings
