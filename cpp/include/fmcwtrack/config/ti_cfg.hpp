// Parser for TI mmWave SDK CLI configuration files (.cfg).
//
// Reads channelCfg, adcCfg, adcbufCfg (sample swap), profileCfg, chirpCfg and frameCfg; every
// other command (cfarCfg, guiMonitor, sensorStart, ...) is tolerated and ignored. '%' starts a
// comment. Only 16-bit complex ADC output (adcCfg 2 1 or 2 2) and single-TX TDM chirps are
// supported. On error the status carries the 1-based line number and the field at fault.
#pragma once

#include <cstddef>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

// Where the antenna-related commands sit in the text (1-based lines, 0 = absent), for the
// board-fit check that names the line of the field at fault.
struct TiCfgLines {
  int channel = 0;                   // channelCfg
  int comp = 0;                      // compRangeBiasAndRxChanPhase
  int slots[kMaxTx] = {0, 0, 0, 0};  // chirpCfg of each TX slot of the loop
  long tx_mask = 0, rx_mask = 0;     // channelCfg masks
};

// Parses `text` (not necessarily NUL-terminated) into `out`. `out` is written only on success.
// compRangeBiasAndRxChanPhase <bias m> <re im>... sets out->calibration: one (re, im) pair per
// virtual element [tx][rx] of the device (4 RX per TX row, 1 to 4 rows). `lines`, if not null,
// receives the line numbers above.
Status parse_ti_cfg(const char* text, std::size_t length, RadarConfig* out,
                    TiCfgLines* lines = nullptr);

}  // namespace fmcwtrack
