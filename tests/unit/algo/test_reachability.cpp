// Reachability (plan/reachability.h) and the planner on it: components of the costmap's runs
// (4-connected, as the planner moves), the closest cells of a component to any point (off the map
// too, ties kept), labels redone after a costmap build; the planner with reachability gives what
// the search alone gives (the same path to a reachable goal; to an unreachable one an end exactly
// as close and a cost no higher) while expanding a fraction of the cells. No allocation.
#include <gtest/gtest.h>

#include <random>

#include "grid_builders.h"
#include "reference_planner.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/algo/plan/reachability.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_floorplan.h"

namespace stereonav::plan {
namespace {

using map::CellState;

InflationConfig open_edges() {
  InflationConfig c;
  c.robot_radius_m = 0.01f;
  c.drift_margin_m = 0.f;
  c.min_passage_width_m = 0.02f;
  c.allow_unknown = true;
  return c;
}

TEST(Reachability, ComponentsFollowTheFourConnectedRunsAndClosestKeepsTies) {
  // 0.1 m cells; lethal radius 0.01 m: only occupied cells (not their neighbours) block.
  map::StateGrid g;
  test::free_grid(20, 10, 0.1f, &g);
  test::fill_rect(&g, 1.0f, 0.0f, 1.1f, 1.0f, CellState::kOccupied);  // column 10 blocked: two halves
  Costmap cm(20, 10);
  ASSERT_EQ(cm.build(g, open_edges()), Status::kOk);
  Reachability r(20, 10);
  EXPECT_FALSE(r.built_for(cm));
  ASSERT_EQ(r.build(cm), Status::kOk);
  EXPECT_TRUE(r.built_for(cm));
  EXPECT_EQ(r.runs(), 20u);  // two runs per row
  const std::int32_t left = r.component(0, 0), right = r.component(19, 9);
  EXPECT_GE(left, 0);
  EXPECT_GE(right, 0);
  EXPECT_NE(left, right);
  EXPECT_EQ(r.component(9, 5), left);
  EXPECT_EQ(r.component(11, 5), right);
  EXPECT_EQ(r.component(10, 5), -1);  // the wall
  EXPECT_EQ(r.component(-1, 5), -1);
  EXPECT_EQ(r.component(20, 5), -1);
  // From the right half's middle, the left component's closest cells: column 9, the goal's row.
  std::int32_t out[16];
  std::int64_t d2 = 0;
  ASSERT_EQ(r.closest(left, 15, 5, out, 16, &d2), 1u);
  EXPECT_EQ(out[0], 5 * 20 + 9);
  EXPECT_EQ(d2, 36);
  // Off the map above the left half: its top row's cell below the goal.
  ASSERT_EQ(r.closest(left, 4, 14, out, 16, &d2), 1u);
  EXPECT_EQ(out[0], 9 * 20 + 4);
  EXPECT_EQ(d2, 25);
  // Row 5 blocked across the left half: the labels are redone for the new build.
  test::fill_rect(&g, 0.0f, 0.5f, 1.0f, 0.6f, CellState::kOccupied);  // row 5 of the left half blocked
  ASSERT_EQ(cm.build(g, open_edges()), Status::kOk);
  EXPECT_FALSE(r.built_for(cm)) << "a new costmap build makes the labels stale";
  ASSERT_EQ(r.build(cm), Status::kOk);
  const std::int32_t below = r.component(3, 4), above = r.component(3, 6);
  EXPECT_NE(below, above);  // row 5 and column 10 cut the left half in two
  ASSERT_EQ(r.closest(r.component(15, 5), 3, 5, out, 16, &d2), 1u);
  EXPECT_EQ(out[0], 5 * 20 + 11);
  // Two cells at equal distance within one component: a U around the goal.
  map::StateGrid u;
  test::free_grid(9, 9, 0.1f, &u);
  test::fill_rect(&u, 0.2f, 0.2f, 0.7f, 0.7f, CellState::kOccupied);  // a 5x5 block, goal in its middle
  Costmap cu(9, 9);
  ASSERT_EQ(cu.build(u, open_edges()), Status::kOk);
  Reachability ru(9, 9);
  ASSERT_EQ(ru.build(cu), Status::kOk);
  ASSERT_EQ(ru.closest(ru.component(0, 0), 4, 4, out, 16, &d2), 4u);  // (1,4), (7,4), (4,1), (4,7)
  EXPECT_EQ(d2, 9);
}

// The planner with reachability against the search alone, on many queries of a building whose
// doors are partly bricked up (so many goals are cut off).
TEST(Reachability, PlannerGivesWhatTheSearchAloneGivesWithFarFewerExpansions) {
  sim::FloorplanConfig fc;
  fc.width = 400;
  fc.height = 300;
  fc.seed = 7;
  map::StateGrid g;
  sim::render_floorplan(fc, &g);
  std::mt19937 rng(3);
  // Brick up doors at random: blocks across the map at the room walls.
  for (int k = 0; k < 12; ++k) {
    const float x = std::uniform_real_distribution<float>(1.f, 19.f)(rng);
    const float y = std::uniform_real_distribution<float>(1.f, 14.f)(rng);
    test::fill_rect(&g, x, y, x + 1.5f, y + 1.5f, CellState::kOccupied);
  }
  Costmap cm(400, 300);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlannerConfig with, without;
  without.reachability = false;
  GlobalPlanner a(400, 300, with), b(400, 300, without);
  int reachable = 0, unreachable = 0, refused = 0;  // of 400 queries
  std::uint64_t expanded_a = 0, expanded_b = 0;
  hal::alloc_guard::Scope guard;
  for (int q = 0; q < 400; ++q) {
    const Point2 s{std::uniform_real_distribution<float>(0.f, 20.f)(rng), std::uniform_real_distribution<float>(0.f, 15.f)(rng)};
    // Some goals off the map.
    const Point2 t{std::uniform_real_distribution<float>(-2.f, 22.f)(rng), std::uniform_real_distribution<float>(-2.f, 17.f)(rng)};
    PlanResult ra, rb;
    const Status sa = a.plan(cm, s, t, &ra), sb = b.plan(cm, s, t, &rb);
    ASSERT_EQ(sa, sb) << q;
    ASSERT_EQ(ra.outcome, rb.outcome) << q;
    if (sa != Status::kOk) {
      ++refused;
      continue;
    }
    EXPECT_TRUE(ra.reachability_used);
    EXPECT_FALSE(rb.reachability_used);
    ASSERT_EQ(ra.reachable, rb.reachable) << q;
    if (ra.reachable) {
      ++reachable;
      // The same search: the same cells, the same path.
      ASSERT_EQ(a.cells().size(), b.cells().size()) << q;
      for (std::size_t k = 0; k < a.cells().size(); ++k) ASSERT_EQ(a.cells()[k], b.cells()[k]) << q;
      EXPECT_EQ(ra.path_length_m, rb.path_length_m) << q;
      EXPECT_EQ(ra.expanded, rb.expanded) << q;
    } else {
      ++unreachable;
      // An end exactly as close to the goal, reached at no higher cost.
      const map::GridGeometry& geo = cm.geometry();
      float gx, gy;
      geo.world_to_grid(t.x_m, t.y_m, &gx, &gy);
      const int gi = static_cast<int>(std::floor(gx)), gj = static_cast<int>(std::floor(gy));
      auto d2 = [&](std::int32_t c) {
        const std::int64_t di = c % geo.width - gi, dj = c / geo.width - gj;
        return di * di + dj * dj;
      };
      EXPECT_EQ(d2(a.cells()[a.cells().size() - 1]), d2(b.cells()[b.cells().size() - 1])) << q;
      EXPECT_LE(ra.cost, rb.cost) << q;
      expanded_a += ra.expanded;
      expanded_b += rb.expanded;
    }
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(reachable, 20) << unreachable << " unreachable, " << refused << " refused";
  EXPECT_GT(unreachable, 20);
  // To an unreachable goal the search alone expands everything reachable; with reachability the
  // search goes straight to the closest cells.
  EXPECT_LT(expanded_a * 3, expanded_b) << expanded_a << " vs " << expanded_b;
  (void)refused;
}

TEST(Reachability, ALabelledMapThatChangedIsLabelledAgain) {
  // A wall with a door: closed, the goal behind it is unreachable; opened, reachable.
  map::StateGrid g;
  test::free_grid(60, 40, 0.1f, &g);
  test::fill_rect(&g, 3.0f, 0.0f, 3.1f, 4.0f, CellState::kOccupied);
  Costmap cm(60, 40);
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  GlobalPlanner p(60, 40);
  PlanResult r;
  ASSERT_EQ(p.plan(cm, {1.0f, 2.0f}, {5.0f, 2.0f}, &r), Status::kOk);
  EXPECT_FALSE(r.reachable);
  test::fill_rect(&g, 3.0f, 1.5f, 3.1f, 2.5f, CellState::kFree);  // a 1 m door
  ASSERT_EQ(cm.build(g, InflationConfig{}), Status::kOk);
  ASSERT_EQ(p.plan(cm, {1.0f, 2.0f}, {5.0f, 2.0f}, &r), Status::kOk);
  EXPECT_TRUE(r.reachable);
}

}  // namespace
}  // namespace stereonav::plan
