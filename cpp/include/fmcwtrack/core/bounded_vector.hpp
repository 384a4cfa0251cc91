// BoundedVector<T>: a vector whose storage is reserved once, at configure time, and never grows.
// push_back() past capacity returns false instead of allocating, so hot paths stay
// allocation-free and overflow is the caller's documented policy, never an overrun.
#pragma once

#include <cstddef>
#include <vector>

#include "fmcwtrack/core/assert.hpp"

namespace fmcwtrack {

template <typename T>
class BoundedVector {
 public:
  BoundedVector() = default;
  explicit BoundedVector(std::size_t capacity) { reset_capacity(capacity); }

  // Allocates; call only from configure().
  void reset_capacity(std::size_t capacity) {
    storage_.clear();
    storage_.shrink_to_fit();
    storage_.resize(capacity);
    size_ = 0;
  }

  std::size_t capacity() const noexcept { return storage_.size(); }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == storage_.size(); }
  void clear() noexcept { size_ = 0; }

  // Returns false (and stores nothing) when full.
  bool push_back(const T& value) noexcept {
    if (size_ == storage_.size()) return false;
    storage_[size_++] = value;
    return true;
  }
  void pop_back() noexcept {
    FMCWTRACK_ASSERT(size_ > 0);
    --size_;
  }
  // Shrinks to n <= size().
  void truncate(std::size_t n) noexcept {
    if (n < size_) size_ = n;
  }
  // Sets the size to n <= capacity (elements keep whatever value they had).
  void resize_within_capacity(std::size_t n) noexcept {
    FMCWTRACK_ASSERT(n <= storage_.size());
    size_ = n <= storage_.size() ? n : storage_.size();
  }

  T& operator[](std::size_t i) noexcept {
    FMCWTRACK_ASSERT(i < size_);
    return storage_[i];
  }
  const T& operator[](std::size_t i) const noexcept {
    FMCWTRACK_ASSERT(i < size_);
    return storage_[i];
  }
  T* data() noexcept { return storage_.data(); }
  const T* data() const noexcept { return storage_.data(); }
  T* begin() noexcept { return storage_.data(); }
  T* end() noexcept { return storage_.data() + size_; }
  const T* begin() const noexcept { return storage_.data(); }
  const T* end() const noexcept { return storage_.data() + size_; }

 private:
  std::vector<T> storage_;
  std::size_t size_ = 0;
};

}  // namespace fmcwtrack
