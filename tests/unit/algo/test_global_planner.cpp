// The global planner: optimal on the 8-connected grid, collision-free straight segments, the
// closest reachable point when the goal cannot be reached, escape from the inflation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "grid_builders.h"
#include "reference_planner.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_floorplan.h"

namespace stereonav::plan {
namespace {

using map::CellState;

InflationConfig small_robot() {
  InflationConfig c;
  c.robot_radius_m = 0.2f;
  c.drift_margin_m = 0.0f;
  c.min_passage_width_m = 0.4f;
  return c;
}

// Every segment keeps at least the lethal radius from every blocked square (brute force).
void expect_collision_free(const Costmap& cm, const map::StateGrid& g, const FixedVector<Point2>& path,
                           std::size_t first = 0) {
  auto blocked = [&](int i, int j) {
    return g.at(i, j) == CellState::kOccupied ||
           (!cm.config().allow_unknown && g.at(i, j) == CellState::kUnknown);
  };
  for (std::size_t k = first + 1; k < path.size(); ++k) {
    const double c = test::brute_segment_clearance_m(g.geometry(), path[k - 1].x_m, path[k - 1].y_m, path[k].x_m,
                                                     path[k].y_m, blocked, 0.005);
    EXPECT_GE(c, cm.lethal_radius_m() - 2e-3) << "segment " << k;
  }
}

TEST(GlobalPlanner, StraightLineOnAnOpenMap) {
  map::StateGrid g;
  test::free_grid(100, 60, 0.05f, &g);
  InflationConfig c = small_robot();
  c.allow_unknown = true;  // no map-edge inflation
  Costmap cm(100, 60);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  GlobalPlanner p(100, 60);
  PlanResult r;
  ASSERT_EQ(p.plan(cm, {0.6f, 0.7f}, {4.3f, 2.2f}, &r), Status::kOk);
  EXPECT_TRUE(r.reachable);
  EXPECT_EQ(r.outcome, PlanOutcome::kReachedGoal);
  ASSERT_EQ(p.path().size(), 2u);  // one straight segment
  EXPECT_NEAR(r.path_length_m, std::hypot(3.7, 1.5), 1e-4);
  EXPECT_FLOAT_EQ(p.path()[1].x_m, 4.3f);
  EXPECT_FLOAT_EQ(p.path()[1].y_m, 2.2f);
}

TEST(GlobalPlanner, CellPathIsTheEightConnectedOptimumWithoutCostWeight) {
  // A maze-like map: the A* cell path must equal an independent Dijkstra's distance.
  map::StateGrid g;
  test::free_grid(120, 90, 0.05f, &g);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(0.0f, 6.0f), y(0.0f, 4.5f), len(0.3f, 2.0f);
  for (int k = 0; k < 25; ++k) {
    const float x0 = x(rng), y0 = y(rng);
    if (k % 2) test::fill_rect(&g, x0, y0, x0 + len(rng), y0 + 0.1f, CellState::kOccupied);
    else test::fill_rect(&g, x0, y0, x0 + 0.1f, y0 + len(rng), CellState::kOccupied);
  }
  Costmap cm(120, 90);
  ASSERT_EQ(cm.build(g, small_robot()), Status::kOk);
  GlobalPlannerConfig pc;
  pc.cost_weight = 0.0f;
  GlobalPlanner p(120, 90, pc);
  std::uniform_int_distribution<int> ci(0, 119), cj(0, 89);
  int checked = 0;
  for (int t = 0; t < 200 && checked < 20; ++t) {
    const int si = ci(rng), sj = cj(rng), gi = ci(rng), gj = cj(rng);
    if (!cm.traversable(si, sj) || !cm.traversable(gi, gj)) continue;
    const auto ref = test::reference_dijkstra(cm, si, sj);
    const double opt = ref.dist_m[g.geometry().index(gi, gj)];
    if (!std::isfinite(opt)) continue;
    Point2 s, e;
    g.geometry().cell_center(si, sj, &s.x_m, &s.y_m);
    g.geometry().cell_center(gi, gj, &e.x_m, &e.y_m);
    PlanResult r;
    ASSERT_EQ(p.plan(cm, s, e, &r), Status::kOk);
    ASSERT_TRUE(r.reachable);
    EXPECT_NEAR(r.cell_path_length_m, opt, 1e-3 * (1 + opt));
    EXPECT_LE(r.path_length_m, r.cell_path_length_m + 1e-3);  // shortcuts only shorten
    expect_collision_free(cm, g, p.path());
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(GlobalPlanner, DefaultCostWeightStaysWithinFivePercentOfTheOptimum) {
  map::StateGrid g;
  test::free_grid(160, 100, 0.05f, &g);
  test::fill_rect(&g, 2.0f, 0.0f, 2.2f, 3.5f, CellState::kOccupied);
  test::fill_rect(&g, 4.5f, 1.5f, 4.7f, 5.0f, CellState::kOccupied);
  Costmap cm(160, 100);
  ASSERT_EQ(cm.build(g, small_robot()), Status::kOk);
  GlobalPlanner p(160, 100);
  PlanResult r;
  ASSERT_EQ(p.plan(cm, {0.5f, 0.5f}, {7.5f, 4.5f}, &r), Status::kOk);
  ASSERT_TRUE(r.reachable);
  int si, sj, gi, gj;
  ASSERT_TRUE(g.geometry().world_to_cell(0.5f, 0.5f, &si, &sj));
  ASSERT_TRUE(g.geometry().world_to_cell(7.5f, 4.5f, &gi, &gj));
  const double opt = test::reference_dijkstra(cm, si, sj).dist_m[g.geometry().index(gi, gj)];
  EXPECT_LE(r.path_length_m, 1.05 * opt);
  EXPECT_GE(r.min_clearance_m, cm.lethal_radius_m() - 1e-3);
  expect_collision_free(cm, g, p.path());
}

TEST(GlobalPlanner, GapNarrowerThanTheRequiredWidthGivesTheClosestReachablePoint) {
  // Fig. 5d: a wall across the map with a 0.6 m gap; the robot needs 0.7 m.
  map::StateGrid g;
  test::free_grid(80, 60, 0.1f, &g);
  test::fill_rect(&g, 4.0f, 0.0f, 4.1f, 2.7f, CellState::kOccupied);
  test::fill_rect(&g, 4.0f, 3.3f, 4.1f, 6.0f, CellState::kOccupied);  // free rows 2.7..3.3: 6 cells
  Costmap cm(80, 60);
  InflationConfig c;  // min width 0.7 m
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  GlobalPlanner p(80, 60);
  PlanResult r;
  ASSERT_EQ(p.plan(cm, {1.0f, 3.0f}, {7.0f, 3.0f}, &r), Status::kOk);
  EXPECT_FALSE(r.reachable);
  EXPECT_EQ(r.outcome, PlanOutcome::kClosestReachable);
  ASSERT_TRUE(r.has_path);
  // The end is the reachable cell nearest the goal (by an independent flood of reachability).
  int si, sj;
  ASSERT_TRUE(g.geometry().world_to_cell(1.0f, 3.0f, &si, &sj));
  const auto ref = test::reference_dijkstra(cm, si, sj);
  double best = 1e9;
  for (int j = 0; j < 60; ++j) {
    for (int i = 0; i < 80; ++i) {
      if (!std::isfinite(ref.dist_m[g.geometry().index(i, j)])) continue;
      float x, y;
      g.geometry().cell_center(i, j, &x, &y);
      best = std::min(best, std::hypot(x - 7.0, y - 3.0));
    }
  }
  EXPECT_NEAR(std::hypot(r.end.x_m - 7.0f, r.end.y_m - 3.0f), best, 1e-4);
  EXPECT_LT(r.end.x_m, 4.0f);
  // The same gap at 0.7 m is passable.
  test::fill_rect(&g, 4.0f, 2.6f, 4.1f, 2.7f, CellState::kFree);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  ASSERT_EQ(p.plan(cm, {1.0f, 3.0f}, {7.0f, 3.0f}, &r), Status::kOk);
  EXPECT_TRUE(r.reachable);
  expect_collision_free(cm, g, p.path());
}

TEST(GlobalPlanner, GoalInsideAnObstacleEndsBesideIt) {
  map::StateGrid g;
  test::free_grid(60, 60, 0.1f, &g);
  test::fill_rect(&g, 3.0f, 3.0f, 4.0f, 4.0f, CellState::kOccupied);
  Costmap cm(60, 60);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlanner p(60, 60);
  PlanResult r;
  ASSERT_EQ(p.plan(cm, {1.0f, 1.0f}, {3.5f, 3.5f}, &r), Status::kOk);
  EXPECT_FALSE(r.reachable);
  // The closest a robot centre can come to the block's centre is its half-size plus the lethal radius.
  const float d = std::hypot(r.end.x_m - 3.5f, r.end.y_m - 3.5f);
  EXPECT_GE(d, 0.5f + 0.35f - 1e-3f);
  EXPECT_LE(d, 0.5f + 0.35f + 0.15f);
  ASSERT_EQ(p.plan(cm, {1.0f, 1.0f}, {30.0f, 3.0f}, &r), Status::kOk);
  EXPECT_EQ(r.outcome, PlanOutcome::kGoalOutsideMap);
  EXPECT_FALSE(r.reachable);
}

TEST(GlobalPlanner, StartInTheInflationEscapesToTheNearestFreeCellFirst) {
  map::StateGrid g;
  test::free_grid(60, 40, 0.1f, &g);
  test::fill_rect(&g, 0.0f, 2.0f, 6.0f, 2.1f, CellState::kOccupied);  // a wall along y = 2.0..2.1
  Costmap cm(60, 40);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlanner p(60, 40);
  PlanResult r;
  ASSERT_EQ(p.plan(cm, {3.0f, 1.85f}, {5.0f, 0.6f}, &r), Status::kOk);  // 0.1 m from the wall
  EXPECT_TRUE(r.escaped_start);
  EXPECT_TRUE(r.reachable);
  ASSERT_GE(p.path().size(), 3u);
  EXPECT_FLOAT_EQ(p.path()[0].x_m, 3.0f);
  int i, j;
  ASSERT_TRUE(g.geometry().world_to_cell(p.path()[1].x_m, p.path()[1].y_m, &i, &j));
  EXPECT_TRUE(cm.traversable(i, j));
  EXPECT_NEAR(p.path()[1].y_m, 2.0f - 0.35f - 0.05f, 0.051f);  // the first cell row outside the lethal band
  expect_collision_free(cm, g, p.path(), 1);
}

TEST(GlobalPlanner, RefusesStartsItCannotUse) {
  map::StateGrid g;
  test::free_grid(60, 40, 0.1f, &g);
  test::fill_rect(&g, 0.0f, 2.0f, 6.0f, 2.1f, CellState::kOccupied);
  Costmap cm(60, 40);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlannerConfig pc;
  pc.max_escape_m = 0.1f;
  GlobalPlanner p(60, 40, pc);
  PlanResult r;
  EXPECT_EQ(p.plan(cm, {3.0f, 2.05f}, {5.0f, 0.6f}, &r), Status::kInvalidArgument);
  EXPECT_EQ(r.outcome, PlanOutcome::kStartInObstacle);
  EXPECT_EQ(p.plan(cm, {-1.0f, 1.0f}, {5.0f, 0.6f}, &r), Status::kInvalidArgument);
  EXPECT_EQ(r.outcome, PlanOutcome::kStartOutsideMap);
  EXPECT_EQ(p.plan(cm, {3.0f, 1.85f}, {5.0f, 0.6f}, &r), Status::kInvalidArgument);
  EXPECT_EQ(r.outcome, PlanOutcome::kStartTrapped);
  EXPECT_EQ(p.plan(cm, {NAN, 1.0f}, {5.0f, 0.6f}, &r), Status::kInvalidArgument);
  EXPECT_EQ(r.outcome, PlanOutcome::kInvalid);
  EXPECT_FALSE(r.has_path);
}

TEST(GlobalPlanner, RepeatedPlansAllocateNothing) {
  map::StateGrid g;
  test::free_grid(200, 200, 0.05f, &g);
  test::fill_rect(&g, 3.0f, 0.0f, 3.2f, 7.0f, CellState::kOccupied);
  Costmap cm(200, 200);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlanner p(200, 200);
  PlanResult r;
  hal::alloc_guard::Scope s;
  for (int k = 0; k < 10; ++k) {
    ASSERT_EQ(p.plan(cm, {1.0f, 1.0f + 0.1f * k}, {8.0f, 2.0f}, &r), Status::kOk);
    ASSERT_TRUE(r.reachable);
  }
  EXPECT_EQ(s.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::plan

namespace stereonav::plan {
namespace {

TEST(GlobalPlannerLargeMaps, PlansAcrossA2000By2000FloorPlan) {
  sim::FloorplanConfig c;
  c.width = 2000;
  c.height = 2000;
  map::StateGrid g;
  sim::render_floorplan(c, &g);
  Costmap cm(2000, 2000);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlanner p(2000, 2000);
  PlanResult r;
  const float b = c.unknown_border * c.resolution_m;
  ASSERT_EQ(p.plan(cm, {b + 1.0f, b + 1.0f}, {100.0f - b - 1.0f, 100.0f - b - 1.0f}, &r), Status::kOk);
  EXPECT_TRUE(r.reachable);
  EXPECT_GT(r.path_length_m, std::hypot(96.0f, 96.0f));
  EXPECT_GE(r.min_clearance_m, cm.lethal_radius_m() - 1e-3f);
}

}  // namespace
}  // namespace stereonav::plan
