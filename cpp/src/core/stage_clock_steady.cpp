// Kept apart from stage_timing.cpp so that firmware which never asks for the host clock does not
// link std::chrono (and the C library's clock_gettime) from the static core.
#include <chrono>

#include "fmcwtrack/core/stage_timing.hpp"

namespace fmcwtrack {

std::uint64_t steady_clock_ns(void* /*context*/) noexcept {
  const auto t = std::chrono::steady_clock::now().time_since_epoch();
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(t).count());
}

}  // namespace fmcwtrack
