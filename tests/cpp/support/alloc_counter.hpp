// Counts heap allocations made through operator new (replaced in alloc_counter.cpp), so tests
// can prove that a hot path allocates nothing.
#pragma once

#include <cstddef>

namespace fmcwtrack::test {

std::size_t allocation_count() noexcept;

// Counts the allocations made while it is alive.
class AllocationScope {
 public:
  AllocationScope() noexcept : start_(allocation_count()) {}
  std::size_t allocations() const noexcept { return allocation_count() - start_; }

 private:
  std::size_t start_;
};

}  // namespace fmcwtrack::test
