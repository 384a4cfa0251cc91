#include "fmcwtrack/config/antenna_geometry.hpp"

#include <cmath>
#include <utility>

#include "fmcwtrack/config/board_presets.hpp"
#include "fmcwtrack/config/radar_config.hpp"

namespace fmcwtrack {

namespace {
bool same(double a, double b) { return std::fabs(a - b) < 1e-9; }
}  // namespace

bool ChannelCalibration::identity() const {
  if (range_bias_m != 0.0) return false;
  for (int i = 0; i < num_tx * kGeometryMaxRx; ++i)
    if (gain[static_cast<std::size_t>(i)] != std::complex<float>(1.0f, 0.0f)) return false;
  return true;
}

Status validate_geometry(const AntennaGeometry& g) {
  if (g.num_tx < 0 || g.num_tx > kGeometryMaxTx)
    return Status::invalid("antenna.tx", "needs 1 to 4 TX positions");
  if (g.num_tx == 0) return Status::ok();
  if (g.num_rx < 1 || g.num_rx > kGeometryMaxRx)
    return Status::invalid("antenna.rx", "needs 1 to 4 RX positions");
  for (int t = 0; t < g.num_tx; ++t) {
    const auto i = static_cast<std::size_t>(t);
    if (!std::isfinite(g.tx_az[i]) || !std::isfinite(g.tx_el[i]) || std::fabs(g.tx_az[i]) > 1e3 ||
        std::fabs(g.tx_el[i]) > 1e3)
      return Status::invalid("antenna.tx",
                             "positions must be finite, within +-1000 half wavelengths");
  }
  for (int r = 0; r < g.num_rx; ++r) {
    const auto i = static_cast<std::size_t>(r);
    if (!std::isfinite(g.rx_az[i]) || !std::isfinite(g.rx_el[i]) || std::fabs(g.rx_az[i]) > 1e3 ||
        std::fabs(g.rx_el[i]) > 1e3)
      return Status::invalid("antenna.rx",
                             "positions must be finite, within +-1000 half wavelengths");
  }
  return Status::ok();
}

const char* board_name(const RadarConfig& radar) {
  return radar.antenna.defined() ? radar.antenna.name.data() : kDefaultBoard;
}

Status virtual_array(const RadarConfig& radar, VirtualArray* out) {
  const AntennaGeometry& g = radar.antenna;
  const int T = radar.num_tx, R = radar.num_rx;
  if (T < 1 || T > kGeometryMaxTx || R < 1 || R > kGeometryMaxRx)
    return Status::invalid("num_tx", "the virtual array needs 1 to 4 TX slots and 1 to 4 RX");
  FMCWTRACK_RETURN_IF_ERROR(validate_geometry(g));
  VirtualArray va;
  va.count = T * R;
  if (!g.defined()) {
    bool duplicate = false;
    for (int a = 0; a < T; ++a)
      for (int b = a + 1; b < T; ++b)
        if (radar.tx_order[static_cast<std::size_t>(a)] ==
            radar.tx_order[static_cast<std::size_t>(b)])
          duplicate = true;
    if (T > 2 || duplicate)
      return Status::invalid(
          "board",
          "a config with 3 TX, or with two slots on one TX, needs the antenna geometry: pass "
          "--board NAME or --antenna FILE.toml (boards: awr1642boost, awr1843boost, "
          "iwr1843boost, iwr6843isk, iwr6843aop)");
  }
  for (int t = 0; t < T; ++t) {
    const int tx = radar.tx_order[static_cast<std::size_t>(t)];
    if (g.defined() && (tx < 0 || tx >= g.num_tx))
      return Status::invalid("tx_order", "uses a TX that the board geometry does not have");
    for (int r = 0; r < R; ++r) {
      const int rx = radar.rx_channels[static_cast<std::size_t>(r)];
      if (rx < 0 || rx >= kGeometryMaxRx || (g.defined() && rx >= g.num_rx))
        return Status::invalid("rx_channels", "uses an RX that the board geometry does not have");
      VirtualElement& e = va.element[static_cast<std::size_t>(t * R + r)];
      e.slot = t;
      e.tx = tx;
      e.rx = rx;
      if (g.defined()) {
        e.az = g.tx_az[static_cast<std::size_t>(tx)] + g.rx_az[static_cast<std::size_t>(rx)];
        e.el = g.tx_el[static_cast<std::size_t>(tx)] + g.rx_el[static_cast<std::size_t>(rx)];
      } else {
        e.az = static_cast<double>(t * R + r);  // the default: a line in slot order
        e.el = 0.0;
      }
    }
  }
  // An element at the position of an earlier one (two slots on one TX, or overlapping
  // TX-RX sums) is not used again by the angle stage.
  for (int n = 0; n < va.count; ++n) {
    VirtualElement& e = va.element[static_cast<std::size_t>(n)];
    e.used = true;
    for (int m = 0; m < n; ++m) {
      const VirtualElement& f = va.element[static_cast<std::size_t>(m)];
      if (same(e.az, f.az) && same(e.el, f.el)) e.used = false;
    }
    if (!e.used) continue;
    ++va.used_count;
    int row = 0;
    while (row < va.rows && !same(va.row_el[static_cast<std::size_t>(row)], e.el)) ++row;
    if (row == va.rows) va.row_el[static_cast<std::size_t>(va.rows++)] = e.el;
  }
  // Rows ascending (insertion sort: at most 16).
  for (int i = 1; i < va.rows; ++i)
    for (int j = i; j > 0 && va.row_el[static_cast<std::size_t>(j)] <
                                 va.row_el[static_cast<std::size_t>(j - 1)];
         --j)
      std::swap(va.row_el[static_cast<std::size_t>(j)], va.row_el[static_cast<std::size_t>(j - 1)]);
  // The azimuth row: the one with the most used elements, the lowest on ties.
  int best_row = 0, best_count = -1;
  for (int row = 0; row < va.rows; ++row) {
    int c = 0;
    for (int n = 0; n < va.count; ++n) {
      const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
      if (e.used && same(e.el, va.row_el[static_cast<std::size_t>(row)])) ++c;
    }
    if (c > best_count) {
      best_count = c;
      best_row = row;
    }
  }
  va.az_row_el = va.row_el[static_cast<std::size_t>(best_row)];
  for (int n = 0; n < va.count; ++n) {
    const VirtualElement& e = va.element[static_cast<std::size_t>(n)];
    if (!e.used || !same(e.el, va.az_row_el)) continue;
    // Stable insertion by az.
    int pos = va.az_count++;
    while (pos > 0 &&
           va.element[static_cast<std::size_t>(va.az_index[static_cast<std::size_t>(pos - 1)])].az >
               e.az) {
      va.az_index[static_cast<std::size_t>(pos)] = va.az_index[static_cast<std::size_t>(pos - 1)];
      --pos;
    }
    va.az_index[static_cast<std::size_t>(pos)] = n;
  }
  va.az_uniform = true;
  for (int j = 1; j < va.az_count; ++j) {
    const double a =
        va.element[static_cast<std::size_t>(va.az_index[static_cast<std::size_t>(j - 1)])].az;
    const double b =
        va.element[static_cast<std::size_t>(va.az_index[static_cast<std::size_t>(j)])].az;
    if (!same(b - a, 1.0)) va.az_uniform = false;
  }
  *out = va;
  return Status::ok();
}

}  // namespace fmcwtrack
