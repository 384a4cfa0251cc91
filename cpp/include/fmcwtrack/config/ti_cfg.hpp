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

// Parses `text` (not necessarily NUL-terminated) into `out`. `out` is written only on success.
Status parse_ti_cfg(const char* text, std::size_t length, RadarConfig* out);

}  // namespace fmcwtrack
