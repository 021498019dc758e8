// The costmap: lethal where a robot of the configured size (and required passage width) cannot
// stand, decaying cost beyond, unknown and the map edge blocked unless allowed; exact segment checks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "grid_builders.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::plan {
namespace {

using map::CellState;

// A corridor along x whose free width is `free_cells` cells, walls above and below.
void corridor(int free_cells, map::StateGrid* g) {
  test::free_grid(40, free_cells + 2 + 10, 0.1f, g);
  const float top = 0.1f * (5 + 1 + free_cells);
  test::fill_rect(g, 0.0f, 0.0f, 4.0f, 0.1f * 5.5f, CellState::kOccupied);  // rows 0..5
  test::fill_rect(g, 0.0f, top, 4.0f, 10.0f, CellState::kOccupied);
}

TEST(Costmap, SevenCellPassageIsOpenForTheDefaultWidthAndSixIsClosed) {
  // Paper 3.5 / Fig. 5d: the required width 0.7 m is 7 cells of 0.1 m.
  InflationConfig c;  // robot 0.30 + drift 0.05, min width 0.70: lethal radius 0.35 m
  ASSERT_FLOAT_EQ(c.lethal_radius_m(), 0.35f);
  map::StateGrid seven, six;
  corridor(7, &seven);
  corridor(6, &six);
  Costmap cm(64, 64);
  ASSERT_EQ(cm.build(seven, c), Status::kOk);
  int open_cells = 0;
  for (int j = 0; j < seven.height(); ++j) open_cells += cm.traversable(20, j) ? 1 : 0;
  EXPECT_EQ(open_cells, 1);  // exactly the centre line: 0.35 m from both walls
  EXPECT_TRUE(cm.traversable(20, 6 + 3));
  EXPECT_NEAR(cm.clearance_m().at(20, 9), 0.35f, 1e-5f);
  ASSERT_EQ(cm.build(six, c), Status::kOk);
  for (int j = 0; j < six.height(); ++j) EXPECT_FALSE(cm.traversable(20, j)) << j;
}

TEST(Costmap, LethalRadiusIsTheLargerOfRobotPlusDriftAndHalfTheWidth) {
  InflationConfig c;
  c.robot_radius_m = 0.5f;
  c.drift_margin_m = 0.1f;
  c.min_passage_width_m = 0.7f;
  EXPECT_FLOAT_EQ(c.lethal_radius_m(), 0.6f);
  c.min_passage_width_m = 1.6f;
  EXPECT_FLOAT_EQ(c.lethal_radius_m(), 0.8f);
}

TEST(Costmap, CostDecaysWithDistanceAndIsZeroBeyondTheInflation) {
  map::StateGrid g;
  test::free_grid(60, 5, 0.05f, &g);
  for (int j = 0; j < 5; ++j) g.at(0, j) = CellState::kOccupied;
  InflationConfig c;
  c.allow_unknown = true;  // keep the map edge out of it
  Costmap cm(60, 5);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_EQ(cm.costs().at(0, 2), cost::kObstacle);
  int last = 256;
  for (int i = 1; i < 60; ++i) {
    const float d = (i - 0.5f) * 0.05f;  // centre to the blocked square's edge
    const int v = cm.costs().at(i, 2);
    if (d < c.lethal_radius_m()) {
      EXPECT_EQ(v, cost::kLethal) << i;
    } else if (d > c.lethal_radius_m() + c.inflation_m) {
      EXPECT_EQ(v, cost::kFree) << i;
    } else {
      const float expect = 252.0f * std::exp(-c.cost_decay_per_m * (d - c.lethal_radius_m()));
      EXPECT_NEAR(v, expect < 1.0f ? 1.0f : expect, 1.0f) << i;
      EXPECT_LE(v, last);
    }
    last = v;
  }
}

TEST(Costmap, UnknownAndTheMapEdgeBlockUnlessAllowed) {
  map::StateGrid g;
  test::grid_from_art({"..........",
                       "..........",
                       ".....?....",
                       "..........",
                       ".........."},
                      0.1f, &g);
  InflationConfig c;
  c.robot_radius_m = 0.05f;
  c.drift_margin_m = 0.0f;
  c.min_passage_width_m = 0.0f;
  Costmap cm(10, 5);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_EQ(cm.costs().at(5, 2), cost::kUnknown);
  EXPECT_FALSE(cm.traversable(5, 2));
  EXPECT_FLOAT_EQ(cm.clearance_m().at(0, 0), 0.05f);  // half a cell from the edge
  c.allow_unknown = true;
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_TRUE(cm.traversable(5, 2));
  EXPECT_FLOAT_EQ(cm.clearance_m().at(0, 0), cm.clearance_cap_m());  // nothing blocked anywhere
  EXPECT_NEAR(cm.clearance_cap_m(), 0.05f + 0.5f + 0.5f, 1e-5f);
}

TEST(Costmap, SegmentClearanceIsExact) {
  map::StateGrid g;
  test::free_grid(50, 40, 0.05f, &g);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> ci(0, 49), cj(0, 39);
  for (int k = 0; k < 40; ++k) g.at(ci(rng), cj(rng)) = CellState::kOccupied;
  InflationConfig c;
  c.allow_unknown = true;
  Costmap cm(50, 40);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  std::uniform_real_distribution<float> x(0.0f, 2.5f), y(0.0f, 2.0f);
  auto blocked = [&](int i, int j) { return g.at(i, j) == CellState::kOccupied; };
  for (int t = 0; t < 60; ++t) {
    const float x0 = x(rng), y0 = y(rng), x1 = x(rng), y1 = y(rng);
    const double want = test::brute_segment_clearance_m(g.geometry(), x0, y0, x1, y1, blocked, 0.0005);
    const float got = cm.segment_clearance_m(x0, y0, x1, y1, 3.0f);
    EXPECT_NEAR(got, std::min(want, 3.0), 2e-3) << x0 << "," << y0 << " -> " << x1 << "," << y1;
    // A smaller search radius caps the answer but never misses a closer square.
    const float capped = cm.segment_clearance_m(x0, y0, x1, y1, 0.2f);
    EXPECT_NEAR(capped, std::min(want, 0.2), 2e-3);
  }
}

// Nothing blocked within the search radius: the answer is the radius itself, not a value one float
// step below it (the conversion to cells and back rounds), which a caller comparing "< radius"
// would read as blocked (the navigator's blocked-ahead check then replanned on every map change).
TEST(Costmap, SegmentClearanceWithNothingInReachIsTheSearchRadiusExactly) {
  map::StateGrid g;
  test::free_grid(80, 40, 0.1f, &g);
  test::fill_rect(&g, 0.0f, 0.0f, 8.0f, 0.1f, CellState::kOccupied);
  InflationConfig c;
  c.robot_radius_m = 0.2f;
  c.drift_margin_m = 0.05f;
  c.min_passage_width_m = 0.5f;
  Costmap cm(80, 40);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  for (float r : {0.2499f, 0.25f, 0.3499f, 0.35f, 0.4499f, 0.7f, 1.0f}) {
    EXPECT_EQ(cm.segment_clearance_m(1.47f, 2.006f, 1.944f, 2.011f, r), r) << r;
  }
}

// Planning through unknown space, the unseen cells just behind a seen face (an obstacle's end and
// back, most likely) are blocked up to unknown_shadow_m from it; farther unknown cells, and known
// free cells at any distance, stay traversable.
TEST(Costmap, UnknownCellsInTheShadowOfAnObstacleAreBlocked) {
  map::StateGrid g;
  test::free_grid(40, 20, 0.1f, &g);
  test::fill_rect(&g, 2.0f, 0.0f, 4.0f, 2.0f, CellState::kUnknown);  // x 2 .. 4 m unseen
  test::fill_rect(&g, 2.0f, 0.5f, 2.1f, 1.5f, CellState::kOccupied);  // a face seen at x = 2.0 .. 2.1
  InflationConfig c;
  c.robot_radius_m = 0.1f;
  c.drift_margin_m = 0.0f;
  c.min_passage_width_m = 0.0f;
  c.allow_unknown = true;
  Costmap cm(40, 20);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_TRUE(cm.traversable(23, 10));  // unknown right behind the face: off by default
  c.unknown_shadow_m = 0.3f;
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  for (int i : {21, 22, 23}) EXPECT_EQ(cm.blocked()[g.geometry().index(i, 10)], 1) << i;  // centres 0.05 .. 0.25 m behind
  EXPECT_EQ(cm.blocked()[g.geometry().index(24, 10)], 0);  // 0.35 m behind
  EXPECT_EQ(cm.blocked()[g.geometry().index(23, 3)], 1);   // 0.29 m from the face's lower corner
  EXPECT_EQ(cm.blocked()[g.geometry().index(23, 2)], 0);   // 0.35 m from it
  EXPECT_TRUE(cm.traversable(30, 10));  // far unknown: explorable
  EXPECT_EQ(cm.blocked()[g.geometry().index(19, 10)], 0);  // known free in front of the face
  EXPECT_EQ(cm.blocked()[g.geometry().index(20, 10)], 1);  // the face
  // The cells under the robot stay open: a robot standing 0.25 m in front of the face, its own
  // cells unseen, is not walled in; unseen cells beside it are shadowed as any.
  test::fill_rect(&g, 1.5f, 0.5f, 2.0f, 1.5f, CellState::kUnknown);  // unseen cells in front of the face
  const Point2 robot{1.75f, 1.05f};
  ASSERT_EQ(cm.build(g, c, &robot), Status::kOk);
  EXPECT_EQ(cm.blocked()[g.geometry().index(17, 10)], 0);  // 0.05 m from the robot's centre
  EXPECT_EQ(cm.blocked()[g.geometry().index(19, 10)], 1);  // 0.2 m from it: outside its 0.1 m radius
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_EQ(cm.blocked()[g.geometry().index(17, 10)], 1);  // without a robot: 0.25 m from the face
  c.unknown_shadow_m = -1.0f;
  EXPECT_STREQ(validate(c).field, "unknown_shadow_m");
}

// The occupancy grid's stale cells (free once, unknown since an obstacle appeared beside them)
// plan as blocked even where unknown space is explorable, but for those under the robot.
TEST(Costmap, StaleCellsBesideANewObstacleAreBlockedButUnderTheRobot) {
  map::StateGrid g;
  test::free_grid(40, 20, 0.1f, &g);
  test::fill_rect(&g, 2.0f, 0.5f, 2.1f, 1.5f, CellState::kOccupied);  // a face seen at x = 2.0 .. 2.1
  test::fill_rect(&g, 2.1f, 0.5f, 2.5f, 1.5f, CellState::kUnknown);   // the stale cells behind it
  test::fill_rect(&g, 3.0f, 0.5f, 3.5f, 1.5f, CellState::kUnknown);   // never seen: not stale
  std::vector<std::uint8_t> stale(g.size(), 0);
  for (int j = 5; j < 15; ++j) {
    for (int i = 21; i < 25; ++i) stale[g.geometry().index(i, j)] = 1;
  }
  InflationConfig c;
  c.robot_radius_m = 0.1f;
  c.drift_margin_m = 0.0f;
  c.min_passage_width_m = 0.0f;
  c.allow_unknown = true;
  Costmap cm(40, 20);
  ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_TRUE(cm.traversable(23, 10));  // without the stale cells: explorable unknown
  ASSERT_EQ(cm.build(g, c, nullptr, stale.data()), Status::kOk);
  for (int i : {21, 22, 23, 24}) EXPECT_EQ(cm.blocked()[g.geometry().index(i, 10)], 1) << i;
  EXPECT_EQ(cm.costs().at(23, 10), cost::kUnknown);
  EXPECT_TRUE(cm.traversable(32, 10));  // unknown, not stale: explorable
  EXPECT_GT(cm.clearance_m().at(26, 10), 0.1f);
  EXPECT_LT(cm.clearance_m().at(26, 10), 0.2f);  // 0.15 m from the stale cells, not 0.55 from the face
  const Point2 robot{2.35f, 1.05f};  // standing in them
  ASSERT_EQ(cm.build(g, c, &robot, stale.data()), Status::kOk);
  EXPECT_EQ(cm.blocked()[g.geometry().index(23, 10)], 0);
  EXPECT_EQ(cm.blocked()[g.geometry().index(21, 10)], 1);  // 0.2 m from it: outside its 0.1 m radius
}

TEST(Costmap, RefusesBadConfigAndOversizedMaps) {
  map::StateGrid g;
  test::free_grid(20, 20, 0.1f, &g);
  Costmap cm(10, 10);
  InflationConfig c;
  EXPECT_EQ(cm.build(g, c), Status::kInvalidArgument);
  EXPECT_EQ(cm.geometry().cell_count(), 0u);
  Costmap big(20, 20);
  c.robot_radius_m = -1.0f;
  EXPECT_STREQ(validate(c).field, "robot_radius_m");
  EXPECT_EQ(big.build(g, c), Status::kInvalidArgument);
  c = InflationConfig{};
  c.cost_decay_per_m = NAN;
  EXPECT_STREQ(validate(c).field, "cost_decay_per_m");
}

TEST(Costmap, BuildAllocatesNothing) {
  map::StateGrid g;
  test::free_grid(300, 200, 0.05f, &g);
  test::fill_rect(&g, 3.0f, 2.0f, 4.0f, 8.0f, CellState::kOccupied);
  Costmap cm(300, 200);
  InflationConfig c;
  hal::alloc_guard::Scope s;
  for (int k = 0; k < 3; ++k) ASSERT_EQ(cm.build(g, c), Status::kOk);
  EXPECT_LT(cm.segment_clearance_m(0.5f, 0.5f, 14.0f, 9.0f, 1.0f), 1.0f);
  EXPECT_EQ(s.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::plan
