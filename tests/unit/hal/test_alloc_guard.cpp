// The allocation guard counts every heap allocation on the calling thread, and only there.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "stereonav/hal/alloc_guard.h"

namespace stereonav::hal {
namespace {

// Keeps the compiler from eliding a new/delete or malloc/free pair (C++14 allows it).
template <typename T>
T* escape(T* p) {
  asm volatile("" : : "g"(p) : "memory");
  return p;
}

TEST(AllocGuard, IsActiveInTestBinaries) { EXPECT_TRUE(alloc_guard::active()); }

TEST(AllocGuard, CountsOperatorNewAndTheMallocFamily) {
  alloc_guard::Scope s;
  auto p = std::unique_ptr<int>(escape(new int(3)));
  EXPECT_EQ(s.allocations(), 1u);
  void* m = escape(std::malloc(16));
  void* c = escape(std::calloc(4, 4));
  m = escape(std::realloc(m, 64));
  void* a = nullptr;
  ASSERT_EQ(posix_memalign(&a, 64, 128), 0);
  escape(a);
  void* al = escape(std::aligned_alloc(64, 128));
  EXPECT_EQ(s.allocations(), 6u);
  std::free(m);
  std::free(c);
  std::free(a);
  std::free(al);
  EXPECT_EQ(s.allocations(), 6u);  // frees are not allocations
}

TEST(AllocGuard, CountsHiddenAllocationsInLibraryCode) {
  alloc_guard::Scope s;
  std::vector<int> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  std::string str(100, 'x');
  EXPECT_GE(s.allocations(), 2u);
}

TEST(AllocGuard, NoAllocationCountsZero) {
  int buf[64];
  alloc_guard::Scope s;
  for (int i = 0; i < 64; ++i) buf[i] = i * i;
  EXPECT_EQ(s.allocations(), 0u);
  EXPECT_EQ(buf[8], 64);
}

TEST(AllocGuard, CountsArePerThread) {
  alloc_guard::Scope s;
  std::uint64_t other = 0;
  std::thread t([&other] {
    alloc_guard::Scope inner;
    for (int i = 0; i < 10; ++i) delete escape(new int(i));
    other = inner.allocations();
  });
  const std::uint64_t after_spawn = s.allocations();  // std::thread's own state
  t.join();
  EXPECT_EQ(other, 10u);
  EXPECT_EQ(s.allocations(), after_spawn);
}

TEST(AllocGuardDeathTest, AbortsOnAllocationWhenArmed) {
  EXPECT_DEATH(
      {
        alloc_guard::set_abort_on_allocation(true);
        delete escape(new int(1));
      },
      "heap allocation in a no-allocation section");
}

TEST(AllocGuard, DisarmedAllowsAllocationAgain) {
  alloc_guard::set_abort_on_allocation(true);
  alloc_guard::set_abort_on_allocation(false);
  delete escape(new int(2));
  SUCCEED();
}

}  // namespace
}  // namespace stereonav::hal
