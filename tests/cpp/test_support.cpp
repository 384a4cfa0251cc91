// The allocation-proof machinery must itself be proven: each counter is shown to see an
// allocation of its kind (so a "0 allocations" result elsewhere means something), and the
// EigenNoMalloc guard is shown to abort on an Eigen heap allocation and to allow fixed-size work.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "eigen_no_malloc.hpp"
#include "fmcwtrack/config/ti_cfg.hpp"

namespace fmcwtrack::test {
namespace {

// Keeps the compiler from eliding an allocation/deallocation pair (C++14 permits eliding
// new/delete, and GCC also removes unused malloc/free pairs).
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

TEST(AllocCounter, CountsOperatorNewOnce) {
  const std::size_t new_before = operator_new_count();
  const std::size_t malloc_before = malloc_count();
  AllocationScope scope;
  int* p = new int(42);
  escape(p);
  delete p;
  EXPECT_EQ(scope.allocations(), 1u);
  EXPECT_EQ(operator_new_count() - new_before, 1u);
  // operator new does not go through the counted malloc, so nothing is counted twice.
  EXPECT_EQ(malloc_count() - malloc_before, 0u);
}

TEST(AllocCounter, CountsArrayAlignedAndNothrowNew) {
  AllocationScope scope;
  auto* a = new double[16];
  escape(a);
  delete[] a;
  struct alignas(64) Wide {
    float v[16];
  };
  auto* w = new Wide;
  escape(w);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(w) % 64, 0u);
  delete w;
  int* n = new (std::nothrow) int(1);
  escape(n);
  delete n;
  EXPECT_EQ(scope.allocations(), 3u);
}

TEST(AllocCounter, CountsStandardContainerGrowth) {
  AllocationScope scope;
  std::vector<int> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  escape(v.data());
  EXPECT_GE(scope.allocations(), 2u);  // geometric growth reallocates several times
  const std::size_t after_fill = scope.allocations();
  v.clear();
  for (int i = 0; i < 100; ++i) v.push_back(i);  // capacity is kept: no allocation
  EXPECT_EQ(scope.allocations(), after_fill);
}

TEST(AllocCounter, CountsRequestedBytes) {
  // The working-memory accounting: the bytes a configure() reserves (docs/ecu.md).
  AllocationScope scope;
  char* a = new char[1000];
  escape(a);
  std::vector<double> v;
  v.reserve(250);
  escape(v.data());
  delete[] a;
  EXPECT_EQ(scope.bytes(), 1000u + 250u * sizeof(double));
  if (malloc_counting_active()) {
    AllocationScope m;
    void* p = std::calloc(3, 100);
    escape(p);
    std::free(p);
    EXPECT_EQ(m.bytes(), 300u);
  }
}

TEST(AllocCounter, NothingCountedWhenNothingAllocates) {
  AllocationScope scope;
  int stack[64];
  for (int i = 0; i < 64; ++i) stack[i] = i * i;
  escape(stack);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(scope.bytes(), 0u);
}

TEST(AllocCounter, CountsMallocCallocRealloc) {
  if (!malloc_counting_active())
    GTEST_SKIP() << "malloc is not interposed here (ASan or not glibc)";
  const std::size_t before = malloc_count();
  AllocationScope scope;
  void* m = std::malloc(100);
  escape(m);
  void* c = std::calloc(10, 10);
  escape(c);
  m = std::realloc(m, 4000);
  escape(m);
  void* al = std::aligned_alloc(64, 256);
  escape(al);
  void* pm = nullptr;
  ASSERT_EQ(posix_memalign(&pm, 64, 256), 0);
  escape(pm);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(al) % 64, 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(pm) % 64, 0u);
  std::free(pm);
  std::free(al);
  std::free(c);
  std::free(m);
  EXPECT_EQ(malloc_count() - before, 5u);
  EXPECT_EQ(scope.allocations(), 5u);
}

TEST(AllocCounter, SeesAllocationsInsideTheCLibrary) {
  if (!malloc_counting_active())
    GTEST_SKIP() << "malloc is not interposed here (ASan or not glibc)";
  // strdup allocates inside glibc: interposition covers the library's own calls, not only ours.
  AllocationScope scope;
  char* s = strdup("fmcwtrack");
  escape(s);
  std::free(s);
  EXPECT_EQ(scope.allocations(), 1u);
}

TEST(AllocCounter, TiCfgParserIsAllocationFreeOnGlibc) {
  if (!malloc_counting_active())
    GTEST_SKIP() << "malloc is not interposed here (ASan or not glibc)";
  // Not a hot path, but a fact worth pinning: on glibc the parser (strtod included) takes no
  // heap. newlib's strtod does allocate (Balloc), which is why the firmware example keeps a small
  // sealed malloc arena for init (docs/ecu.md).
  const std::string cfg =
      "channelCfg 15 3 0\nadcCfg 2 1\nadcbufCfg -1 0 1 1 1\n"
      "profileCfg 0 77 7 6 48 0 0 30 1 256 6250 0 0 30\n"
      "chirpCfg 0 0 0 0 0 0 0 1\nchirpCfg 1 1 0 0 0 0 0 2\nframeCfg 0 1 128 0 50 1 0\n";
  RadarConfig out;
  AllocationScope scope;
  ASSERT_TRUE(parse_ti_cfg(cfg.data(), cfg.size(), &out).is_ok());
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(EigenNoMalloc, FixedSizeWorkIsAllowed) {
  EigenNoMalloc guard;
  Eigen::Matrix4f p = Eigen::Matrix4f::Identity() * 2.0f;
  const Eigen::Matrix4f f = Eigen::Matrix4f::Random();
  p = f * p * f.transpose() + Eigen::Matrix4f::Identity();
  const Eigen::Vector4f x = p.inverse() * Eigen::Vector4f::Ones();
  escape(const_cast<float*>(x.data()));
  EXPECT_TRUE(x.allFinite());
}

TEST(EigenNoMalloc, GuardRestoresThePreviousState) {
  if (!EigenNoMalloc::kActive) GTEST_SKIP() << "configure with -DFMCWTRACK_EIGEN_NO_MALLOC=ON";
#if defined(EIGEN_RUNTIME_NO_MALLOC)
  EXPECT_TRUE(Eigen::internal::is_malloc_allowed());
  {
    EigenNoMalloc outer;
    EXPECT_FALSE(Eigen::internal::is_malloc_allowed());
    {
      EigenNoMalloc inner;
      EXPECT_FALSE(Eigen::internal::is_malloc_allowed());
    }
    EXPECT_FALSE(Eigen::internal::is_malloc_allowed());  // inner restored "forbidden"
  }
  EXPECT_TRUE(Eigen::internal::is_malloc_allowed());
  Eigen::MatrixXf allowed(64, 64);  // allowed again outside the guard
  allowed.setZero();
  EXPECT_EQ(allowed.sum(), 0.0f);
#endif
}

void allocate_dynamic_matrix_under_guard() {
  EigenNoMalloc guard;
  Eigen::MatrixXf m(32, 32);
  m.setOnes();
  escape(m.data());
}

TEST(EigenNoMallocDeathTest, AbortsOnEigenHeapAllocation) {
  if (!EigenNoMalloc::kActive) GTEST_SKIP() << "configure with -DFMCWTRACK_EIGEN_NO_MALLOC=ON";
  // The default "fast" style forks; "threadsafe" re-executes the binary, which qemu-user cannot.
  EXPECT_DEATH(allocate_dynamic_matrix_under_guard(), "heap allocation is forbidden");
}

}  // namespace
}  // namespace fmcwtrack::test
