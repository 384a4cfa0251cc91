// The bare-metal runtime the firmware brings: where memory comes from, and what a fatal error
// does. Nothing here is fmcwtrack API; it is the ECU integrator's side of the contract.
//
// Memory: the core's configure() calls may allocate (sized-once std::vector storage); the
// per-frame process()/step() calls never do. So operator new draws from a static arena that
// init seals: an allocation after firmware::seal_heap() is a programming error and traps, which
// makes "no allocation after init" a property enforced at run time, not only tested on a host.
// operator delete is a no-op: configure-time storage lives as long as the firmware.
//
// newlib's own malloc (its strtod takes small bignum buffers, stdio its buffers) gets a separate
// small _sbrk arena, sealed at the same moment.
//
// -fno-exceptions: the library's std::__throw_* helpers would pull the unwinder and exception
// objects into the image (tens of KiB); a firmware provides trapping versions instead, as the
// libstdc++ manual's "doing without" exceptions section describes.
#include "runtime.hpp"

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <new>

namespace firmware {
namespace {

alignas(16) unsigned char g_arena[kArenaBytes];
std::size_t g_arena_used = 0;
alignas(8) unsigned char g_sbrk_arena[kSbrkBytes];
std::size_t g_sbrk_used = 0;
bool g_sealed = false;

void* arena_alloc(std::size_t size, std::size_t align) noexcept {
  if (g_sealed) fatal("heap allocation after init");
  if (align < alignof(std::max_align_t)) align = alignof(std::max_align_t);
  const std::size_t start = (g_arena_used + align - 1) / align * align;
  if (size > kArenaBytes || start > kArenaBytes - size) fatal("init arena exhausted");
  g_arena_used = start + size;
  return g_arena + start;
}

}  // namespace

void seal_heap() noexcept { g_sealed = true; }
std::size_t arena_used() noexcept { return g_arena_used; }

[[noreturn]] void fatal(const char* /*why*/) noexcept {
  // A real ECU records `why` and enters its safe state; here: stop.
  for (;;) __builtin_trap();
}

}  // namespace firmware

void* operator new(std::size_t size) { return firmware::arena_alloc(size, 0); }
void* operator new[](std::size_t size) { return firmware::arena_alloc(size, 0); }
void* operator new(std::size_t size, std::align_val_t al) {
  return firmware::arena_alloc(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return firmware::arena_alloc(size, static_cast<std::size_t>(al));
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return firmware::arena_alloc(size, 0);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return firmware::arena_alloc(size, 0);
}
void operator delete(void*) noexcept {}
void operator delete[](void*) noexcept {}
void operator delete(void*, std::size_t) noexcept {}
void operator delete[](void*, std::size_t) noexcept {}
void operator delete(void*, std::align_val_t) noexcept {}
void operator delete[](void*, std::align_val_t) noexcept {}
void operator delete(void*, std::size_t, std::align_val_t) noexcept {}
void operator delete[](void*, std::size_t, std::align_val_t) noexcept {}

extern "C" void* _sbrk(std::ptrdiff_t increment) {
  using firmware::g_sbrk_arena;
  using firmware::g_sbrk_used;
  if (firmware::g_sealed || increment < 0 ||
      static_cast<std::size_t>(increment) > firmware::kSbrkBytes - g_sbrk_used) {
    errno = ENOMEM;
    return reinterpret_cast<void*>(-1);
  }
  void* p = g_sbrk_arena + g_sbrk_used;
  g_sbrk_used += static_cast<std::size_t>(increment);
  return p;
}

// libstdc++'s throw helpers (bits/functexcept.h), replaced so no unwinder is linked.
namespace std {
void __throw_bad_alloc() { firmware::fatal("bad_alloc"); }
void __throw_bad_array_new_length() { firmware::fatal("bad_array_new_length"); }
void __throw_length_error(const char*) { firmware::fatal("length_error"); }
void __throw_out_of_range(const char*) { firmware::fatal("out_of_range"); }
void __throw_out_of_range_fmt(const char*, ...) { firmware::fatal("out_of_range"); }
void __throw_logic_error(const char*) { firmware::fatal("logic_error"); }
void __throw_invalid_argument(const char*) { firmware::fatal("invalid_argument"); }
void __throw_bad_function_call() { firmware::fatal("bad_function_call"); }
}  // namespace std
