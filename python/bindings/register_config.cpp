#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include <complex>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/config/antenna_geometry.hpp"
#include "fmcwtrack/config/board_presets.hpp"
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
      .def("__copy__", [](const RadarConfig& r) { return RadarConfig(r); })
      .def(
          "__deepcopy__", [](const RadarConfig& r, py::dict) { return RadarConfig(r); },
          py::arg("memo"))
      .def_property(
          "rx_channels",
          [](const RadarConfig& r) {
            return std::vector<int>(r.rx_channels.begin(), r.rx_channels.begin() + r.num_rx);
          },
          [](RadarConfig& r, const std::vector<int>& ch) {
            if (ch.empty() || ch.size() > static_cast<std::size_t>(kMaxRx))
              raise_status(Status::invalid("rx_channels", "needs 1 to 4 entries"));
            r.num_rx = static_cast<int>(ch.size());
            for (std::size_t i = 0; i < ch.size(); ++i) r.rx_channels[i] = ch[i];
          },
          "Physical RX of each cube channel (setting it also sets num_rx).")
      .def_property_readonly(
          "board", [](const RadarConfig& r) { return std::string(board_name(r)); },
          "Board preset or geometry-file name; awr1642boost when no geometry is attached.")
      .def_property_readonly(
          "has_board_geometry", [](const RadarConfig& r) { return r.antenna.defined(); },
          "True when a board preset or a geometry file is attached.")
      .def_property_readonly(
          "antenna_tx_count",
          [](const RadarConfig& r) { return r.antenna.defined() ? r.antenna.num_tx : 2; })
      .def_property_readonly(
          "antenna_rx_count",
          [](const RadarConfig& r) { return r.antenna.defined() ? r.antenna.num_rx : 4; })
      .def_property_readonly(
          "antenna_tx",
          [](const RadarConfig& r) {
            std::vector<std::pair<double, double>> v;
            for (int t = 0; t < r.antenna.num_tx; ++t)
              v.emplace_back(r.antenna.tx_az[static_cast<std::size_t>(t)],
                             r.antenna.tx_el[static_cast<std::size_t>(t)]);
            return v;
          },
          "(az, el) of each physical TX [half wavelengths]; empty without a geometry.")
      .def_property_readonly(
          "antenna_rx",
          [](const RadarConfig& r) {
            std::vector<std::pair<double, double>> v;
            for (int t = 0; t < r.antenna.num_rx; ++t)
              v.emplace_back(r.antenna.rx_az[static_cast<std::size_t>(t)],
                             r.antenna.rx_el[static_cast<std::size_t>(t)]);
            return v;
          },
          "(az, el) of each physical RX [half wavelengths]; empty without a geometry.")
      .def(
          "set_board",
          [](RadarConfig& r, const std::string& name) {
            AntennaGeometry g;
            check(board_geometry(name.c_str(), &g), name);
            r.antenna = g;
          },
          py::arg("name"), "Attaches the antenna geometry of a board preset.")
      .def(
          "set_antenna",
          [](RadarConfig& r, const std::vector<std::pair<double, double>>& tx,
             const std::vector<std::pair<double, double>>& rx, const std::string& name) {
            if (tx.empty() || tx.size() > static_cast<std::size_t>(kGeometryMaxTx))
              raise_status(Status::invalid("antenna.tx", "needs 1 to 4 TX positions"));
            if (rx.empty() || rx.size() > static_cast<std::size_t>(kGeometryMaxRx))
              raise_status(Status::invalid("antenna.rx", "needs 1 to 4 RX positions"));
            AntennaGeometry g;
            g.num_tx = static_cast<int>(tx.size());
            g.num_rx = static_cast<int>(rx.size());
            for (std::size_t i = 0; i < tx.size(); ++i) {
              g.tx_az[i] = tx[i].first;
              g.tx_el[i] = tx[i].second;
            }
            for (std::size_t i = 0; i < rx.size(); ++i) {
              g.rx_az[i] = rx[i].first;
              g.rx_el[i] = rx[i].second;
            }
            std::strncpy(g.name.data(), name.c_str(), g.name.size() - 1);
            check(validate_geometry(g), "antenna");
            r.antenna = g;
          },
          py::arg("tx"), py::arg("rx"), py::arg("name") = "custom",
          "Attaches a user geometry: (az, el) per TX and per RX, in half wavelengths.")
      .def(
          "clear_antenna", [](RadarConfig& r) { r.antenna = AntennaGeometry(); },
          "Detaches the geometry (the default 2-TX line applies).")
      .def(
          "set_calibration",
          [](RadarConfig& r, double bias, const std::vector<std::complex<double>>& gains) {
            if (gains.size() % 4 != 0 || gains.size() > 16)
              raise_status(
                  Status::invalid("calibration", "gains: 4 per TX row (TX-major), at most 16"));
            ChannelCalibration cal;
            cal.range_bias_m = bias;
            cal.num_tx = static_cast<int>(gains.size() / 4);
            for (std::size_t i = 0; i < gains.size(); ++i)
              cal.gain[i] = std::complex<float>(static_cast<float>(gains[i].real()),
                                                static_cast<float>(gains[i].imag()));
            RadarConfig probe = r;
            probe.calibration = cal;
            check(probe.validate(), "calibration");
            r.calibration = cal;
          },
          py::arg("range_bias_m"), py::arg("gains"),
          "compRangeBiasAndRxChanPhase: range bias [m] and one complex gain per virtual element "
          "[tx][rx] by physical antennas (4 per TX row; empty = unity).")
      .def_property_readonly("range_bias_m",
                             [](const RadarConfig& r) { return r.calibration.range_bias_m; })
      .def_property_readonly("calibration_tx_count",
                             [](const RadarConfig& r) { return r.calibration.num_tx; })
      .def_property_readonly(
          "channel_gains",
          [](const RadarConfig& r) {
            std::vector<std::complex<double>> v;
            for (int i = 0; i < r.calibration.num_tx * 4; ++i)
              v.emplace_back(r.calibration.gain[static_cast<std::size_t>(i)]);
            return v;
          },
          "Calibration gains [tx][rx] (TX-major, 4 per TX); empty = unity.")
      .def(
          "virtual_array",
          [](const RadarConfig& r) {
            VirtualArray va;
            check(virtual_array(r, &va));
            std::vector<int> az_row(static_cast<std::size_t>(va.count), 0);
            for (int j = 0; j < va.az_count; ++j)
              az_row[static_cast<std::size_t>(va.az_index[static_cast<std::size_t>(j)])] = 1;
            py::dict d;
            py::list slot, tx, rx, az, el, used, row;
            for (int n = 0; n < va.count; ++n) {
              const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
              slot.append(e.slot);
              tx.append(e.tx);
              rx.append(e.rx);
              az.append(e.az);
              el.append(e.el);
              used.append(e.used);
              row.append(az_row[static_cast<std::size_t>(n)] != 0);
            }
            d["slot"] = slot;
            d["tx"] = tx;
            d["rx"] = rx;
            d["az"] = az;
            d["el"] = el;
            d["used"] = used;
            d["azimuth_row"] = row;
            d["has_elevation"] = va.has_elevation();
            d["azimuth_uniform"] = va.az_uniform;
            return d;
          },
          "The virtual elements in cube order (n = slot * num_rx + r): dict of lists slot, tx, "
          "rx, az, el [half wavelengths], used (False: duplicate position), azimuth_row; "
          "has_elevation, azimuth_uniform. Raises StatusError when the config needs a board.")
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
      "board_names",
      []() {
        std::vector<std::string> v;
        for (int i = 0; i < kNumBoards; ++i) v.emplace_back(board_names()[i]);
        return v;
      },
      "Names of the board presets.");

  m.def(
      "ti_cfg_lines",
      [](const std::string& text) {
        RadarConfig cfg;
        TiCfgLines lines;
        py::dict d;
        if (!parse_ti_cfg(text.data(), text.size(), &cfg, &lines).is_ok()) return d;
        d["channel"] = lines.channel;
        d["comp"] = lines.comp;
        py::list slots;
        for (int t = 0; t < cfg.num_tx; ++t) slots.append(lines.slots[t]);
        d["slots"] = slots;
        d["tx_mask"] = lines.tx_mask;
        d["rx_mask"] = lines.rx_mask;
        return d;
      },
      py::arg("text"), "Line numbers of channelCfg, compRangeBiasAndRxChanPhase, slot chirps.");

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
