// The counting operator new itself: every form of global new is counted once per call, and
// what it hands out is usable memory of the alignment asked for.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <new>
#include <vector>

#include "tests/common/alloc_counter.h"

namespace chicane::test {
namespace {

struct alignas(64) Wide {
  double v[8];
};

// Stores through a volatile, so the compiler may not elide a new/delete pair (C++14 allows that).
void* volatile g_sink = nullptr;
template <typename T>
T* Keep(T* p) {
  g_sink = p;
  return p;
}

TEST(AllocCounter, CountsEveryFormOfGlobalNew) {
  EXPECT_EQ(AllocationsDuring([] { delete Keep(new int(3)); }), 1);
  EXPECT_EQ(AllocationsDuring([] { delete[] Keep(new double[10]); }), 1);
  Wide* one = nullptr;
  Wide* three = nullptr;
  EXPECT_EQ(AllocationsDuring([&] { one = Keep(new Wide{}); }), 1);
  EXPECT_EQ(AllocationsDuring([&] { three = Keep(new Wide[3]); }), 1);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(one) % alignof(Wide), 0u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(three) % alignof(Wide), 0u);
  three[2].v[7] = 1.0;  // the whole array is usable (ASan checks the bounds)
  EXPECT_EQ(AllocationsDuring([&] {
              delete one;
              delete[] three;
            }),
            0);
  EXPECT_EQ(AllocationsDuring([] { ::operator delete(Keep(::operator new(0))); }), 1);
}

TEST(AllocCounter, SeesLibraryAllocationsAndNothingElse) {
  std::vector<double> v;
  v.reserve(4);
  // Within the reserved capacity a vector does not allocate; past it, it does.
  EXPECT_EQ(AllocationsDuring([&] {
              for (int i = 0; i < 4; ++i) v.push_back(i);
            }),
            0);
  EXPECT_GE(AllocationsDuring([&] { v.push_back(4.0); }), 1);
  EXPECT_EQ(AllocationsDuring([] { Keep(std::make_unique<std::vector<int>>(16)->data()); }), 2);
  EXPECT_EQ(v.size(), 5u);
}

}  // namespace
}  // namespace chicane::test
