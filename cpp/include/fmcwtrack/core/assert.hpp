// FMCWTRACK_ASSERT: for programming errors only (bad input is a Status, never an assert).
// The application decides what a failure does: define FMCWTRACK_DISABLE_ASSERTS to compile the
// checks out, or install a handler with set_assert_handler(); the default handler aborts.
#pragma once

namespace fmcwtrack {

using AssertHandler = void (*)(const char* expression, const char* file, int line);

// Installs `handler` (nullptr restores the default, which prints and calls std::abort).
void set_assert_handler(AssertHandler handler) noexcept;
void assert_failed(const char* expression, const char* file, int line) noexcept;

}  // namespace fmcwtrack

#if defined(FMCWTRACK_DISABLE_ASSERTS)
#define FMCWTRACK_ASSERT(cond) ((void)0)
#else
#define FMCWTRACK_ASSERT(cond) \
  ((cond) ? (void)0 : ::fmcwtrack::assert_failed(#cond, __FILE__, __LINE__))
#endif
