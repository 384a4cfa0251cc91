// The firmware's memory budget and fatal-error path (see runtime.cpp).
#pragma once

#include <cstddef>

namespace firmware {

// Storage for every configure() of the chain (the stages' sized-once buffers).
inline constexpr std::size_t kArenaBytes = 1024 * 1024;  // the ECU profile's chain: ~850 KiB
// newlib's malloc heap (strtod bignums, stdio), used during init only.
inline constexpr std::size_t kSbrkBytes = 4 * 1024;

// After this, any operator new traps and newlib's malloc gets ENOMEM.
void seal_heap() noexcept;
// Bytes of the init arena taken so far (the chain's working memory).
std::size_t arena_used() noexcept;
[[noreturn]] void fatal(const char* why) noexcept;

}  // namespace firmware
