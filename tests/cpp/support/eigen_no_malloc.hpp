// EigenNoMalloc: while alive, any heap allocation by Eigen aborts with Eigen's message
// "heap allocation is forbidden". Needs the build option FMCWTRACK_EIGEN_NO_MALLOC=ON (which
// defines EIGEN_RUNTIME_NO_MALLOC and keeps eigen_assert alive in the core and the tests);
// without it the guard does nothing and kActive is false.
//
// This is the second, independent proof of a no-allocation hot path: it holds under ASan, where
// malloc is not counted (alloc_counter.hpp), and it names Eigen as the allocator.
#pragma once

#include <Eigen/Core>

namespace fmcwtrack::test {

class EigenNoMalloc {
 public:
#if defined(EIGEN_RUNTIME_NO_MALLOC)
  static constexpr bool kActive = true;
  EigenNoMalloc() noexcept : previous_(Eigen::internal::is_malloc_allowed()) {
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~EigenNoMalloc() { Eigen::internal::set_is_malloc_allowed(previous_); }
#else
  static constexpr bool kActive = false;
  EigenNoMalloc() noexcept {}
  ~EigenNoMalloc() {}
#endif
  EigenNoMalloc(const EigenNoMalloc&) = delete;
  EigenNoMalloc& operator=(const EigenNoMalloc&) = delete;

 private:
#if defined(EIGEN_RUNTIME_NO_MALLOC)
  bool previous_;
#endif
};

}  // namespace fmcwtrack::test
