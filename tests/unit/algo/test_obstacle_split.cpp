// Obstacle split: floor inliers are free space; obstacles lie in the height band above the floor.
#include <gtest/gtest.h>

#include "cloud_builders.h"
#include "stereonav/algo/segment/obstacle_split.h"

namespace stereonav::segment {
namespace {

TEST(ObstacleSplit, SeparatesFloorObstaclesAndIgnoresTheRest) {
  const cloud::PointCloud v = test::cloud_of({{1, 0, 0.0f}, {1, 1, 0.03f}, {2, 0, 0.5f}, {2, 0, 1.19f}, {2, 0, 1.5f}});
  const std::uint8_t mask[] = {1, 0, 0, 0, 0};
  FloorFit floor;
  floor.found = true;
  cloud::PointCloud f(5), o(5);
  SplitStats st;
  ASSERT_EQ(split_obstacles(v.view(), floor, mask, ObstacleConfig{}, f, o, st), Status::kOk);
  EXPECT_EQ(st.floor_points, 1u);
  EXPECT_EQ(st.obstacle_points, 2u);  // 0.5 and 1.19; 0.03 is below 5 cm, 1.5 above the ceiling
  EXPECT_EQ(st.ignored_points, 2u);
}

TEST(ObstacleSplit, HeightIsMeasuredFromTheFittedPlane) {
  // The floor is found 0.3 m below robot z = 0 (e.g. a wrong camera height).
  const cloud::PointCloud v = test::cloud_of({{1, 0, -0.3f}, {1, 0, -0.1f}});
  const std::uint8_t mask[] = {1, 0};
  FloorFit floor;
  floor.found = true;
  floor.plane.d = 0.3f;
  cloud::PointCloud f(2), o(2);
  SplitStats st;
  EXPECT_EQ(split_obstacles(v.view(), floor, mask, ObstacleConfig{}, f, o, st), Status::kOk);
  EXPECT_EQ(st.obstacle_points, 1u);  // 0.2 m above the real floor
}

TEST(ObstacleSplit, WithoutAFloorEverythingInTheBandIsAnObstacle) {
  const cloud::PointCloud v = test::cloud_of({{1, 0, 0.0f}, {1, 0, 0.3f}});
  const std::uint8_t mask[] = {1, 1};  // ignored: no floor was found
  cloud::PointCloud f(2), o(2);
  SplitStats st;
  EXPECT_EQ(split_obstacles(v.view(), FloorFit{}, mask, ObstacleConfig{}, f, o, st), Status::kOk);
  EXPECT_EQ(st.floor_points, 0u);
  EXPECT_EQ(st.obstacle_points, 1u);
}

TEST(ObstacleSplit, UndersizedOutputsAreRefused) {
  const cloud::PointCloud v = test::cloud_of({{1, 0, 0}, {1, 0, 0.3f}});
  const std::uint8_t mask[] = {0, 0};
  cloud::PointCloud f(1), o(1);
  SplitStats st;
  EXPECT_EQ(split_obstacles(v.view(), FloorFit{}, mask, ObstacleConfig{}, f, o, st), Status::kCapacityExceeded);
}

}  // namespace
}  // namespace stereonav::segment
