// Board presets: the antenna geometry of TI evaluation boards (sources in board_presets.cpp).
//
//   awr1642boost  2 TX, 4 RX: one azimuth line of 8 virtual elements (the default)
//   awr1843boost  3 TX, 4 RX: 8 azimuth elements, 4 more raised by lambda/2 (elevation)
//   iwr1843boost  the same antenna layout as the AWR1843BOOST
//   iwr6843isk    3 TX, 4 RX: the AWR1843BOOST pattern at 60 GHz
//   iwr6843aop    3 TX, 4 RX antenna-on-package: a 4 x 4 grid with 12 filled positions
#pragma once

#include "fmcwtrack/config/antenna_geometry.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

inline constexpr int kNumBoards = 5;
inline constexpr const char* kDefaultBoard = "awr1642boost";

// Preset names, in the order above.
const char* const* board_names() noexcept;

// The geometry of a named board; an unknown name is an error that lists the names.
Status board_geometry(const char* name, AntennaGeometry* out);

// ", "-separated board names, for messages.
const char* board_list() noexcept;

}  // namespace fmcwtrack
