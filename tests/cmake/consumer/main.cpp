// Parses the default radar's TI config through the installed library and checks a derived value.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "fmcwtrack/config/ti_cfg.hpp"

int main() {
  const char* cfg =
      "channelCfg 15 3 0\nadcCfg 2 1\nprofileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n"
      "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\nframeCfg 0 1 128 0 50 1 0\n";
  fmcwtrack::RadarConfig radar;
  const fmcwtrack::Status status = fmcwtrack::parse_ti_cfg(cfg, std::strlen(cfg), &radar);
  if (!status.is_ok()) {
    std::printf("parse failed: %s: %s\n", status.field(), status.message());
    return 1;
  }
  std::printf("range resolution %.4f m, %d virtual elements\n", radar.range_resolution_m(),
              radar.virtual_elements());
  return std::fabs(radar.range_resolution_m() - 0.1220) < 1e-3 && radar.virtual_elements() == 8 ? 0
                                                                                                : 1;
}
