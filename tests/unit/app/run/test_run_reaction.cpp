// The reaction-time meter (run/reaction.h, summary.json `reaction`): which shown boxes are
// appearances (in the way, new; a moving box each time it comes into the way), when the map holds
// them (beyond what was in their footprint before), which setpoint ends the measurement, and what
// time is counted (loop time, or a longer cycle's compute; the last cycle's compute to the send).
// No allocation after init.
#include <gtest/gtest.h>

#include "run/reaction.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app {
namespace {

constexpr std::int64_t kMs = 1000000;

struct Fixture {
  Fixture() {
    map::GridGeometry g;
    g.width = 100;
    g.height = 40;
    g.resolution_m = 0.1f;
    g.origin_x_m = 0.f;
    g.origin_y_m = -2.f;
    states.reserve_at_init(g);
    states.fill(map::CellState::kFree);
    meter.init();
    path_pts[0] = {9.f, 0.f};
    path.robot_x_m = 1.f;
    path.robot_y_m = 0.f;
    path.points = path_pts;
    path.count = 1;
    path.corridor_m = 0.4f;
  }
  void occupy(float x, float y) {
    int i = 0, j = 0;
    ASSERT_TRUE(states.geometry().world_to_cell(x, y, &i, &j));
    states.at(i, j) = map::CellState::kOccupied;
  }
  // The box at x in [5, 5.4], across y [y0, y1].
  static ShownObstacle box(std::uint32_t id, float y0, float y1, bool moving = false) {
    return ShownObstacle{id, moving, 5.f, y0, 5.4f, y1};
  }
  std::size_t show(std::uint64_t seq, std::int64_t now, const ShownObstacle& o) {
    return meter.frame(seq, now, &o, 1, path, states);
  }
  map::StateGrid states;
  ReactionMeter meter;
  plan::Point2 path_pts[1];
  PathAhead path;
};

TEST(ReactionGeometry, SegmentToRectangleDistance) {
  const ShownObstacle r{0, false, 2.f, -1.f, 3.f, 1.f};
  EXPECT_FLOAT_EQ(segment_rect_distance(0.f, 0.f, 10.f, 0.f, r), 0.f);   // through it
  EXPECT_FLOAT_EQ(segment_rect_distance(0.f, 2.f, 10.f, 2.f, r), 1.f);   // passing 1 m beside
  EXPECT_FLOAT_EQ(segment_rect_distance(0.f, 0.f, 1.f, 0.f, r), 1.f);    // ending before it
  EXPECT_FLOAT_EQ(segment_rect_distance(2.5f, 0.f, 2.5f, 0.2f, r), 0.f); // inside
  EXPECT_NEAR(segment_rect_distance(4.f, 2.f, 5.f, 3.f, r), std::hypot(1.f, 1.f), 1e-6);  // corner nearest
}

TEST(Reaction, CountsFromCaptureToTheFirstReactingSetpointOnceMapped) {
  Fixture f;
  f.occupy(5.2f, 1.5f);  // a wall cell inside the grown footprint: there before, not the box
  f.meter.cycle_start(1000 * kMs, 0);
  // Captured 30 ms before the cycle that grabs it.
  ASSERT_EQ(f.show(7, 970 * kMs, Fixture::box(3, -1.5f, 1.5f)), 1u);
  EXPECT_EQ(f.meter.newest(0).frame_sequence, 7u);
  f.meter.map_updated(f.states);  // only the wall: not mapped
  double ms = 0.0;
  EXPECT_EQ(f.meter.setpoint(true, 5 * kMs, &ms), nullptr);  // reacting, but the map lacks it
  f.meter.cycle_start(1100 * kMs, 20 * kMs);                  // 100 ms of loop time
  f.occupy(5.1f, 0.f);
  f.meter.map_updated(f.states);
  EXPECT_EQ(f.meter.setpoint(false, 5 * kMs, &ms), nullptr);  // mapped, the setpoint does not react
  f.meter.cycle_start(1200 * kMs, 150 * kMs);                 // the cycle took 150 ms: an overrun
  const ObstacleAppearance* a = f.meter.setpoint(true, 12 * kMs, &ms);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->id, 3u);
  EXPECT_DOUBLE_EQ(ms, 30.0 + 100.0 + 150.0 + 12.0);
  const ReactionReport r = f.meter.report();
  EXPECT_EQ(r.appeared, 1u);
  EXPECT_EQ(r.events, 1u);
  EXPECT_DOUBLE_EQ(r.p50_ms, ms);
  EXPECT_DOUBLE_EQ(r.max_ms, ms);
  EXPECT_DOUBLE_EQ(r.mapped_p50_ms, 130.0);
  EXPECT_EQ(r.cycles_max, 2u);
  EXPECT_EQ(f.meter.pending(), 0u);
}

TEST(Reaction, OnlyNewBoxesInTheWayAppear) {
  Fixture f;
  f.meter.cycle_start(0, 0);
  EXPECT_EQ(f.show(0, 0, Fixture::box(1, 1.f, 1.5f)), 0u);   // beside the path (0.6 m > 0.4 m)
  EXPECT_EQ(f.show(1, 0, Fixture::box(1, 0.3f, 0.8f)), 0u);  // the same box, still, seen before
  Fixture g;
  g.path.count = 0;  // no path: nothing is in the way
  g.meter.cycle_start(0, 0);
  EXPECT_EQ(g.show(0, 0, Fixture::box(2, -0.2f, 0.2f)), 0u);
  EXPECT_EQ(f.meter.report().appeared, 0u);
}

TEST(Reaction, AMovingBoxAppearsEachTimeItComesIntoTheWay) {
  Fixture f;
  f.meter.cycle_start(0, 0);
  EXPECT_EQ(f.show(0, 0, Fixture::box(4, 1.f, 1.5f, true)), 0u);     // beside
  EXPECT_EQ(f.show(1, 0, Fixture::box(4, 0.2f, 0.7f, true)), 1u);    // into the way
  EXPECT_EQ(f.show(2, 0, Fixture::box(4, -0.2f, 0.3f, true)), 0u);   // still in it
  f.occupy(5.2f, 0.45f);  // in its footprint when it came into the way
  f.meter.map_updated(f.states);
  double ms = 0.0;
  ASSERT_NE(f.meter.setpoint(true, 0, &ms), nullptr);
  EXPECT_EQ(f.show(3, 0, Fixture::box(4, -1.5f, -1.f, true)), 0u);   // out of the way
  EXPECT_EQ(f.show(4, 0, Fixture::box(4, -0.7f, -0.2f, true)), 1u);  // back into it
  EXPECT_EQ(f.meter.report().appeared, 2u);
}

TEST(Reaction, GivesUpAfterFiveSecondsAndSaysWhy) {
  Fixture f;
  f.meter.cycle_start(0, 0);
  ASSERT_EQ(f.show(0, 0, Fixture::box(1, -0.2f, 0.2f)), 1u);
  f.path_pts[0] = {1.f, 8.f};  // the path turns away: the second box is not in it
  ASSERT_EQ(f.show(1, 0, Fixture::box(2, -0.2f, 0.2f)), 0u);
  f.path_pts[0] = {9.f, 0.f};
  ShownObstacle far{2, false, 8.f, -0.2f, 8.4f, 0.2f};
  ASSERT_EQ(f.meter.frame(2, 0, &far, 1, f.path, f.states), 0u);  // id 2 was shown before
  ShownObstacle other{5, false, 8.f, -0.2f, 8.4f, 0.2f};
  ASSERT_EQ(f.meter.frame(3, 0, &other, 1, f.path, f.states), 1u);
  f.occupy(8.2f, 0.f);  // the map holds box 5, never box 1
  f.meter.map_updated(f.states);
  for (int k = 1; k <= 51; ++k) f.meter.cycle_start(k * 100 * kMs, 0);
  const ReactionReport r = f.meter.report();
  EXPECT_EQ(r.appeared, 2u);
  EXPECT_EQ(r.events, 0u);
  EXPECT_EQ(r.unmapped, 1u);
  EXPECT_EQ(r.unreacted, 1u);
  EXPECT_EQ(f.meter.pending(), 0u);
}

TEST(Reaction, NothingAllocatesAfterInit) {
  Fixture f;
  hal::alloc_guard::Scope guard;
  for (int k = 0; k < 200; ++k) {
    f.meter.cycle_start(k * 100 * kMs, 3 * kMs);
    const ShownObstacle o = Fixture::box(static_cast<std::uint32_t>(k % 3), -0.2f, 0.2f, true);
    (void)f.meter.frame(static_cast<std::uint64_t>(k), k * 100 * kMs, &o, 1, f.path, f.states);
    if (k == 10) f.occupy(5.2f, 0.f);
    f.meter.map_updated(f.states);
    double ms = 0.0;
    while (f.meter.setpoint(k % 2 == 0, kMs, &ms) != nullptr) {
    }
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(f.meter.report().events, 0u);
}

}  // namespace
}  // namespace stereonav::app
