// AlignedVector<T>: a std::vector whose storage is 64-byte aligned (a cache line, and more than
// any SIMD width FFTW uses). The FFT work buffers use it so that FFTW sees the same alignment on
// every run (its planner picks codelets by alignment: a buffer that happened to be 8 bytes off
// would get a different plan, hence different output bits) and so that a plan made on one
// buffer can be executed on another one (BatchFft::execute(in, out)).
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace fmcwtrack {

inline constexpr std::size_t kBufferAlignment = 64;

template <typename T>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() noexcept = default;
  template <typename U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}  // NOLINT: rebind
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{kBufferAlignment}));
  }
  void deallocate(T* p, std::size_t) noexcept {
    ::operator delete (p, std::align_val_t{kBufferAlignment});
  }
  template <typename U>
  bool operator==(const AlignedAllocator<U>&) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const AlignedAllocator<U>&) const noexcept {
    return false;
  }
};

template <typename T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

}  // namespace fmcwtrack
