#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"

namespace fmcwtrack::bindings {

void register_config(py::module_& m) {
  py::class_<RadarConfig> c(m, "RadarConfig", R"doc(
Chirp and array parameters of an FMCW TDM-MIMO radar. Defaults: the paper's AWR1642-like radar
(4 RX, 2 TX TDM, 256 samples at 6.25 Msps, 30 MHz/us, 128 loops, 50 ms frames).)doc");
  c.def(py::init<>())
      .def_static(
          "default", []() { return RadarConfig(); }, "The built-in default radar.")
      .def_readwrite("start_freq_hz", &RadarConfig::start_freq_hz)
      .def_readwrite("slope_hz_per_s", &RadarConfig::slope_hz_per_s)
      .def_readwrite("idle_time_s", &RadarConfig::idle_time_s)
      .def_readwrite("adc_start_time_s", &RadarConfig::adc_start_time_s)
      .def_readwrite("ramp_end_time_s", &RadarConfig::ramp_end_time_s)
      .def_readwrite("samples_per_chirp", &RadarConfig::samples_per_chirp)
      .def_readwrite("sample_rate_hz", &RadarConfig::sample_rate_hz)
      .def_readwrite("loops_per_frame", &RadarConfig::loops_per_frame)
      .def_readwrite("num_tx", &RadarConfig::num_tx)
      .def_property(
          "tx_order",
          [](const RadarConfig& r) {
            return std::vector<int>(r.tx_order.begin(), r.tx_order.begin() + r.num_tx);
          },
          [](RadarConfig& r, const std::vector<int>& order) {
            if (order.empty() || order.size() > static_cast<std::size_t>(kMaxTx))
              raise_status(Status::invalid("tx_order", "needs 1 to 4 entries"));
            r.num_tx = static_cast<int>(order.size());
            for (std::size_t i = 0; i < order.size(); ++i) r.tx_order[i] = order[i];
          },
          "Physical TX of each TDM slot within a loop (setting it also sets num_tx).")
      .def_readwrite("num_rx", &RadarConfig::num_rx)
      .def_readwrite("frame_period_s", &RadarConfig::frame_period_s)
      .def_readwrite("azimuth_sign", &RadarConfig::azimuth_sign)
      .def_readwrite("iq_swap", &RadarConfig::iq_swap)
      .def_property_readonly("wavelength_m", &RadarConfig::wavelength_m)
      .def_property_readonly("chirp_period_s", &RadarConfig::chirp_period_s)
      .def_property_readonly("loop_period_s", &RadarConfig::loop_period_s)
      .def_property_readonly("range_resolution_m", &RadarConfig::range_resolution_m)
      .def_property_readonly("max_range_m", &RadarConfig::max_range_m)
      .def_property_readonly("velocity_resolution_m_per_s",
                             &RadarConfig::velocity_resolution_m_per_s)
      .def_property_readonly("max_velocity_m_per_s", &RadarConfig::max_velocity_m_per_s)
      .def_property_readonly("virtual_elements", &RadarConfig::virtual_elements)
      .def_property_readonly("chirps_per_frame", &RadarConfig::chirps_per_frame)
      .def_property_readonly("frame_bytes", &RadarConfig::frame_bytes)
      .def(
          "validate", [](const RadarConfig& r) { check(r.validate(), "RadarConfig"); },
          "Raises StatusError naming the first invalid field.")
      .def("__repr__", [](const RadarConfig& r) {
        return "RadarConfig(rx=" + std::to_string(r.num_rx) + ", tx=" + std::to_string(r.num_tx) +
               ", samples=" + std::to_string(r.samples_per_chirp) +
               ", loops=" + std::to_string(r.loops_per_frame) + ")";
      });

  m.def(
      "parse_ti_cfg",
      [](const std::string& text, const std::string& source) {
        RadarConfig cfg;
        const Status s = parse_ti_cfg(text.data(), text.size(), &cfg);
        if (!s.is_ok()) {
          std::string ctx = source;
          if (s.line() > 0) ctx += ":" + std::to_string(s.line());
          raise_status(s, ctx);
        }
        return cfg;
      },
      py::arg("text"), py::arg("source") = "<cfg>",
      "Parses TI mmWave SDK CLI config text; errors name source:line: field.");
}

}  // namespace fmcwtrack::bindings
