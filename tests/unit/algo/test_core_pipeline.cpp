// The whole core pipeline on a synthetic stereo room: correct floor, obstacles found, and zero
// heap allocations over 1000 steady-state frames.
#include <gtest/gtest.h>

#include <cmath>

#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav::pipeline {
namespace {

sim::SyntheticCloudConfig small_room(std::uint32_t w, std::uint32_t h) {
  sim::SyntheticCloudConfig cfg;
  cfg.camera.width = w;
  cfg.camera.height = h;
  cfg.camera.fx = cfg.camera.fy = 700.0f * static_cast<float>(w) / 1280.0f;
  cfg.camera.cx = (static_cast<float>(w) - 1.0f) / 2.0f;
  cfg.camera.cy = (static_cast<float>(h) - 1.0f) / 2.0f;
  return cfg;
}

TEST(CorePipeline, FindsTheFloorOfASyntheticRoomAndItsObstacles) {
  const sim::SyntheticCloudConfig cfg = small_room(640, 360);
  cloud::PointCloud cloud(640 * 360);
  sim::render_room_cloud(cfg, cloud);
  CoreConfig cc;
  ASSERT_FALSE(validate(cc));
  CorePipeline p(cc);
  const Status st = p.process(cloud.view(), cloud::optical_to_robot(cfg.extrinsics));
  ASSERT_EQ(st, Status::kOk);
  const CoreFrame& f = p.frame();
  ASSERT_TRUE(f.floor.found);
  // Robot frame with the true extrinsics: the floor is z = 0.
  EXPECT_GT(f.floor.plane.n.z(), std::cos(deg_to_rad(0.5f)));
  EXPECT_NEAR(f.floor.plane.d, 0.0f, 0.01f);
  EXPECT_GT(f.split.obstacle_points, 100u);
  EXPECT_GT(f.split.floor_points, 100u);
  EXPECT_FALSE(f.degraded);
  for (std::size_t i = 0; i < f.obstacle_points.size(); ++i) {
    EXPECT_GE(f.obstacle_points.z()[i], 0.04f);
    EXPECT_LE(f.obstacle_points.z()[i], 1.21f);
  }
}

TEST(CorePipeline, FusedAndUnfusedModesAgree) {
  const sim::SyntheticCloudConfig cfg = small_room(320, 180);
  cloud::PointCloud cloud(320 * 180);
  sim::render_room_cloud(cfg, cloud);
  CoreConfig fused, unfused;
  unfused.fuse_filter_voxel = false;
  unfused.max_input_points = cloud.size();
  CorePipeline a(fused), b(unfused);
  const cloud::RigidTransform T = cloud::optical_to_robot(cfg.extrinsics);
  ASSERT_EQ(a.process(cloud.view(), T), b.process(cloud.view(), T));
  EXPECT_EQ(a.frame().voxel.voxels, b.frame().voxel.voxels);
  EXPECT_EQ(a.frame().floor.inliers, b.frame().floor.inliers);
  EXPECT_EQ(a.frame().split.obstacle_points, b.frame().split.obstacle_points);
}

TEST(CorePipeline, OneThousandSteadyStateFramesAllocateNothing) {
  ASSERT_TRUE(hal::alloc_guard::active());
  const sim::SyntheticCloudConfig cfg = small_room(320, 180);
  cloud::PointCloud frames[2] = {cloud::PointCloud(320 * 180), cloud::PointCloud(320 * 180)};
  sim::render_room_cloud(cfg, frames[0]);
  sim::SyntheticCloudConfig other = cfg;
  other.seed = 2;
  other.extrinsics.pitch_rad += deg_to_rad(2.0f);
  sim::render_room_cloud(other, frames[1]);
  CorePipeline p(CoreConfig{});
  const cloud::RigidTransform T = cloud::optical_to_robot(cfg.extrinsics);
  ASSERT_NE(p.process(frames[0].view(), T), Status::kInvalidArgument);  // the first frame may warm up
  hal::alloc_guard::Scope guard;
  std::uint32_t floors = 0, refused = 0;
  for (int i = 0; i < 1000; ++i) {
    refused += p.process(frames[i % 2].view(), T) == Status::kInvalidArgument ? 1u : 0u;
    floors += p.frame().floor.found ? 1u : 0u;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(refused, 0u);
  EXPECT_EQ(floors, 1000u);
}

TEST(CorePipeline, InvalidConfigNamesTheSectionAndField) {
  CoreConfig c;
  c.voxel.leaf_m = -1.0f;
  EXPECT_STREQ(validate(c).section, "voxel");
  EXPECT_STREQ(validate(c).field, "leaf_m");
  c = CoreConfig{};
  c.obstacle.min_obstacle_height_m = 2.0f;  // above the 1.2 m ceiling
  EXPECT_STREQ(validate(c).section, "obstacle");
  EXPECT_STREQ(validate(c).field, "ceiling_m");
}

TEST(CorePipeline, OversizedFrameLeavesNoStaleResult) {
  const sim::SyntheticCloudConfig cfg = small_room(160, 90);
  cloud::PointCloud cloud(160 * 90);
  sim::render_room_cloud(cfg, cloud);
  CorePipeline p(CoreConfig{});
  const cloud::RigidTransform T = cloud::optical_to_robot(cfg.extrinsics);
  ASSERT_EQ(p.process(cloud.view(), T), Status::kOk);
  ASSERT_TRUE(p.frame().floor.found);
  cloud::CloudView huge = cloud.view();
  huge.size = filter::VoxelGrid::kMaxFramePoints + 1;  // refused before anything is read
  huge.height = 1;
  EXPECT_EQ(p.process(huge, T), Status::kInvalidArgument);
  EXPECT_FALSE(p.frame().floor.found);
  EXPECT_EQ(p.frame().voxels.size(), 0u);
  EXPECT_EQ(p.frame().obstacle_points.size(), 0u);
}

}  // namespace
}  // namespace stereonav::pipeline
