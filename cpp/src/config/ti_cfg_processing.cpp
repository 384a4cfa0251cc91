#include "fmcwtrack/config/ti_cfg_processing.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace fmcwtrack {

namespace {

constexpr int kMaxFields = 8;

struct Fields {
  const char* word = nullptr;
  std::size_t word_len = 0;
  double value[kMaxFields] = {};
  int count = 0;  // numeric fields after the command word
  bool numeric = true;
};

// The command word and up to kMaxFields numbers of [begin, end), stopping at '%'.
Fields split(const char* begin, const char* end) {
  Fields f;
  const char* p = begin;
  bool first = true;
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    if (p >= end || *p == '%') break;
    const char* s = p;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '%') ++p;
    const std::size_t n = static_cast<std::size_t>(p - s);
    if (first) {
      f.word = s;
      f.word_len = n;
      first = false;
      continue;
    }
    if (f.count >= kMaxFields) break;
    char buf[64];
    if (n >= sizeof(buf)) {
      f.numeric = false;
      break;
    }
    std::memcpy(buf, s, n);
    buf[n] = '\0';
    char* e = nullptr;
    const double v = std::strtod(buf, &e);
    if (e != buf + n || !std::isfinite(v)) {
      f.numeric = false;
      break;
    }
    f.value[f.count++] = v;
  }
  return f;
}

bool is(const Fields& f, const char* word) {
  return f.word != nullptr && f.word_len == std::strlen(word) &&
         std::strncmp(f.word, word, f.word_len) == 0;
}

bool is_int(double v) { return v == std::floor(v) && std::fabs(v) < 1e9; }

}  // namespace

Status parse_ti_cfg_processing(const char* text, std::size_t length, TiProcessingCfg* out) {
  TiProcessingCfg cfg;
  const char* p = text;
  const char* end = text + length;
  int line = 0;
  while (p < end) {
    const char* eol =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (eol == nullptr) eol = end;
    ++line;
    const Fields f = split(p, eol);
    p = eol < end ? eol + 1 : end;
    if (is(f, "clutterRemoval")) {
      if (!f.numeric || f.count < 2 || !is_int(f.value[1]) || (f.value[1] != 0 && f.value[1] != 1))
        return Status(StatusCode::kParseError, "clutterRemoval",
                      "expects <subFrameIdx> <enabled 0|1>", line);
      cfg.has_clutter_removal = true;
      cfg.clutter_removal = f.value[1] == 1;
    } else if (is(f, "calibDcRangeSig")) {
      if (!f.numeric || f.count < 5 || !is_int(f.value[1]) || !is_int(f.value[2]) ||
          !is_int(f.value[3]) || !is_int(f.value[4]) || (f.value[1] != 0 && f.value[1] != 1))
        return Status(StatusCode::kParseError, "calibDcRangeSig",
                      "expects <subFrameIdx> <enabled 0|1> <negativeBinIdx> <positiveBinIdx> "
                      "<numAvg>",
                      line);
      if (f.value[2] > 0 || f.value[3] < 0 || f.value[4] < 1)
        return Status(StatusCode::kParseError, "calibDcRangeSig",
                      "needs negativeBinIdx <= 0, positiveBinIdx >= 0 and numAvg >= 1", line);
      cfg.has_calib_dc = true;
      cfg.calib_dc_enabled = f.value[1] == 1;
      cfg.calib_dc_negative_bin = static_cast<int>(f.value[2]);
      cfg.calib_dc_positive_bin = static_cast<int>(f.value[3]);
      cfg.calib_dc_num_avg = static_cast<int>(f.value[4]);
    }
  }
  *out = cfg;
  return Status::ok();
}

}  // namespace fmcwtrack
