// Voxel grid: same cells and centroids as a straightforward reference, overflow is degraded.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "cloud_builders.h"
#include "stereonav/algo/filter/voxel_grid.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::filter {
namespace {

using Key = std::tuple<int, int, int>;
struct Acc {
  double x = 0, y = 0, z = 0;
  int n = 0;
};

// Reference: floor(p * (1/leaf)) as PCL computes it, std::map accumulation.
std::map<Key, Acc> reference(const std::vector<Eigen::Vector3f>& pts, float leaf) {
  const float inv = 1.0f / leaf;
  std::map<Key, Acc> m;
  for (const auto& p : pts) {
    Acc& a = m[{static_cast<int>(std::floor(p.x() * inv)), static_cast<int>(std::floor(p.y() * inv)),
                static_cast<int>(std::floor(p.z() * inv))}];
    a.x += p.x();
    a.y += p.y();
    a.z += p.z();
    ++a.n;
  }
  return m;
}

TEST(VoxelGrid, MatchesReferenceCountsAndCentroids) {
  test::TestRng rng(7);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20000; ++i) pts.emplace_back(rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-0.5f, 1.5f));
  const cloud::PointCloud in = test::cloud_of(pts);
  VoxelGrid grid(VoxelGridConfig{0.25f, 8192});
  cloud::PointCloud out(8192);
  VoxelStats st;
  ASSERT_EQ(grid.downsample(in.view(), out, st), Status::kOk);
  const auto ref = reference(pts, 0.25f);
  ASSERT_EQ(st.voxels, ref.size());
  ASSERT_EQ(out.size(), ref.size());
  for (std::size_t v = 0; v < out.size(); ++v) {
    const float inv = 4.0f;
    const Key k{static_cast<int>(std::floor(out.x()[v] * inv)), static_cast<int>(std::floor(out.y()[v] * inv)),
                static_cast<int>(std::floor(out.z()[v] * inv))};
    const auto it = ref.find(k);
    ASSERT_NE(it, ref.end());
    EXPECT_NEAR(out.x()[v], it->second.x / it->second.n, 1e-4);
    EXPECT_NEAR(out.y()[v], it->second.y / it->second.n, 1e-4);
    EXPECT_NEAR(out.z()[v], it->second.z / it->second.n, 1e-4);
  }
}

TEST(VoxelGrid, IndexIsFloorAlignedToTheOrigin) {
  std::int32_t ix, iy, iz;
  VoxelGrid grid(VoxelGridConfig{0.05f, 16});
  ASSERT_TRUE(grid.index_of(-0.01f, 0.0f, 0.049f, ix, iy, iz));
  EXPECT_EQ(ix, -1);  // floor, not truncation toward zero
  EXPECT_EQ(iy, 0);
  EXPECT_EQ(iz, 0);
  ASSERT_TRUE(grid.index_of(-0.05f, 0.1f, -1.0f, ix, iy, iz));
  EXPECT_EQ(ix, -1);
  EXPECT_EQ(iz, -20);
}

TEST(VoxelGrid, AllPointsInOneVoxelGiveTheirCentroid) {
  const cloud::PointCloud in = test::cloud_of({{0.01f, 0.01f, 0.01f}, {0.03f, 0.01f, 0.01f}, {0.02f, 0.04f, 0.04f}});
  VoxelGrid grid(VoxelGridConfig{0.05f, 4});
  cloud::PointCloud out(4);
  VoxelStats st;
  ASSERT_EQ(grid.downsample(in.view(), out, st), Status::kOk);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out.x()[0], 0.02f);
  EXPECT_FLOAT_EQ(out.y()[0], 0.02f);
}

TEST(VoxelGrid, MoreVoxelsThanCapacityIsDegradedAndCountedWithoutOverwrite) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 10; ++i) pts.emplace_back(i * 1.0f + 0.5f, 0.5f, 0.5f);
  pts.emplace_back(0.6f, 0.6f, 0.6f);  // lands in the first voxel, still accepted
  const cloud::PointCloud in = test::cloud_of(pts);
  VoxelGrid grid(VoxelGridConfig{1.0f, 4});
  cloud::PointCloud out(4);
  VoxelStats st;
  EXPECT_EQ(grid.downsample(in.view(), out, st), Status::kCapacityExceeded);
  EXPECT_TRUE(st.degraded());
  EXPECT_EQ(st.voxels, 4u);
  EXPECT_EQ(st.overflow_points, 6u);
  EXPECT_FLOAT_EQ(out.x()[0], 0.55f);  // first voxel intact, with the late point in it
  EXPECT_FLOAT_EQ(out.x()[3], 3.5f);
}

TEST(VoxelGrid, OutOfKeyRangeIsCountedNotWrapped) {
  const cloud::PointCloud in = test::cloud_of({{1e8f, 0, 0}, {0, 0, 0}});
  VoxelGrid grid(VoxelGridConfig{0.05f, 4});
  cloud::PointCloud out(4);
  VoxelStats st;
  EXPECT_EQ(grid.downsample(in.view(), out, st), Status::kCapacityExceeded);
  EXPECT_EQ(st.out_of_range_points, 1u);
  EXPECT_EQ(st.voxels, 1u);
}

TEST(VoxelGrid, EmptyAndNonFiniteInputGiveNoVoxels) {
  cloud::PointCloud empty(1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const cloud::PointCloud nans = test::cloud_of({{nan, 0, 0}, {0, std::numeric_limits<float>::infinity(), 0}});
  VoxelGrid grid(VoxelGridConfig{0.05f, 4});
  cloud::PointCloud out(4);
  VoxelStats st;
  EXPECT_EQ(grid.downsample(empty.view(), out, st), Status::kOk);
  EXPECT_EQ(st.voxels, 0u);
  EXPECT_EQ(grid.downsample(nans.view(), out, st), Status::kOk);
  EXPECT_EQ(st.voxels, 0u);
}

TEST(VoxelGrid, FramesAreIndependentAndSteadyStateAllocatesNothing) {
  test::TestRng rng(3);
  std::vector<Eigen::Vector3f> a, b;
  for (int i = 0; i < 5000; ++i) a.emplace_back(rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(0, 1));
  for (int i = 0; i < 5000; ++i) b.emplace_back(rng.uniform(-2, 0), rng.uniform(-2, 0), rng.uniform(0, 1));
  const cloud::PointCloud ca = test::cloud_of(a), cb = test::cloud_of(b);
  VoxelGrid grid(VoxelGridConfig{0.1f, 20000});
  cloud::PointCloud out(20000);
  VoxelStats st_a, st_b, st_a2;
  EXPECT_EQ(grid.downsample(ca.view(), out, st_a), Status::kOk);
  hal::alloc_guard::Scope guard;
  EXPECT_EQ(grid.downsample(cb.view(), out, st_b), Status::kOk);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_LT(out.x()[i], 0.0f);
  EXPECT_EQ(grid.downsample(ca.view(), out, st_a2), Status::kOk);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(st_a.voxels, st_a2.voxels);
}

TEST(VoxelGrid, RejectsUnusableConfig) {
  EXPECT_STREQ(validate(VoxelGridConfig{0.0f, 10}).field, "leaf_m");
  EXPECT_STREQ(validate(VoxelGridConfig{0.05f, 0}).field, "max_voxels");
  EXPECT_FALSE(validate(VoxelGridConfig{}));
}

}  // namespace
}  // namespace stereonav::filter
