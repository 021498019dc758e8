// A map recorded in one run is the global map of the next: the occupancy grid built from obstacle
// and floor points is saved as a ROS map, loaded as the next run's prior, and planned on.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <string>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/map/occupancy_grid.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/io/ros_map.h"

namespace stereonav {
namespace {

map::OccupancyConfig room_config() {
  map::OccupancyConfig c;
  c.resolution_m = 0.05f;
  c.width_m = 10.0f;
  c.height_m = 8.0f;
  c.origin_x_m = -5.0f;
  c.origin_y_m = -4.0f;
  return c;
}

// What the robot at (-3, 0) facing +x sees: a wall 3 m ahead (robot x = 3) across y in [-4, 4)
// with a gap |y| < gap/2, and the floor in front of it. The wall spans the whole map.
void observe_wall(float gap_m, cloud::PointCloud* obstacles, cloud::PointCloud* floor) {
  obstacles->resize(0);
  floor->resize(0);
  for (float y = -4.0f; y < 4.0f; y += 0.02f) {
    if (std::fabs(y) < 0.5f * gap_m) continue;
    for (float z = 0.1f; z < 1.0f; z += 0.3f) (void)obstacles->push_back(3.0f, y, z);
  }
  for (float x = 0.3f; x < 2.9f; x += 0.05f) {
    for (float y = -2.5f; y <= 2.5f; y += 0.05f) (void)floor->push_back(x, y, 0.0f);
  }
}

class RecordedMap : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) / ("stereonav_recorded_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(RecordedMap, SavedGridIsTheNextRunsPriorAndGlobalMap) {
  cloud::PointCloud obstacles(4096), floor(8192);
  observe_wall(1.2f, &obstacles, &floor);
  map::OccupancyGrid run1(room_config());
  for (int k = 0; k < 3; ++k) {
    ASSERT_EQ(run1.integrate(obstacles.view(), floor.view(), {-3.0f, 0.0f, 0.0f}, 0.1f, 0.0f, 0.1f), Status::kOk);
  }
  map::StateGrid recorded(run1.geometry());
  ASSERT_EQ(run1.to_states(&recorded), Status::kOk);
  const std::string yaml = (dir_ / "run1.yaml").string();
  io::save_ros_map(yaml, recorded);

  // Run 2 starts from the file.
  map::StateGrid loaded;
  io::load_ros_map(yaml, &loaded);
  map::OccupancyGrid run2(room_config());
  ASSERT_EQ(run2.load_prior(loaded), Status::kOk);
  map::StateGrid prior(run2.geometry());
  ASSERT_EQ(run2.to_states(&prior), Status::kOk);
  ASSERT_EQ(prior.size(), recorded.size());
  std::size_t occupied = 0, free = 0;
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    ASSERT_EQ(prior[k], recorded[k]) << "cell " << k;
    occupied += recorded[k] == map::CellState::kOccupied;
    free += recorded[k] == map::CellState::kFree;
  }
  EXPECT_GE(occupied, 130u);  // (8 m - 1.2 m) / 0.05 m
  EXPECT_GT(free, 4000u);

  // The recorded map plans the way through the 1.2 m gap (unknown beyond the wall is allowed:
  // the robot has not seen it yet).
  plan::InflationConfig inflation;
  inflation.allow_unknown = true;
  plan::Costmap cm(prior.width(), prior.height());
  ASSERT_EQ(cm.build(prior, inflation), Status::kOk);
  plan::GlobalPlanner planner(prior.width(), prior.height());
  plan::PlanResult r;
  ASSERT_EQ(planner.plan(cm, {-3.0f, 0.0f}, {2.0f, 0.0f}, &r), Status::kOk);
  EXPECT_TRUE(r.reachable);
  for (const plan::Point2& p : planner.path()) EXPECT_LT(std::fabs(p.y_m), 0.6f);  // through the gap

  // Run 2 then sees the gap closed: the plan on its map ends before the wall.
  observe_wall(0.0f, &obstacles, &floor);
  ASSERT_EQ(run2.integrate(obstacles.view(), floor.view(), {-3.0f, 0.0f, 0.0f}, 0.1f, 0.0f, 0.1f), Status::kOk);
  map::StateGrid now(run2.geometry());
  ASSERT_EQ(run2.to_states(&now), Status::kOk);
  ASSERT_EQ(cm.build(now, inflation), Status::kOk);
  ASSERT_EQ(planner.plan(cm, {-3.0f, 0.0f}, {2.0f, 0.0f}, &r), Status::kOk);
  EXPECT_FALSE(r.reachable);
  EXPECT_LT(r.end.x_m, 0.0f);
}

}  // namespace
}  // namespace stereonav
