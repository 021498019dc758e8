// Waypoints: resampled with every vertex kept, advanced when reached, stray and blockage detected.
#include <gtest/gtest.h>

#include <cmath>

#include "grid_builders.h"
#include "stereonav/algo/plan/waypoints.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::plan {
namespace {

FixedVector<Point2> polyline(std::initializer_list<Point2> pts) {
  FixedVector<Point2> v(pts.size());
  for (const Point2& p : pts) (void)v.push_back(p);
  return v;
}

TEST(Waypoints, ResampledAtMostSpacingApartKeepingEveryVertex) {
  WaypointConfig c;
  c.spacing_m = 0.5f;
  WaypointTracker t(c, 64);
  ASSERT_EQ(t.set_path(polyline({{0, 0}, {2.2f, 0}, {2.2f, 1.0f}}), true), Status::kOk);
  // 2.2 m -> 5 pieces, 1.0 m -> 2 pieces; the start itself is not a waypoint.
  ASSERT_EQ(t.size(), 7u);
  EXPECT_FLOAT_EQ(t[4].x_m, 2.2f);
  EXPECT_FLOAT_EQ(t[4].y_m, 0.0f);  // the corner
  EXPECT_FLOAT_EQ(t[6].y_m, 1.0f);
  for (std::size_t k = 1; k < t.size(); ++k) {
    EXPECT_LE(std::hypot(t[k].x_m - t[k - 1].x_m, t[k].y_m - t[k - 1].y_m), 0.5f + 1e-5f);
  }
}

TEST(Waypoints, AdvanceWhenReachedAndReportTheGoal) {
  WaypointConfig c;
  c.window = 3;
  WaypointTracker t(c, 64);
  ASSERT_EQ(t.set_path(polyline({{0, 0}, {2.0f, 0}}), true), Status::kOk);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.window_size(), 3u);
  EXPECT_EQ(t.update({0.1f, 0.0f, 0.0f}), WaypointEvent::kNone);
  EXPECT_EQ(t.update({0.4f, 0.05f, 0.0f}), WaypointEvent::kAdvanced);  // within r = 0.25 of (0.5, 0)
  EXPECT_EQ(t.next_index(), 1u);
  EXPECT_FLOAT_EQ(t.window()[0].x_m, 1.0f);
  EXPECT_EQ(t.update({1.45f, 0.0f, 0.0f}), WaypointEvent::kAdvanced);  // skips the passed (1.0, 0)
  EXPECT_EQ(t.next_index(), 3u);
  EXPECT_EQ(t.window_size(), 1u);
  EXPECT_EQ(t.update({1.9f, 0.0f, 0.0f}), WaypointEvent::kGoalReached);
  EXPECT_TRUE(t.done());
}

TEST(Waypoints, PathEndingShortOfTheGoalDoesNotReportTheGoal) {
  WaypointTracker t(WaypointConfig{}, 16);
  ASSERT_EQ(t.set_path(polyline({{0, 0}, {0.4f, 0}}), false), Status::kOk);
  EXPECT_EQ(t.update({0.4f, 0.0f, 0.0f}), WaypointEvent::kAdvanced);
  EXPECT_FALSE(t.reaches_goal());
}

TEST(Waypoints, StrayingFromTheLegIsReported) {
  WaypointTracker t(WaypointConfig{}, 64);  // stray 0.6 m
  ASSERT_EQ(t.set_path(polyline({{0, 0}, {4.0f, 0}}), true), Status::kOk);
  // 0.55 m to the side: the waypoints it passed sideways count as passed, no stray.
  EXPECT_EQ(t.update({1.2f, 0.55f, 0.0f}), WaypointEvent::kAdvanced);
  EXPECT_EQ(t.next_index(), 2u);
  EXPECT_NEAR(t.distance_to_leg(1.2f, 0.55f), 0.55f, 1e-5f);
  EXPECT_EQ(t.update({1.2f, 0.65f, 0.0f}), WaypointEvent::kStrayed);
  EXPECT_EQ(t.next_index(), 2u);
}

TEST(Waypoints, ANewObstacleOnALegAheadIsReported) {
  map::StateGrid g;
  test::free_grid(60, 30, 0.1f, &g);
  InflationConfig ic;
  Costmap cm(60, 30);
  ASSERT_EQ(cm.build(g, ic), Status::kOk);
  WaypointTracker t(WaypointConfig{}, 64);
  ASSERT_EQ(t.set_path(polyline({{0.5f, 1.5f}, {5.5f, 1.5f}}), true), Status::kOk);
  EXPECT_FALSE(t.blocked_ahead(cm));
  test::fill_rect(&g, 3.0f, 1.2f, 3.2f, 1.3f, map::CellState::kOccupied);  // 0.2 m beside the path
  ASSERT_EQ(cm.build(g, ic), Status::kOk);
  EXPECT_TRUE(t.blocked_ahead(cm));
  // Once the robot has passed it, it no longer matters.
  t.update({4.0f, 1.5f, 0.0f});
  ASSERT_GE(t.next_index(), 7u);
  EXPECT_FALSE(t.blocked_ahead(cm));
}

// Within the tolerance of the stop point every waypoint counts as passed, but the local planner
// still drives to it: an obstacle that appears beside it must be reported (found by `stereonav
// soak`: the robot drove into a box that appeared next to its goal).
TEST(Waypoints, ANewObstacleBesideTheStopPointIsReportedOnceAllWaypointsArePassed) {
  map::StateGrid g;
  test::free_grid(60, 30, 0.1f, &g);
  InflationConfig ic;
  Costmap cm(60, 30);
  ASSERT_EQ(cm.build(g, ic), Status::kOk);
  WaypointTracker t(WaypointConfig{}, 64);
  ASSERT_EQ(t.set_path(polyline({{0.5f, 1.5f}, {5.0f, 1.5f}}), true), Status::kOk);
  t.update({4.9f, 1.5f, 0.0f});
  ASSERT_TRUE(t.done());
  EXPECT_FALSE(t.blocked_ahead(cm));
  test::fill_rect(&g, 5.2f, 1.0f, 5.4f, 2.0f, map::CellState::kOccupied);  // 0.2 m beyond the stop point
  ASSERT_EQ(cm.build(g, ic), Status::kOk);
  EXPECT_TRUE(t.blocked_ahead(cm));
}

TEST(Waypoints, OverflowEmptiesTheTrackerAndBadConfigIsNamed) {
  WaypointTracker t(WaypointConfig{}, 4);
  EXPECT_EQ(t.set_path(polyline({{0, 0}, {10.0f, 0}}), true), Status::kCapacityExceeded);
  EXPECT_EQ(t.size(), 0u);
  EXPECT_EQ(t.update({0, 0, 0}), WaypointEvent::kNoPath);
  WaypointConfig c;
  c.stray_m = 0.1f;  // not beyond the tolerance
  EXPECT_STREQ(validate(c).field, "stray_m");
  c = WaypointConfig{};
  c.window = 1;
  EXPECT_STREQ(validate(c).field, "window");
}

TEST(Waypoints, TrackingAllocatesNothing) {
  WaypointTracker t(WaypointConfig{}, 256);
  auto line = polyline({{0, 0}, {10.0f, 0}, {10.0f, 5.0f}});
  hal::alloc_guard::Scope s;
  for (int k = 0; k < 100; ++k) {
    if (k % 25 == 0) {
      ASSERT_EQ(t.set_path(line, true), Status::kOk);
    }
    t.update({0.1f * k, 0.0f, 0.0f});
  }
  EXPECT_EQ(s.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::plan
