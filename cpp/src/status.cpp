#include "fmcwtrack/core/status.hpp"

#include <cstdio>
#include <cstdlib>

#include "fmcwtrack/core/assert.hpp"

namespace fmcwtrack {

const char* status_code_name(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kInvalidArgument:
      return "invalid argument";
    case StatusCode::kParseError:
      return "parse error";
    case StatusCode::kCapacityExceeded:
      return "capacity exceeded";
    case StatusCode::kNotConfigured:
      return "not configured";
    case StatusCode::kNumericalError:
      return "numerical error";
    case StatusCode::kIoError:
      return "i/o error";
  }
  return "unknown";
}

namespace {
AssertHandler g_assert_handler = nullptr;
}

void set_assert_handler(AssertHandler handler) noexcept { g_assert_handler = handler; }

void assert_failed(const char* expression, const char* file, int line) noexcept {
  if (g_assert_handler != nullptr) {
    g_assert_handler(expression, file, line);
    return;
  }
  std::fprintf(stderr, "fmcwtrack: assertion failed: %s (%s:%d)\n", expression, file, line);
  std::abort();
}

}  // namespace fmcwtrack
