// The fused filter+voxel pass gives exactly what the unfused stages give.
#include <gtest/gtest.h>

#include <limits>

#include "cloud_builders.h"
#include "stereonav/algo/filter/filter_voxel_pass.h"

namespace stereonav {
namespace {

PointCloud noisy_optical_scene(std::size_t w, std::size_t h) {
  test::TestRng rng(11);
  PointCloud c(w * h);
  c.resize(w * h, static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < w * h; ++i) {
    const float u = rng.uniform(-2.5f, 2.5f), v = rng.uniform(-1.0f, 1.2f), z = rng.uniform(0.05f, 25.0f);
    const bool hole = rng.uniform(0, 1) < 0.1f;
    c.x()[i] = hole ? nan : u;
    c.y()[i] = v;
    c.z()[i] = (i % 997 == 0) ? std::numeric_limits<float>::infinity() : z;
  }
  return c;
}

TEST(FilterVoxelPass, EqualsFilterThenVoxelGrid) {
  const PointCloud in = noisy_optical_scene(331, 97);  // awkward size: not a multiple of the block
  const RigidTransform T = optical_to_robot(Extrinsics{0.9f, deg_to_rad(10.0f), 0.01f});
  const FilterConfig fc;
  VoxelGrid grid_a(VoxelGridConfig{0.05f, 65536}), grid_b(VoxelGridConfig{0.05f, 65536});
  PointCloud fused(65536), filtered(in.size()), unfused(65536);
  FilterStats fs_a, fs_b;
  VoxelStats vs_a, vs_b;
  ASSERT_EQ(filter_and_voxelize(in.view(), T, fc, grid_a, fused, fs_a, vs_a), Status::kOk);
  ASSERT_EQ(filter_points(in.view(), T, fc, filtered, fs_b), Status::kOk);
  ASSERT_EQ(grid_b.downsample(filtered.view(), unfused, vs_b), Status::kOk);
  EXPECT_EQ(fs_a.points_in, fs_b.points_in);
  EXPECT_EQ(fs_a.points_valid, fs_b.points_valid);
  EXPECT_EQ(fs_a.points_kept, fs_b.points_kept);
  ASSERT_EQ(vs_a.voxels, vs_b.voxels);
  EXPECT_GT(vs_a.voxels, 1000u);
  for (std::size_t i = 0; i < fused.size(); ++i) {
    EXPECT_EQ(fused.x()[i], unfused.x()[i]);
    EXPECT_EQ(fused.y()[i], unfused.y()[i]);
    EXPECT_EQ(fused.z()[i], unfused.z()[i]);
  }
}

TEST(FilterVoxelPass, OverflowMarksTheFrameDegraded) {
  const PointCloud in = noisy_optical_scene(64, 64);
  VoxelGrid grid(VoxelGridConfig{0.05f, 100});
  PointCloud out(100);
  FilterStats fs;
  VoxelStats vs;
  FilterConfig fc;
  fc.passthrough = false;
  EXPECT_EQ(filter_and_voxelize(in.view(), RigidTransform{}, fc, grid, out, fs, vs), Status::kCapacityExceeded);
  EXPECT_TRUE(vs.degraded());
  EXPECT_EQ(vs.voxels, 100u);
  EXPECT_GT(vs.overflow_points, 0u);
  EXPECT_EQ(out.size(), 100u);  // the partial voxel cloud, not the raw input
}

TEST(FilterVoxelPass, HugeTranslationPointsAreCountedOutOfRange) {
  const PointCloud in = test::cloud_of({{0, 0, 1}, {0, 0, 2}});
  RigidTransform T;
  T.t = Eigen::Vector3f(1e6f, 0, 0);  // 2e7 voxels away: beyond the 21-bit key
  VoxelGrid grid(VoxelGridConfig{0.05f, 16});
  PointCloud out(16);
  FilterStats fs;
  VoxelStats vs;
  FilterConfig fc;
  fc.passthrough = false;
  EXPECT_EQ(filter_and_voxelize(in.view(), T, fc, grid, out, fs, vs), Status::kCapacityExceeded);
  EXPECT_EQ(vs.out_of_range_points, 2u);
  EXPECT_EQ(vs.voxels, 0u);
}

TEST(FilterVoxelPass, FrameLargerThanTheExactCountLimitIsRefusedUnread) {
  float one = 1.0f;
  CloudView huge{&one, &one, &one, VoxelGrid::kMaxFramePoints + 1, 1, 1};  // never dereferenced past [0]
  VoxelGrid grid(VoxelGridConfig{0.05f, 16});
  PointCloud out(16);
  FilterStats fs;
  VoxelStats vs;
  EXPECT_EQ(filter_and_voxelize(huge, RigidTransform{}, FilterConfig{}, grid, out, fs, vs), Status::kInvalidArgument);
  EXPECT_EQ(grid.downsample(huge, out, vs), Status::kInvalidArgument);
  EXPECT_EQ(vs.voxels, 0u);
}

}  // namespace
}  // namespace stereonav
