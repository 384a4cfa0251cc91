// Counts heap allocations so tests can prove that a hot path allocates nothing.
//
// alloc_counter.cpp replaces operator new/delete (every build) and, on glibc without
// AddressSanitizer, also interposes malloc/calloc/realloc/aligned_alloc/posix_memalign/memalign,
// forwarding to glibc's own allocator (__libc_malloc, ...). Each allocation is counted once,
// whichever path it takes. Under ASan the malloc family is left to ASan's interceptors (two
// interposers of malloc cannot both win), so only operator new is counted there:
// malloc_counting_active() says which case a build is in.
#pragma once

#include <cstddef>

namespace fmcwtrack::test {

// All counted allocations so far (operator new + the malloc family).
std::size_t allocation_count() noexcept;
// The part of allocation_count() that came through operator new / new[].
std::size_t operator_new_count() noexcept;
// The part that came through malloc, calloc, realloc, aligned_alloc, posix_memalign, memalign.
std::size_t malloc_count() noexcept;
// True when malloc and friends are interposed and counted (glibc, no ASan).
bool malloc_counting_active() noexcept;
// Bytes requested by the counted allocations so far (realloc counts its new size). Frees are
// not subtracted: over a configure() call this is the working memory it reserved.
std::size_t allocated_bytes() noexcept;

// Counts the allocations (and the bytes they requested) made while it is alive.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()), start_bytes_(allocated_bytes()) {}
  std::size_t allocations() const noexcept { return allocation_count() - start_; }
  std::size_t bytes() const noexcept { return allocated_bytes() - start_bytes_; }

 private:
  std::size_t start_;
  std::size_t start_bytes_;
};

}  // namespace fmcwtrack::test
