// Span<T>: a pointer and a length over storage someone else owns (C++17 has no std::span). The
// stages of a step pass each other their arrays this way: no copy, no ownership.
#pragma once

#include <cstddef>

#include "fmcwtrack/core/assert.hpp"

namespace fmcwtrack {

template <typename T>
struct Span {
  T* ptr = nullptr;
  std::size_t len = 0;

  constexpr Span() noexcept = default;
  constexpr Span(T* p, std::size_t n) noexcept : ptr(p), len(n) {}
  template <typename U>
  constexpr Span(const Span<U>& o) noexcept : ptr(o.ptr), len(o.len) {}  // T* from U*

  std::size_t size() const noexcept { return len; }
  T* data() const noexcept { return ptr; }
  T* begin() const noexcept { return ptr; }
  T* end() const noexcept { return ptr + len; }
  T& operator[](std::size_t i) const noexcept {
    FMCWTRACK_ASSERT(i < len);
    return ptr[i];
  }
};

}  // namespace fmcwtrack
