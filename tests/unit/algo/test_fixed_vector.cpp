// FixedVector and PointCloud: capacity fixed at init, overflow is a named, counted error.
#include <gtest/gtest.h>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav {
namespace {

TEST(FixedVector, FillsToCapacityThenRefusesAndCountsTheOverflow) {
  FixedVector<int> v(3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(v.push_back(i), Status::kOk);
  EXPECT_TRUE(v.full());
  EXPECT_EQ(v.push_back(99), Status::kCapacityExceeded);
  EXPECT_EQ(v.push_back(100), Status::kCapacityExceeded);
  EXPECT_EQ(v.size(), 3u);
  EXPECT_EQ(v.overflow(), 2u);
  EXPECT_EQ(v[2], 2);  // never overwritten
}

// push_back/resize return a CountedStatus: the vector counts each refusal, so a caller may drop it
// (a plain Status is [[nodiscard]]); it still compares and converts as a Status.
TEST(FixedVector, RefusalsAreCountedSoTheResultMayBeDropped) {
  FixedVector<int> v(1);
  v.push_back(1);
  v.push_back(2);
  EXPECT_EQ(v.size(), 1u);
  EXPECT_EQ(v.overflow(), 1u);
  const Status s = v.resize(5);
  EXPECT_EQ(s, Status::kCapacityExceeded);
  EXPECT_EQ(v.overflow(), 2u);
}

TEST(FixedVector, NeverAllocatesAfterConstruction) {
  FixedVector<float> v(1000);
  const float* storage = v.data();
  hal::alloc_guard::Scope guard;
  for (int round = 0; round < 10; ++round) {
    v.clear();
    for (int i = 0; i < 1001; ++i) v.push_back(static_cast<float>(i));
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(v.data(), storage);
}

TEST(FixedVector, ResizeBeyondCapacityFailsAndKeepsSize) {
  FixedVector<int> v(4);
  EXPECT_EQ(v.resize(4), Status::kOk);
  EXPECT_EQ(v.resize(5), Status::kCapacityExceeded);
  EXPECT_EQ(v.size(), 4u);
}

TEST(FixedVector, StorageIsCacheLineAligned) {
  FixedVector<float> v(7);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % FixedVector<float>::kAlignment, 0u);
}

TEST(FixedVector, MoveTransfersStorage) {
  FixedVector<int> a(2);
  a.push_back(5);
  FixedVector<int> b(std::move(a));
  EXPECT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0], 5);
  EXPECT_EQ(a.capacity(), 0u);
}

TEST(PointCloud, OverflowIsRefusedAndCounted) {
  cloud::PointCloud c(2);
  EXPECT_EQ(c.push_back(1, 2, 3), Status::kOk);
  EXPECT_EQ(c.push_back(4, 5, 6), Status::kOk);
  EXPECT_EQ(c.push_back(7, 8, 9), Status::kCapacityExceeded);
  EXPECT_EQ(c.size(), 2u);
  EXPECT_EQ(c.overflow(), 1u);
  EXPECT_FLOAT_EQ(c.view().z[1], 6.0f);
}

TEST(PointCloud, ResizeKeepsOrganizedShape) {
  cloud::PointCloud c(12);
  ASSERT_EQ(c.resize(12, 4, 3), Status::kOk);
  EXPECT_EQ(c.view().width, 4u);
  EXPECT_EQ(c.view().height, 3u);
  EXPECT_TRUE(c.view().organized());
  EXPECT_EQ(c.resize(13, 13, 1), Status::kCapacityExceeded);
}

}  // namespace
}  // namespace stereonav
