// The CUDA pipeline against the CPU reference (algo/): filter counts and voxel counts exactly,
// centroids and the floor plane within tolerance, no allocation
// per frame; on awkward sizes (1, 31, 257 points, a partial last block, tiny leaves, overflow).
// Every test skips when no CUDA device is present.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav {
namespace {

class Gpu : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!cuda::available(&why)) GTEST_SKIP() << "no CUDA device: " << why;
  }
};

struct Room {
  sim::SyntheticCloudConfig cfg;
  cloud::PointCloud cloud{1280 * 720};
  cloud::RigidTransform to_robot;
  Room() {
    sim::render_room_cloud(cfg, cloud);
    to_robot = cloud::optical_to_robot(cfg.extrinsics);
  }
};

const Room& room() {
  static const Room r;
  return r;
}

// Voxels as (key, centroid) sorted by key, the key from the centroid's cell.
std::vector<std::array<double, 4>> by_cell(const cloud::PointCloud& v, float leaf) {
  std::vector<std::array<double, 4>> out;
  const float inv = 1.0f / leaf;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double key = std::floor(v.x()[i] * inv) * 1e12 + std::floor(v.y()[i] * inv) * 1e6 + std::floor(v.z()[i] * inv);
    out.push_back({key, v.x()[i], v.y()[i], v.z()[i]});
  }
  std::sort(out.begin(), out.end());
  return out;
}

void expect_same_frame(const pipeline::CoreFrame& cpu, const pipeline::CoreFrame& gpu, float leaf, bool compare_floor) {
  EXPECT_EQ(gpu.filter.points_in, cpu.filter.points_in);
  EXPECT_EQ(gpu.filter.points_valid, cpu.filter.points_valid);
  EXPECT_EQ(gpu.filter.points_kept, cpu.filter.points_kept);
  EXPECT_EQ(gpu.voxel.voxels, cpu.voxel.voxels);
  EXPECT_EQ(gpu.voxel.out_of_range_points, cpu.voxel.out_of_range_points);
  EXPECT_EQ(gpu.degraded, cpu.degraded);
  ASSERT_EQ(gpu.voxels.size(), cpu.voxels.size());
  if (!cpu.degraded) {
    // The same cells with the same centroids (float sums on the CPU, exact fixed point on the GPU).
    double sum_c = 0, sum_g = 0;
    for (std::size_t i = 0; i < cpu.voxels.size(); ++i) {
      sum_c += cpu.voxels.x()[i] + cpu.voxels.y()[i] + cpu.voxels.z()[i];
      sum_g += gpu.voxels.x()[i] + gpu.voxels.y()[i] + gpu.voxels.z()[i];
    }
    EXPECT_NEAR(sum_g, sum_c, 1e-4 * static_cast<double>(cpu.voxels.size()) + 1e-6);
    const auto c = by_cell(cpu.voxels, leaf), g = by_cell(gpu.voxels, leaf);
    std::size_t mismatched = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const bool same = std::fabs(c[i][1] - g[i][1]) < 1e-4 && std::fabs(c[i][2] - g[i][2]) < 1e-4 &&
                        std::fabs(c[i][3] - g[i][3]) < 1e-4;
      mismatched += same ? 0 : 1;
    }
    // A centroid that rounds onto its cell's boundary may sort differently: allow a handful.
    EXPECT_LE(mismatched, c.size() / 1000 + 2);
  }
  if (compare_floor) {
    ASSERT_EQ(gpu.floor.found, cpu.floor.found);
    if (cpu.floor.found) {
      EXPECT_GT(gpu.floor.plane.n.dot(cpu.floor.plane.n), std::cos(deg_to_rad(0.5f)));
      EXPECT_NEAR(gpu.floor.plane.d, cpu.floor.plane.d, 0.01f);
      EXPECT_NEAR(static_cast<double>(gpu.floor.inliers), static_cast<double>(cpu.floor.inliers),
                  0.03 * cpu.floor.inliers + 5);
    }
  }
}

TEST_F(Gpu, Room1280x720MatchesTheCpu) {
  for (float leaf : {0.05f, 0.02f, 0.1f, 0.037f}) {
    pipeline::CoreConfig cfg;
    cfg.voxel.leaf_m = leaf;
    cfg.voxel.max_voxels = 262144;
    pipeline::CorePipeline cpu(cfg);
    cuda::GpuPipeline gpu(cfg, room().cloud.size());
    ASSERT_TRUE(gpu.ready()) << gpu.error();
    const Status sc = cpu.process(room().cloud.view(), room().to_robot);
    const Status sg = gpu.process(room().cloud.view(), room().to_robot);
    EXPECT_EQ(sg, sc) << "leaf " << leaf;
    expect_same_frame(cpu.frame(), gpu.frame(), leaf, true);
  }
}

TEST_F(Gpu, AwkwardSizesMatchTheCpu) {
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{31}, std::size_t{257}, std::size_t{4097},
                        std::size_t{100003}}) {
    pipeline::CoreConfig cfg;
    pipeline::CorePipeline cpu(cfg);
    cuda::GpuPipeline gpu(cfg, 100003);
    ASSERT_TRUE(gpu.ready()) << gpu.error();
    // The middle rows: floor, boxes and walls, NaN holes included.
    const std::size_t start = 1280 * 300;
    const cloud::CloudView v{room().cloud.x() + start, room().cloud.y() + start, room().cloud.z() + start, n,
                      static_cast<std::uint32_t>(n), 1};
    const Status sc = cpu.process(v, room().to_robot);
    const Status sg = gpu.process(v, room().to_robot);
    EXPECT_EQ(sg, sc) << n;
    expect_same_frame(cpu.frame(), gpu.frame(), cfg.voxel.leaf_m, n > 20000);
  }
}

TEST_F(Gpu, CapacityOverflowDegradesLikeTheCpu) {
  pipeline::CoreConfig cfg;
  cfg.voxel.max_voxels = 5000;
  pipeline::CorePipeline cpu(cfg);
  cuda::GpuPipeline gpu(cfg, room().cloud.size());
  ASSERT_TRUE(gpu.ready()) << gpu.error();
  EXPECT_EQ(cpu.process(room().cloud.view(), room().to_robot), Status::kCapacityExceeded);
  EXPECT_EQ(gpu.process(room().cloud.view(), room().to_robot), Status::kCapacityExceeded);
  EXPECT_TRUE(gpu.frame().degraded);
  EXPECT_EQ(gpu.frame().voxel.voxels, 5000u);
  EXPECT_GT(gpu.frame().voxel.overflow_points, 0u);
  EXPECT_EQ(gpu.frame().filter.points_kept, cpu.frame().filter.points_kept);
}

TEST_F(Gpu, TinyLeafOutOfKeyRangeIsCounted) {
  pipeline::CoreConfig cfg;
  cfg.voxel.leaf_m = 1.0e-4f;  // 20 m / 0.1 mm > 2^20 voxels: far points leave the key
  cfg.voxel.max_voxels = 1 << 22;
  pipeline::CorePipeline cpu(cfg);
  cuda::GpuPipeline gpu(cfg, room().cloud.size());
  ASSERT_TRUE(gpu.ready()) << gpu.error();
  EXPECT_NE(cpu.process(room().cloud.view(), room().to_robot), Status::kInvalidArgument);
  EXPECT_NE(gpu.process(room().cloud.view(), room().to_robot), Status::kInvalidArgument);
  EXPECT_EQ(gpu.frame().voxel.out_of_range_points, cpu.frame().voxel.out_of_range_points);
  EXPECT_EQ(gpu.frame().voxel.voxels, cpu.frame().voxel.voxels);
  EXPECT_EQ(gpu.frame().degraded, cpu.frame().degraded);
}

TEST_F(Gpu, NoAllocationAfterTheFirstFrame) {
  pipeline::CoreConfig cfg;
  cuda::GpuPipeline gpu(cfg, room().cloud.size());
  ASSERT_TRUE(gpu.ready()) << gpu.error();
  ASSERT_NE(gpu.process(room().cloud.view(), room().to_robot), Status::kInvalidArgument);
  hal::alloc_guard::Scope guard;
  int refused = 0;
  for (int i = 0; i < 5; ++i) refused += gpu.process(room().cloud.view(), room().to_robot) == Status::kInvalidArgument;
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(refused, 0);
}

TEST_F(Gpu, PinnedInputGivesTheSameFrame) {
  pipeline::CoreConfig cfg;
  cuda::GpuPipeline gpu(cfg, room().cloud.size());
  ASSERT_TRUE(gpu.ready()) << gpu.error();
  ASSERT_NE(gpu.process(room().cloud.view(), room().to_robot), Status::kInvalidArgument);
  const std::uint32_t voxels = gpu.frame().voxel.voxels;
  const auto pin = gpu.pinned_input();
  ASSERT_GE(pin.capacity, room().cloud.size());
  std::copy_n(room().cloud.x(), room().cloud.size(), pin.x);
  std::copy_n(room().cloud.y(), room().cloud.size(), pin.y);
  std::copy_n(room().cloud.z(), room().cloud.size(), pin.z);
  const cloud::CloudView v{pin.x, pin.y, pin.z, room().cloud.size(), 1280, 720};
  ASSERT_NE(gpu.process(v, room().to_robot), Status::kInvalidArgument);
  EXPECT_EQ(gpu.frame().voxel.voxels, voxels);
}

}  // namespace
}  // namespace stereonav
