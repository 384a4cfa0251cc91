// The processing commands of a TI mmWave SDK .cfg that the detection chain honours:
//   clutterRemoval <subFrameIdx> <enabled>                       -> static clutter removal
//   calibDcRangeSig <subFrameIdx> <enabled> <negativeBinIdx> <positiveBinIdx> <numAvg>
//                                                                 -> DC removal on bins
//      [0, positiveBinIdx] and [N + negativeBinIdx, N), signature from numAvg chirps
// Other commands are ignored (parse_ti_cfg reads the chirp and array). '%' starts a comment.
#pragma once

#include <cstddef>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack {

struct TiProcessingCfg {
  bool has_clutter_removal = false;  // the command is present
  bool clutter_removal = false;
  bool has_calib_dc = false;
  bool calib_dc_enabled = false;
  int calib_dc_negative_bin = 0;  // <= 0
  int calib_dc_positive_bin = 0;  // >= 0
  int calib_dc_num_avg = 0;       // chirps
};

// `out` is written only on success; errors carry the 1-based line and the field.
Status parse_ti_cfg_processing(const char* text, std::size_t length, TiProcessingCfg* out);

}  // namespace fmcwtrack
