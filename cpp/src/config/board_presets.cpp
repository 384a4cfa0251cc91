#include "fmcwtrack/config/board_presets.hpp"

#include <cstring>

namespace fmcwtrack {

namespace {

struct Preset {
  const char* name;
  int num_tx;
  double tx_az[3], tx_el[3];
  double rx_az[4], rx_el[4];
};

// Positions in half wavelengths; az grows toward +x, el up. TI's documents give the layouts in
// antenna indices 1..3 (TX) and 1..4 (RX); here they are 0-based (TX0..TX2, RX0..RX3).
constexpr Preset kPresets[kNumBoards] = {
    // AWR1642BOOST (TI SWRU508, "AWR1642 Evaluation Module (AWR1642BOOST) Single-Chip mmWave
    // Sensing Solution", antenna section): 4 RX at lambda/2, the 2 TX 2 lambda apart, all in one
    // plane: an 8-element lambda/2 virtual line.
    {"awr1642boost", 2, {0, 4, 0}, {0, 0, 0}, {0, 1, 2, 3}, {0, 0, 0, 0}},
    // AWR1843BOOST and IWR1843BOOST (TI SPRUIM4, "xWR1843 Evaluation Module (xWR1843BOOST)
    // Single-Chip mmWave Sensing Solution", antenna section; TI E2E thread 835539: "two azimuth
    // antennas and one elevation antenna", TX0 and TX2 in azimuth): RX at lambda/2; TX0 and TX2
    // 2 lambda apart in azimuth; TX1 between them, lambda from TX0 in azimuth and lambda/2 up.
    // mmWave SDK 3.x xwr18xx demo: antGeometry0 0 -1 -2 -3 -2 -3 -4 -5 -4 -5 -6 -7,
    // antGeometry1 0 0 0 0 -1 -1 -1 -1 0 0 0 0 (TX0, TX1, TX2 x RX0..3; TI counts both axes
    // negative, flipped here).
    {"awr1843boost", 3, {0, 2, 4}, {0, 1, 0}, {0, 1, 2, 3}, {0, 0, 0, 0}},
    {"iwr1843boost", 3, {0, 2, 4}, {0, 1, 0}, {0, 1, 2, 3}, {0, 0, 0, 0}},
    // IWR6843ISK (TI SWRU546, "IWR6843ISK(-ODS) Single-Chip mmWave Sensor ... User's Guide";
    // the same layout is spelled out in TI SWRU585 sec. 4.1 for the IWR6843LEVM: "Tx1 and Tx2
    // spaced at 2D (lambda) in azimuthal plane and D (lambda/2) in elevation plane. Tx2 and Tx3
    // are placed at D (lambda/2) in the elevation and 2D (lambda) in azimuth plane", D = lambda/2
    // at 62 GHz; TI E2E thread 1013869 gives the ISK virtual positions dx = 0..3, 2..5, 4..7 and
    // dy = 0, 1/2 lambda, 0 per TX).
    {"iwr6843isk", 3, {0, 2, 4}, {0, 1, 0}, {0, 1, 2, 3}, {0, 0, 0, 0}},
    // IWR6843AOP (TI SPRUIO9, "IWR6843AOP Evaluation Module (IWR6843AOPEVM) User's Guide", and
    // the AOP profiles of TI's mmWave Industrial Toolbox: antGeometry0 -1 -1 0 0 -3 -3 -2 -2 -1
    // -1 0 0, antGeometry1 -1 0 -1 0 -3 -2 -3 -2 -3 -2 -3 -2, TX0..TX2 x RX0..3, both axes
    // flipped here): RX in a lambda/2 square, TX0 at the origin, TX1 one lambda right and up,
    // TX2 one lambda up; virtual rows el = 2 and el = 3 hold 4 elements (az 0..3).
    {"iwr6843aop", 3, {0, 2, 0}, {0, 2, 2}, {1, 1, 0, 0}, {1, 0, 1, 0}},
};

const char* const kNames[kNumBoards] = {kPresets[0].name, kPresets[1].name, kPresets[2].name,
                                        kPresets[3].name, kPresets[4].name};

}  // namespace

const char* const* board_names() noexcept { return kNames; }

const char* board_list() noexcept {
  return "awr1642boost, awr1843boost, iwr1843boost, iwr6843isk, iwr6843aop";
}

Status board_geometry(const char* name, AntennaGeometry* out) {
  for (const Preset& p : kPresets) {
    if (std::strcmp(p.name, name) != 0) continue;
    AntennaGeometry g;
    g.num_tx = p.num_tx;
    g.num_rx = 4;
    for (int t = 0; t < p.num_tx; ++t) {
      g.tx_az[static_cast<std::size_t>(t)] = p.tx_az[t];
      g.tx_el[static_cast<std::size_t>(t)] = p.tx_el[t];
    }
    for (int r = 0; r < 4; ++r) {
      g.rx_az[static_cast<std::size_t>(r)] = p.rx_az[r];
      g.rx_el[static_cast<std::size_t>(r)] = p.rx_el[r];
    }
    std::strncpy(g.name.data(), p.name, g.name.size() - 1);
    *out = g;
    return Status::ok();
  }
  return Status::invalid("board",
                         "unknown board (boards: awr1642boost, awr1843boost, iwr1843boost, "
                         "iwr6843isk, iwr6843aop)");
}

}  // namespace fmcwtrack
