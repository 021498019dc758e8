// The navigation loop closed around a simulated diff-drive robot: it reaches the goal, replans
// when an obstacle appears on its path, regenerates waypoints when pushed off the path, stops at
// the closest reachable point, and allocates nothing per cycle.
#include <gtest/gtest.h>

#include <cmath>

#include "grid_builders.h"
#include "stereonav/algo/plan/navigator.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::plan {
namespace {

using map::CellState;

NavigatorConfig config() {
  NavigatorConfig c;
  c.inflation.robot_radius_m = 0.2f;
  c.inflation.drift_margin_m = 0.05f;
  c.inflation.min_passage_width_m = 0.5f;
  c.teb.robot_radius_m = 0.2f;
  return c;
}

// Exact clearance (m) of the robot centre from the occupied squares of g.
double clearance(const map::StateGrid& g, double x, double y) {
  double best = 1e9;
  for (int j = 0; j < g.height(); ++j) {
    for (int i = 0; i < g.width(); ++i) {
      if (g.at(i, j) == CellState::kOccupied) best = std::min(best, test::point_to_cell_m(g.geometry(), x, y, i, j));
    }
  }
  return best;
}

struct Sim {
  Pose2 pose;
  Twist2 vel;
  double min_clearance = 1e9;
  void advance(const Twist2& cmd, double dt) {
    vel = cmd;
    pose.x_m += static_cast<float>(cmd.v_mps * std::cos(pose.yaw_rad) * dt);
    pose.y_m += static_cast<float>(cmd.v_mps * std::sin(pose.yaw_rad) * dt);
    pose.yaw_rad += static_cast<float>(cmd.omega_radps * dt);
  }
};

class NavigatorLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    test::free_grid(80, 40, 0.1f, &grid_);  // 8 m x 4 m, walls around
    test::fill_rect(&grid_, 0.0f, 0.0f, 8.0f, 0.1f, CellState::kOccupied);
    test::fill_rect(&grid_, 0.0f, 3.9f, 8.0f, 4.0f, CellState::kOccupied);
    test::fill_rect(&grid_, 0.0f, 0.0f, 0.1f, 4.0f, CellState::kOccupied);
    test::fill_rect(&grid_, 7.9f, 0.0f, 8.0f, 4.0f, CellState::kOccupied);
    sim_.pose = {1.0f, 2.0f, 0.0f};
  }
  // Runs until the goal is reached or `cycles` pass; on_cycle(k) may change the world.
  template <typename F>
  int run(Navigator& nav, int cycles, F on_cycle) {
    bool changed = true;
    for (int k = 0; k < cycles; ++k) {
      changed = on_cycle(k) || changed;
      last_ = nav.step(grid_, changed, sim_.pose, sim_.vel);
      changed = false;
      if (last_.replanned != ReplanReason::kNone) ++replans_[static_cast<int>(last_.replanned)];
      if (last_.goal_reached) return k;
      sim_.advance(last_.command, 0.1);
      sim_.min_clearance = std::min(sim_.min_clearance, clearance(grid_, sim_.pose.x_m, sim_.pose.y_m));
    }
    return -1;
  }
  map::StateGrid grid_;
  Sim sim_;
  NavigatorStatus last_;
  int replans_[8] = {};
};

TEST_F(NavigatorLoop, ReachesTheGoalOnAFreeMap) {
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  const int k = run(nav, 400, [](int) { return false; });
  ASSERT_GE(k, 0) << "not reached";
  EXPECT_LT(std::hypot(sim_.pose.x_m - 6.5f, sim_.pose.y_m - 2.0f), 0.15f);
  EXPECT_EQ(replans_[static_cast<int>(ReplanReason::kNewGoal)], 1);
  EXPECT_GE(sim_.min_clearance, 0.2);
  // It brakes within the deceleration limit, then stays stopped at the goal.
  for (int m = 0; m < 30; ++m) {
    last_ = nav.step(grid_, false, sim_.pose, sim_.vel);
    EXPECT_TRUE(last_.goal_reached);
    if (m >= 10) {
      EXPECT_EQ(last_.command.v_mps, 0.0f) << m;
      EXPECT_EQ(last_.command.omega_radps, 0.0f) << m;
    }
    sim_.advance(last_.command, 0.1);
  }
  EXPECT_LT(std::hypot(sim_.pose.x_m - 6.5f, sim_.pose.y_m - 2.0f), 0.15f);
}

TEST_F(NavigatorLoop, AnObstacleAppearingOnThePathIsAvoidedAndThePathReplanned) {
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  const int k = run(nav, 600, [&](int cycle) {
    if (cycle != 30) return false;
    // A box across the straight line, 2 m ahead of where the robot is by now.
    test::fill_rect(&grid_, 4.0f, 1.5f, 4.4f, 2.6f, CellState::kOccupied);
    return true;
  });
  ASSERT_GE(k, 0) << "not reached";
  EXPECT_GE(replans_[static_cast<int>(ReplanReason::kBlockedAhead)], 1);
  EXPECT_GE(sim_.min_clearance, 0.2) << "the robot touched an obstacle";
  // The global path now goes around the box.
  EXPECT_TRUE(last_.reachable);
}

TEST_F(NavigatorLoop, PushedOffThePathTheWaypointsRegenerate) {
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  const int k = run(nav, 600, [&](int cycle) {
    if (cycle == 25) sim_.pose.y_m -= 1.0f;  // shoved 1 m sideways
    return false;
  });
  ASSERT_GE(k, 0) << "not reached";
  EXPECT_GE(replans_[static_cast<int>(ReplanReason::kStrayed)], 1);
  EXPECT_LT(std::hypot(sim_.pose.x_m - 6.5f, sim_.pose.y_m - 2.0f), 0.15f);
}

// A goal that was unreachable when planned (unseen, and the planner keeps to seen cells) and that
// the map has seen since, free, with nothing on the way changed (nothing ahead is blocked, so no
// other trigger replans): arriving at the closest reachable point, the robot plans once more and
// drives on to the goal instead of stopping short.
TEST_F(NavigatorLoop, ArrivingShortOfAGoalThatHasSinceBecomeReachableDrivesOn) {
  test::fill_rect(&grid_, 5.5f, 0.1f, 7.9f, 3.9f, CellState::kUnknown);  // not seen yet
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  const int k = run(nav, 600, [&](int cycle) {
    if (cycle != 10) return false;
    test::fill_rect(&grid_, 5.5f, 0.1f, 7.9f, 3.9f, CellState::kFree);  // seen: free
    return true;
  });
  ASSERT_GE(k, 0) << "never stopped";
  EXPECT_TRUE(last_.reachable);
  EXPECT_LT(std::hypot(sim_.pose.x_m - 6.5f, sim_.pose.y_m - 2.0f), 0.15f);
  EXPECT_EQ(replans_[static_cast<int>(ReplanReason::kGoalRecheck)], 1);
}

// The same with the goal still unseen: one recheck, still unreachable, it stops there.
TEST_F(NavigatorLoop, ARecheckThatStaysUnreachableStopsAtTheClosestPoint) {
  test::fill_rect(&grid_, 5.5f, 0.1f, 7.9f, 3.9f, CellState::kUnknown);
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  const int k = run(nav, 600, [&](int cycle) { return cycle == 10; });  // the map "changes" (same cells)
  ASSERT_GE(k, 0) << "never stopped";
  EXPECT_FALSE(last_.reachable);
  EXPECT_LT(sim_.pose.x_m, 5.6f);
  EXPECT_EQ(replans_[static_cast<int>(ReplanReason::kGoalRecheck)], 1);
}

TEST_F(NavigatorLoop, UnreachableGoalStopsAtTheClosestReachablePoint) {
  test::fill_rect(&grid_, 4.0f, 0.0f, 4.1f, 4.0f, CellState::kOccupied);  // a full wall across
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  const int k = run(nav, 500, [](int) { return false; });
  ASSERT_GE(k, 0) << "never stopped";
  EXPECT_FALSE(last_.reachable);
  EXPECT_LT(sim_.pose.x_m, 4.0f - 0.2f);
  EXPECT_GT(sim_.pose.x_m, 3.3f);
  EXPECT_EQ(last_.plan_outcome, PlanOutcome::kClosestReachable);
}

TEST_F(NavigatorLoop, NoGoalOrBadPoseMeansStandStill) {
  Navigator nav(80, 40, config());
  NavigatorStatus s = nav.step(grid_, true, sim_.pose, sim_.vel);
  EXPECT_EQ(s.command.v_mps, 0.0f);
  nav.set_goal({6.5f, 2.0f});
  s = nav.step(grid_, false, {NAN, 1.0f, 0.0f}, sim_.vel);
  EXPECT_EQ(s.command.v_mps, 0.0f);
  EXPECT_EQ(s.command.omega_radps, 0.0f);
}

TEST_F(NavigatorLoop, CyclesAllocateNothingIncludingReplans) {
  Navigator nav(80, 40, config());
  nav.set_goal({6.5f, 2.0f});
  nav.step(grid_, true, sim_.pose, sim_.vel);
  hal::alloc_guard::Scope s;
  const int k = run(nav, 600, [&](int cycle) {
    if (cycle == 20) sim_.pose.y_m -= 1.0f;
    if (cycle != 40) return false;
    test::fill_rect(&grid_, 5.0f, 1.5f, 5.3f, 2.4f, CellState::kOccupied);
    return true;
  });
  const std::uint64_t allocations = s.allocations();  // before any failure message allocates
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(k, 0);
}

// One validation shape: the composed config names the sub-config and its field.
TEST(NavigatorConfigValidate, NamesTheSectionAndTheField) {
  EXPECT_FALSE(validate(NavigatorConfig{}));
  NavigatorConfig c;
  c.teb.dt_s = -1.0f;
  EXPECT_STREQ(validate(c).section, "teb");
  EXPECT_STREQ(validate(c).field, "dt_s");
  c = NavigatorConfig{};
  c.waypoints.window = 1;
  EXPECT_STREQ(validate(c).section, "waypoints");
  EXPECT_STREQ(validate(c).field, "window");
  c = NavigatorConfig{};
  c.max_path_points = 1;
  EXPECT_EQ(validate(c).section, nullptr);
  EXPECT_STREQ(validate(c).field, "max_path_points");
}

}  // namespace
}  // namespace stereonav::plan
