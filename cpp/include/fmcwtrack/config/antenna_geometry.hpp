// Antenna geometry of a TDM-MIMO radar board and the virtual array it forms with a chirp config.
//
// Positions are in half wavelengths (lambda/2 at the start frequency), in the array plane: `az`
// along the azimuth axis (toward +x for azimuth_sign = +1), `el` up (+z). A plane wave from
// azimuth az and elevation el reaches a virtual element at (a, e) with the phase
//   pi * (a * sin(az) * cos(el) + e * sin(el)).
// Virtual element n = slot * num_rx + r (the cube's order) sits at tx(slot) + rx(r), where
// tx(slot) = tx_order[slot] and rx(r) = rx_channels[r] are physical antenna indices.
//
// Without a geometry (AntennaGeometry::num_tx == 0) the built-in default applies: the
// awr1642boost virtual array in slot order (element n at n half wavelengths). It is used only
// for configs with 1 or 2 TX slots on distinct TX; anything else needs a board (see
// board_presets.hpp) or a user geometry.
#pragma once

#include <array>
#include <complex>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

inline constexpr int kGeometryMaxTx = 4;
inline constexpr int kGeometryMaxRx = 4;
inline constexpr int kGeometryMaxElements = kGeometryMaxTx * kGeometryMaxRx;
inline constexpr int kBoardNameSize = 32;

struct AntennaGeometry {
  int num_tx = 0;  // physical TX antennas described; 0 = no geometry (the default applies)
  int num_rx = 0;  // physical RX antennas described
  std::array<double, kGeometryMaxTx> tx_az{}, tx_el{};  // [half wavelengths]
  std::array<double, kGeometryMaxRx> rx_az{}, rx_el{};
  std::array<char, kBoardNameSize> name{};  // board preset name, or the geometry file's name
  bool defined() const { return num_tx > 0; }
};

// compRangeBiasAndRxChanPhase: a range bias subtracted from every range, and the complex gain
// each virtual element's samples are multiplied by, indexed [tx][rx] by physical antennas.
struct ChannelCalibration {
  double range_bias_m = 0.0;
  int num_tx = 0;  // TX rows of `gain` given (0 = unity gains)
  std::array<std::complex<float>, kGeometryMaxElements> gain{};
  bool identity() const;  // no bias and unity gains: the detector skips the correction
};

struct VirtualElement {
  int slot = 0;               // TDM slot within the loop (its chirp time is slot * chirp period)
  int tx = 0;                 // physical TX
  int rx = 0;                 // physical RX
  double az = 0.0, el = 0.0;  // [half wavelengths]
  bool used = true;           // false: another element of a lower index sits at the same position
};

// The virtual array of a config, with the element sets the angle stage uses.
struct VirtualArray {
  int count = 0;  // num_tx * num_rx (every element of the cube)
  std::array<VirtualElement, kGeometryMaxElements> element{};
  // Azimuth row: the used elements of the elevation row with the most elements (ties: the
  // lowest row), sorted by az. Indices into `element`.
  int az_count = 0;
  std::array<int, kGeometryMaxElements> az_index{};
  double az_row_el = 0.0;
  bool az_uniform = true;  // the row's az positions are consecutive (a lambda/2 ULA)
  // Elevation rows: the distinct el values of the used elements, ascending; > 1 = elevation.
  int rows = 0;
  std::array<double, kGeometryMaxElements> row_el{};
  int used_count = 0;
  bool has_elevation() const { return rows > 1; }
};

// Fills `out` from the radar's chirp config and geometry. Errors: a geometry that lacks a TX or
// RX the config uses, or (with no geometry) 3+ TX slots or two slots on one TX.
struct RadarConfig;
Status virtual_array(const RadarConfig& radar, VirtualArray* out);

// Checks a geometry's own fields (finite positions, counts in range).
Status validate_geometry(const AntennaGeometry& g);

// The board name a config reports: the geometry's name, or "awr1642boost" for the default.
const char* board_name(const RadarConfig& radar);

}  // namespace fmcwtrack
