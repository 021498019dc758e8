// The fused filter+voxel pass gives exactly what the unfused stages give.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "cloud_builders.h"
#include "stereonav/algo/filter/filter_voxel_pass.h"

namespace stereonav::filter {
namespace {

cloud::PointCloud noisy_optical_scene(std::size_t w, std::size_t h) {
  test::TestRng rng(11);
  cloud::PointCloud c(w * h);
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
  const cloud::PointCloud in = noisy_optical_scene(331, 97);  // awkward size: not a multiple of the block
  const cloud::RigidTransform T = cloud::optical_to_robot(cloud::Extrinsics{0.9f, deg_to_rad(10.0f), 0.01f});
  const FilterConfig fc;
  VoxelGrid grid_a(VoxelGridConfig{0.05f, 65536}), grid_b(VoxelGridConfig{0.05f, 65536});
  cloud::PointCloud fused(65536), filtered(in.size()), unfused(65536);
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
  const cloud::PointCloud in = noisy_optical_scene(64, 64);
  VoxelGrid grid(VoxelGridConfig{0.05f, 100});
  cloud::PointCloud out(100);
  FilterStats fs;
  VoxelStats vs;
  FilterConfig fc;
  fc.passthrough = false;
  EXPECT_EQ(filter_and_voxelize(in.view(), cloud::RigidTransform{}, fc, grid, out, fs, vs), Status::kCapacityExceeded);
  EXPECT_TRUE(vs.degraded());
  EXPECT_EQ(vs.voxels, 100u);
  EXPECT_GT(vs.overflow_points, 0u);
  EXPECT_EQ(out.size(), 100u);  // the partial voxel cloud, not the raw input
}

TEST(FilterVoxelPass, HugeTranslationPointsAreCountedOutOfRange) {
  const cloud::PointCloud in = test::cloud_of({{0, 0, 1}, {0, 0, 2}});
  cloud::RigidTransform T;
  T.t = Eigen::Vector3f(1e6f, 0, 0);  // 2e7 voxels away: beyond the 21-bit key
  VoxelGrid grid(VoxelGridConfig{0.05f, 16});
  cloud::PointCloud out(16);
  FilterStats fs;
  VoxelStats vs;
  FilterConfig fc;
  fc.passthrough = false;
  EXPECT_EQ(filter_and_voxelize(in.view(), T, fc, grid, out, fs, vs), Status::kCapacityExceeded);
  EXPECT_EQ(vs.out_of_range_points, 2u);
  EXPECT_EQ(vs.voxels, 0u);
}

// Straightforward reference: transform, filter and voxelise point by point into a std::map.
struct RefVoxel {
  double x = 0, y = 0, z = 0;
  int n = 0;
};
std::map<std::tuple<int, int, int>, RefVoxel> reference_voxels(cloud::CloudView in, const cloud::RigidTransform& T,
                                                               const FilterConfig& c, float leaf) {
  std::map<std::tuple<int, int, int>, RefVoxel> m;
  const float inv = 1.0f / leaf;
  // The same per-point arithmetic as the pass (so rounding at cell borders agrees), with
  // std::floor and a map in place of the block loops and the hash.
  const PointFilterKernel k = PointFilterKernel::make(T, c);
  for (std::size_t i = 0; i < in.size; ++i) {
    if (!k.valid(in.x[i], in.y[i], in.z[i])) continue;
    float px, py, pz;
    k.to_robot(in.x[i], in.y[i], in.z[i], px, py, pz);
    if (!k.in_band(pz)) continue;
    RefVoxel& v = m[{static_cast<int>(std::floor(px * inv)), static_cast<int>(std::floor(py * inv)),
                     static_cast<int>(std::floor(pz * inv))}];
    v.x += px;
    v.y += py;
    v.z += pz;
    ++v.n;
  }
  return m;
}

TEST(FilterVoxelPass, MatchesAPointByPointReferenceOnAwkwardShapesAndValues) {
  test::TestRng rng(21);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const cloud::RigidTransform T = cloud::optical_to_robot(cloud::Extrinsics{0.7f, deg_to_rad(15.0f), deg_to_rad(-2.0f), 0.1f});
  FilterConfig fc;
  fc.max_range_m = 8.0f;
  // Organized widths below, at and around the tile/block sizes, and one unorganized cloud.
  for (const auto& [w, h] : {std::pair<std::uint32_t, std::uint32_t>{1, 1}, {3, 5}, {31, 9}, {32, 8}, {33, 17},
                            {257, 3}, {1000, 1}}) {
    cloud::PointCloud c(std::size_t{w} * h);
    c.resize(std::size_t{w} * h, w, h);
    for (std::size_t i = 0; i < c.size(); ++i) {
      const float u = rng.uniform(0, 1);
      // Clusters of repeated points (runs), plus NaN, ±Inf, huge and out-of-range values.
      const float base = (i / 7) * 0.013f;
      c.x()[i] = u < 0.05f ? nan : u < 0.07f ? inf : u < 0.08f ? 1e30f : rng.uniform(-2, 2) * 0.1f + base;
      c.y()[i] = u < 0.09f ? -inf : rng.uniform(-0.5f, 0.9f);
      c.z()[i] = rng.uniform(0.05f, 9.0f);
    }
    for (const float leaf : {0.02f, 0.05f, 0.5f}) {
      VoxelGrid grid(VoxelGridConfig{leaf, 1u << 16});
      cloud::PointCloud out(1u << 16);
      FilterStats fs;
      VoxelStats vs;
      ASSERT_EQ(filter_and_voxelize(c.view(), T, fc, grid, out, fs, vs), Status::kOk);
      const auto ref = reference_voxels(c.view(), T, fc, leaf);
      ASSERT_EQ(out.size(), ref.size()) << w << "x" << h << " leaf " << leaf;
      std::size_t kept = 0;
      for (const auto& [key, v] : ref) kept += static_cast<std::size_t>(v.n);
      EXPECT_EQ(fs.points_kept, kept);
      for (std::size_t i = 0; i < out.size(); ++i) {
        const float inv = 1.0f / leaf;
        const auto it = ref.find({static_cast<int>(std::floor(out.x()[i] * inv)),
                                  static_cast<int>(std::floor(out.y()[i] * inv)),
                                  static_cast<int>(std::floor(out.z()[i] * inv))});
        ASSERT_NE(it, ref.end());
        EXPECT_NEAR(out.x()[i], it->second.x / it->second.n, 1e-4);
        EXPECT_NEAR(out.y()[i], it->second.y / it->second.n, 1e-4);
        EXPECT_NEAR(out.z()[i], it->second.z / it->second.n, 1e-4);
      }
    }
  }
}

TEST(FilterVoxelPass, FrameLargerThanTheExactCountLimitIsRefusedUnread) {
  float one = 1.0f;
  cloud::CloudView huge{&one, &one, &one, VoxelGrid::kMaxFramePoints + 1, 1, 1};  // never dereferenced past [0]
  VoxelGrid grid(VoxelGridConfig{0.05f, 16});
  cloud::PointCloud out(16);
  FilterStats fs;
  VoxelStats vs;
  EXPECT_EQ(filter_and_voxelize(huge, cloud::RigidTransform{}, FilterConfig{}, grid, out, fs, vs), Status::kInvalidArgument);
  EXPECT_EQ(grid.downsample(huge, out, vs), Status::kInvalidArgument);
  EXPECT_EQ(vs.voxels, 0u);
}

}  // namespace
}  // namespace stereonav::filter
