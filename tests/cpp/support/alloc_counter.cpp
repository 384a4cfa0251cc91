#include "alloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define FMCWTRACK_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FMCWTRACK_TEST_ASAN 1
#endif
#endif

// glibc documents malloc replacement by ELF symbol interposition; its own allocator stays
// reachable under the __libc_* names, so the replacements below only count and forward.
#if defined(__GLIBC__) && !defined(FMCWTRACK_TEST_ASAN)
#define FMCWTRACK_TEST_COUNT_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* ptr);
}
#endif

namespace {
std::atomic<std::size_t> g_new_calls{0};
std::atomic<std::size_t> g_malloc_calls{0};
std::atomic<std::size_t> g_bytes{0};

#if defined(FMCWTRACK_TEST_COUNT_MALLOC)
void* raw_alloc(std::size_t size) { return __libc_malloc(size); }
void* raw_aligned_alloc(std::size_t align, std::size_t size) {
  return __libc_memalign(align, size);
}
void raw_free(void* p) { __libc_free(p); }
#else
void* raw_alloc(std::size_t size) { return std::malloc(size); }
void* raw_aligned_alloc(std::size_t align, std::size_t size) {
  return std::aligned_alloc(align, (size + align - 1) / align * align);
}
void raw_free(void* p) { std::free(p); }
#endif

// operator new bypasses the counted malloc below, so each allocation is counted once.
void* counted_new(std::size_t size, std::size_t align) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(size, std::memory_order_relaxed);
  if (size == 0) size = 1;
  void* p = align > alignof(std::max_align_t) ? raw_aligned_alloc(align, size) : raw_alloc(size);
  if (p == nullptr) std::abort();  // the tests never run out of memory; abort is clearer than UB
  return p;
}
}  // namespace

namespace fmcwtrack::test {
std::size_t operator_new_count() noexcept { return g_new_calls.load(std::memory_order_relaxed); }
std::size_t malloc_count() noexcept { return g_malloc_calls.load(std::memory_order_relaxed); }
std::size_t allocation_count() noexcept { return operator_new_count() + malloc_count(); }
std::size_t allocated_bytes() noexcept { return g_bytes.load(std::memory_order_relaxed); }
bool malloc_counting_active() noexcept {
#if defined(FMCWTRACK_TEST_COUNT_MALLOC)
  return true;
#else
  return false;
#endif
}
}  // namespace fmcwtrack::test

void* operator new(std::size_t size) { return counted_new(size, 0); }
void* operator new[](std::size_t size) { return counted_new(size, 0); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_new(size, 0);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_new(size, 0);
}
void* operator new(std::size_t size, std::align_val_t al) {
  return counted_new(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return counted_new(size, static_cast<std::size_t>(al));
}
void* operator new(std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  return counted_new(size, static_cast<std::size_t>(al));
}
void* operator new[](std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  return counted_new(size, static_cast<std::size_t>(al));
}
void operator delete(void* p) noexcept { raw_free(p); }
void operator delete[](void* p) noexcept { raw_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t) noexcept { raw_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { raw_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { raw_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { raw_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { raw_free(p); }

#if defined(FMCWTRACK_TEST_COUNT_MALLOC)
// The malloc family (glibc declares them noexcept), interposed for the whole process (glibc's own
// internal calls included). free is replaced too, as glibc requires of a replacement; it forwards
// to the same allocator.
namespace {
void count_malloc(std::size_t bytes) {
  g_malloc_calls.fetch_add(1, std::memory_order_relaxed);
  g_bytes.fetch_add(bytes, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) noexcept {
  count_malloc(size);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  count_malloc(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) noexcept {
  count_malloc(size);
  return __libc_realloc(ptr, size);
}
void free(void* ptr) noexcept { __libc_free(ptr); }
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_malloc(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_malloc(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  count_malloc(size);
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
