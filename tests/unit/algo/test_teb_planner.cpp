// TEB local planner: closed-loop runs against a unicycle simulator on small synthetic maps with a
// brute-force distance field (free path, obstacle appearing, wall and narrow passage, off-path
// start, goal behind, goal yaw, limits, stop reasons, warm start and rebuilds, cluttered scenes
// generated and fixed), config and input checks, zero allocations; the optimizer and the banded
// Cholesky it solves with.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "grid_builders.h"
#include "stereonav/algo/common/angle.h"
#include "stereonav/algo/plan/teb_banded_cholesky.h"
#include "stereonav/algo/plan/teb_planner.h"
#include "stereonav/algo/segment/ransac_plane.h"  // Pcg32: scenes identical on every platform
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::plan {
namespace {

constexpr float kPi = static_cast<float>(stereonav::kPi);  // the scenes work in float

// Brute force: metres from each cell centre to the nearest blocked cell centre (0 when blocked).
void clearance_from(const map::StateGrid& s, map::Grid<float>* out) {
  const map::GridGeometry& g = s.geometry();
  out->reserve_at_init(g);
  std::vector<std::pair<float, float>> blocked;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (s.at(i, j) == map::CellState::kFree) continue;
      float x, y;
      g.cell_center(i, j, &x, &y);
      blocked.emplace_back(x, y);
    }
  }
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      float x, y;
      g.cell_center(i, j, &x, &y);
      float best = 1000.0f;
      for (const auto& b : blocked) best = std::fmin(best, std::hypot(x - b.first, y - b.second));
      out->at(i, j) = best;
    }
  }
}

// A free map of w x h metres at 5 cm with its lower-left corner at (x0, y0).
void free_map(float w, float h, float x0, float y0, map::StateGrid* s) {
  test::free_grid(static_cast<int>(w / 0.05f + 0.5f), static_cast<int>(h / 0.05f + 0.5f), 0.05f, s);
  map::GridGeometry g = s->geometry();
  g.origin_x_m = x0;
  g.origin_y_m = y0;
  ASSERT_EQ(s->set_geometry(g), Status::kOk);
}

void fill_disc(map::StateGrid* s, float cx, float cy, float r) {
  const map::GridGeometry& g = s->geometry();
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      float x, y;
      g.cell_center(i, j, &x, &y);
      if (std::hypot(x - cx, y - cy) <= r) s->at(i, j) = map::CellState::kOccupied;
    }
  }
}

std::vector<Eigen::Vector2f> line_path(float x0, float y0, float x1, float y1, float spacing = 0.05f) {
  const float len = std::hypot(x1 - x0, y1 - y0);
  const int n = static_cast<int>(std::ceil(len / spacing));
  std::vector<Eigen::Vector2f> p;
  for (int k = 0; k <= n; ++k) {
    const float t = static_cast<float>(k) / static_cast<float>(n);
    p.emplace_back(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
  }
  return p;
}

float wrap(float a) { return std::remainder(a, 2.0f * kPi); }

// Closed loop: the planner's command is integrated exactly (unicycle) over one control period
// and reported back as the odometry velocity. Every command is checked against the limits.
class Loop {
 public:
  Loop(const TebConfig& c, Pose2 start) : planner(c), config(c), pose(start) {}

  TebOutput cycle(const std::vector<Eigen::Vector2f>& path, const map::Grid<float>& field, bool goal = true) {
    TebInput in;
    in.pose = pose;
    in.velocity = velocity;
    in.path = path.data();
    in.path_size = path.size();
    in.path_ends_at_goal = goal;
    in.has_goal_yaw = has_goal_yaw;
    in.goal_yaw_rad = goal_yaw;
    const TebOutput out = planner.step(in, field);
    check_limits(out.command);
    if (moves) integrate(out.command);
    velocity = moves ? out.command : Twist2{};
    commands.push_back(out.command);
    stops.push_back(out.stop);
    float gx, gy;
    field.geometry().world_to_grid(pose.x_m, pose.y_m, &gx, &gy);
    min_clearance = std::fmin(min_clearance, map::sample_bilinear(field, gx, gy));
    return out;
  }

  // Runs until the planner reports `until` (true) or `max_cycles` pass (false).
  bool run_until(TebStop until, int max_cycles, const std::vector<Eigen::Vector2f>& path,
                 const map::Grid<float>& field, bool goal = true) {
    for (int k = 0; k < max_cycles; ++k) {
      if (cycle(path, field, goal).stop == until) return true;
    }
    return false;
  }

  int omega_sign_changes(float deadband = 0.02f) const {
    int changes = 0, last = 0;
    for (const Twist2& c : commands) {
      const int s = c.omega_radps > deadband ? 1 : (c.omega_radps < -deadband ? -1 : 0);
      if (s != 0 && last != 0 && s != last) ++changes;
      if (s != 0) last = s;
    }
    return changes;
  }
  float min_v() const {
    float m = 1e9f;
    for (const Twist2& c : commands) m = std::fmin(m, c.v_mps);
    return m;
  }

  TebPlanner planner;
  TebConfig config;
  Pose2 pose;
  Twist2 velocity;
  bool moves = true;  // false: the wheels are blocked (odometry reads zero)
  int euler_steps = 0;  // > 0: integrate in that many Euler steps (odometry that drifts off arcs)
  bool has_goal_yaw = false;
  float goal_yaw = 0.0f;
  std::vector<Twist2> commands;
  std::vector<TebStop> stops;
  float min_clearance = 1e9f;
  int limit_violations = 0;

 private:
  void check_limits(const Twist2& c) {
    const float eps = 1e-4f;
    const float dv = config.acc_lin_mps2 * config.control_period_s;
    const float dw = config.acc_ang_radps2 * config.control_period_s;
    const bool ok = c.v_mps <= config.v_max_mps + eps && c.v_mps >= -config.v_max_backward_mps - eps &&
                    std::fabs(c.omega_radps) <= config.omega_max_radps + eps &&
                    std::fabs(c.v_mps - velocity.v_mps) <= dv + eps &&
                    std::fabs(c.omega_radps - velocity.omega_radps) <= dw + eps;
    if (!ok) ++limit_violations;
  }
  void integrate(const Twist2& c) {
    if (euler_steps > 0) {
      const float h = config.control_period_s / static_cast<float>(euler_steps);
      for (int k = 0; k < euler_steps; ++k) {
        pose.x_m += c.v_mps * std::cos(pose.yaw_rad) * h;
        pose.y_m += c.v_mps * std::sin(pose.yaw_rad) * h;
        pose.yaw_rad += c.omega_radps * h;
      }
      pose.yaw_rad = wrap(pose.yaw_rad);
      return;
    }
    const float t = config.control_period_s, v = c.v_mps, w = c.omega_radps, th = pose.yaw_rad;
    if (std::fabs(w) < 1e-6f) {
      pose.x_m += v * std::cos(th) * t;
      pose.y_m += v * std::sin(th) * t;
    } else {
      pose.x_m += v / w * (std::sin(th + w * t) - std::sin(th));
      pose.y_m -= v / w * (std::cos(th + w * t) - std::cos(th));
    }
    pose.yaw_rad = wrap(th + w * t);
  }
};

Pose2 pose_at(float x, float y, float yaw) {
  Pose2 p;
  p.x_m = x;
  p.y_m = y;
  p.yaw_rad = yaw;
  return p;
}

float dist(const Pose2& p, float x, float y) { return std::hypot(p.x_m - x, p.y_m - y); }

struct FreeScene {
  map::StateGrid state;
  map::Grid<float> field;
  FreeScene() {
    free_map(8.0f, 4.0f, -2.0f, -2.0f, &state);
    clearance_from(state, &field);
  }
};

TEST(TebPlanner, StraightFreePathReachesGoalWithoutReversingOrOscillating) {
  const FreeScene s;
  const auto path = line_path(0, 0, 4, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 400, path, s.field));
  EXPECT_LE(dist(loop.pose, 4, 0), loop.config.goal_tolerance_m);
  EXPECT_GE(loop.min_v(), 0.0f);
  EXPECT_LE(loop.omega_sign_changes(), 2);
  EXPECT_EQ(loop.limit_violations, 0);
  // It got going: close to cruise speed on the way.
  float vmax = 0;
  for (const auto& c : loop.commands) vmax = std::fmax(vmax, c.v_mps);
  EXPECT_GT(vmax, 0.3f);

  // More cycles at the goal: it stays stopped, at rest, and does not move.
  for (int k = 0; k < 10; ++k) loop.cycle(path, s.field);  // braking from any residual speed
  const Pose2 parked = loop.pose;
  for (int k = 0; k < 50; ++k) {
    const TebOutput o = loop.cycle(path, s.field);
    EXPECT_EQ(o.stop, TebStop::kGoalReached);
    EXPECT_EQ(o.command.v_mps, 0.0f);
    EXPECT_EQ(o.command.omega_radps, 0.0f);
  }
  EXPECT_EQ(loop.pose.x_m, parked.x_m);
  EXPECT_EQ(loop.pose.y_m, parked.y_m);
  EXPECT_LE(dist(loop.pose, 4, 0), loop.config.goal_tolerance_m);
}

TEST(TebPlanner, ANewGoalAfterArrivalIsDrivenTo) {
  const FreeScene s;
  const auto first = line_path(0, 0, 2, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 300, first, s.field));
  for (int k = 0; k < 10; ++k) EXPECT_EQ(loop.cycle(first, s.field).stop, TebStop::kGoalReached);
  const auto second = line_path(loop.pose.x_m, loop.pose.y_m, 3.5f, 0.5f);
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 300, second, s.field));
  EXPECT_LE(dist(loop.pose, 3.5f, 0.5f), loop.config.goal_tolerance_m);
}

TEST(TebPlanner, ObstacleAppearingOnThePathIsDrivenAround) {
  map::StateGrid state;
  free_map(8.0f, 4.0f, -2.0f, -2.0f, &state);
  map::Grid<float> before, after;
  clearance_from(state, &before);
  fill_disc(&state, 2.5f, 0.0f, 0.2f);  // centred on the path: no gradient says which side
  clearance_from(state, &after);
  const auto path = line_path(0, 0, 5, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  for (int k = 0; k < 15; ++k) ASSERT_EQ(loop.cycle(path, before).stop, TebStop::kNone);
  float max_dev_before = 0;
  for (std::size_t i = 0; i < loop.planner.band_size(); ++i) {
    max_dev_before = std::fmax(max_dev_before, std::fabs(loop.planner.band_pose(i).y_m));
  }
  EXPECT_LT(max_dev_before, 0.05f);

  const TebOutput first = loop.cycle(path, after);
  EXPECT_EQ(first.stop, TebStop::kNone);
  EXPECT_GT(first.diagnostics.detour_poses, 0u);
  float max_dev = 0;
  for (std::size_t i = 0; i < loop.planner.band_size(); ++i) {
    max_dev = std::fmax(max_dev, std::fabs(loop.planner.band_pose(i).y_m));
  }
  // Around the obstacle: its radius plus the robot radius at least.
  EXPECT_GT(max_dev, 0.4f);
  EXPECT_GT(first.diagnostics.min_clearance_m, loop.config.robot_radius_m);

  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 500, path, after));
  EXPECT_GT(loop.min_clearance, loop.config.robot_radius_m);
  EXPECT_LE(dist(loop.pose, 5, 0), loop.config.goal_tolerance_m);
  EXPECT_GE(loop.min_v(), 0.0f);
  EXPECT_EQ(loop.limit_violations, 0);
}

// A corridor (walls at y = ±1) closed across at x = 2.5 except for a gap of `gap` metres.
void blocked_corridor(float gap, float wall_len, map::StateGrid* state, map::Grid<float>* field) {
  free_map(7.0f, 3.0f, -1.0f, -1.5f, state);
  test::fill_rect(state, -1.0f, 1.0f, 6.0f, 1.5f, map::CellState::kOccupied);
  test::fill_rect(state, -1.0f, -1.5f, 6.0f, -1.0f, map::CellState::kOccupied);
  test::fill_rect(state, 2.5f, 0.5f * gap, 2.5f + wall_len, 1.0f, map::CellState::kOccupied);
  test::fill_rect(state, 2.5f, -1.0f, 2.5f + wall_len, -0.5f * gap, map::CellState::kOccupied);
  clearance_from(*state, field);
}

void expect_says_no_feasible_band(const map::Grid<float>& field) {
  const auto path = line_path(0, 0, 5, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kNoFeasibleBand, 400, path, field));
  EXPECT_GT(loop.min_clearance, loop.config.robot_radius_m);
  // It stays stopped and keeps saying why: no creeping on, no oscillating.
  for (int k = 0; k < 20; ++k) loop.cycle(path, field);  // braking
  const Pose2 held = loop.pose;
  for (int k = 0; k < 100; ++k) {
    const TebOutput o = loop.cycle(path, field);
    EXPECT_EQ(o.stop, TebStop::kNoFeasibleBand);
    EXPECT_GE(o.diagnostics.first_collision_pose, 1);
  }
  EXPECT_LT(dist(loop.pose, held.x_m, held.y_m), 0.02f);
  EXPECT_LT(loop.pose.x_m, 2.5f - loop.config.robot_radius_m);
  EXPECT_GT(loop.min_clearance, loop.config.robot_radius_m);
  EXPECT_EQ(loop.limit_violations, 0);
}

TEST(TebPlanner, WallAcrossThePathStopsWithNoFeasibleBand) {
  map::StateGrid state;
  map::Grid<float> field;
  blocked_corridor(0.0f, 0.1f, &state, &field);
  expect_says_no_feasible_band(field);
}

TEST(TebPlanner, PassageNarrowerThanTheRobotStopsWithNoFeasibleBand) {
  map::StateGrid state;
  map::Grid<float> field;
  blocked_corridor(0.3f, 1.0f, &state, &field);  // 0.3 m < 0.4 m robot diameter, 1 m long
  expect_says_no_feasible_band(field);
}

TEST(TebPlanner, PassageWiderThanTheRobotIsDrivenThrough) {
  map::StateGrid state;
  map::Grid<float> field;
  blocked_corridor(0.6f, 0.5f, &state, &field);  // the same corridor, a gap the robot fits
  const auto path = line_path(0, 0, 5, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 500, path, field));
  EXPECT_GT(loop.min_clearance, loop.config.robot_radius_m);
}

// The hard check keeps radius + collision margin: a gap whose middle is within the margin of the
// robot's radius stops the robot; without the margin it is driven through.
TEST(TebPlanner, PassageWithinTheCollisionMarginStopsWithNoFeasibleBand) {
  map::StateGrid state;
  map::Grid<float> field;
  blocked_corridor(0.5f, 0.5f, &state, &field);
  float gx, gy;
  field.geometry().world_to_grid(2.75f, 0.0f, &gx, &gy);
  const float middle = map::sample_bilinear(field, gx, gy);
  TebConfig c;
  ASSERT_GT(middle, c.robot_radius_m);  // the robot fits
  const auto path = line_path(0, 0, 5, 0);
  c.collision_margin_m = 0.0f;
  {
    Loop loop(c, pose_at(0, 0, 0));
    EXPECT_TRUE(loop.run_until(TebStop::kGoalReached, 500, path, field));
  }
  c.collision_margin_m = middle - c.robot_radius_m + 0.01f;
  Loop loop(c, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kNoFeasibleBand, 400, path, field));
  for (int k = 0; k < 100; ++k) loop.cycle(path, field);
  EXPECT_LT(loop.pose.x_m, 2.5f - c.robot_radius_m);  // held before the gap
  EXPECT_GT(loop.min_clearance, c.robot_radius_m + c.collision_margin_m);
}

TEST(TebPlanner, RobotStartingOffThePathFacingAwayConvergesWithoutReversing) {
  const FreeScene s;
  const auto path = line_path(0, 0, 5, 0);
  Loop loop(TebConfig{}, pose_at(0.0f, 0.6f, 0.5f * kPi));  // beside the path, facing away
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 600, path, s.field));
  EXPECT_GE(loop.min_v(), 0.0f);
  EXPECT_EQ(loop.limit_violations, 0);
  EXPECT_LE(dist(loop.pose, 5, 0), loop.config.goal_tolerance_m);
}

TEST(TebPlanner, RobotPushedSidewaysMidRunRejoinsThePath) {
  const FreeScene s;
  const auto path = line_path(0, 0, 5, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  for (int k = 0; k < 20; ++k) loop.cycle(path, s.field);
  loop.pose.y_m += 0.4f;  // pushed
  bool rejoined = false;
  for (int k = 0; k < 60 && !rejoined; ++k) {
    loop.cycle(path, s.field);
    rejoined = std::fabs(loop.pose.y_m) < 0.05f;
  }
  EXPECT_TRUE(rejoined);
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 400, path, s.field));
  EXPECT_GE(loop.min_v(), 0.0f);
}

TEST(TebPlanner, GoalBehindTurnsInPlaceInsteadOfReversing) {
  const FreeScene s;
  const auto path = line_path(0, 0, -1.5f, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  float max_x = 0, max_drift_while_turning = 0;
  bool reached = false;
  for (int k = 0; k < 400 && !reached; ++k) {
    const float heading_err = std::fabs(wrap(kPi - loop.pose.yaw_rad));
    reached = loop.cycle(path, s.field).stop == TebStop::kGoalReached;
    max_x = std::fmax(max_x, loop.pose.x_m);
    if (heading_err > kPi / 2) max_drift_while_turning = std::fmax(max_drift_while_turning, dist(loop.pose, 0, 0));
  }
  EXPECT_TRUE(reached);
  EXPECT_GE(loop.min_v(), 0.0f);
  EXPECT_LT(max_x, 0.05f);                    // never moved away from the goal
  EXPECT_LT(max_drift_while_turning, 0.05f);  // the turn was made on the spot
  EXPECT_EQ(loop.limit_violations, 0);
}

TEST(TebPlanner, GoalYawIsReachedByTurningAtTheGoal) {
  const FreeScene s;
  const auto path = line_path(0, 0, 3, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  loop.has_goal_yaw = true;
  loop.goal_yaw = 0.5f * kPi;
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 400, path, s.field));
  EXPECT_LE(std::fabs(wrap(loop.pose.yaw_rad - 0.5f * kPi)), loop.config.goal_yaw_tolerance_rad + 0.05f);
  EXPECT_LE(dist(loop.pose, 3, 0), loop.config.goal_tolerance_m);
}

TEST(TebPlanner, VelocityAndAccelerationLimitsHoldEveryCycle) {
  map::StateGrid state;
  free_map(8.0f, 6.0f, -2.0f, -3.0f, &state);
  fill_disc(&state, 1.5f, 0.3f, 0.15f);
  map::Grid<float> field;
  clearance_from(state, &field);
  // An S-shaped path with tight turns.
  std::vector<Eigen::Vector2f> path;
  for (int k = 0; k <= 100; ++k) {
    const float x = 0.04f * static_cast<float>(k);
    path.emplace_back(x, 0.8f * std::sin(1.6f * x));
  }
  TebConfig c;
  c.v_max_mps = 0.35f;
  c.omega_max_radps = 0.7f;
  c.acc_lin_mps2 = 0.3f;
  c.acc_ang_radps2 = 0.8f;
  c.capacity = 96;  // slower: more poses for the same horizon
  ASSERT_FALSE(validate(c));
  Loop loop(c, pose_at(0, 0, 0.9f));
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 800, path, field));
  EXPECT_EQ(loop.limit_violations, 0);
  EXPECT_GE(loop.min_v(), 0.0f);
  EXPECT_GT(loop.min_clearance, c.robot_radius_m);
}

TEST(TebPlanner, AllowedReverseSpeedIsNeverExceeded) {
  const FreeScene s;
  TebConfig c;
  c.v_max_backward_mps = 0.1f;
  const auto path = line_path(0, 0, -1.5f, 0);
  Loop loop(c, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 400, path, s.field));
  EXPECT_GE(loop.min_v(), -0.1f - 1e-5f);
  EXPECT_EQ(loop.limit_violations, 0);
}

TEST(TebPlanner, WheelsThatDoNotTurnAreReportedStuck) {
  const FreeScene s;
  TebConfig c;
  c.stuck_time_s = 2.0f;
  const auto path = line_path(0, 0, 4, 0);
  Loop loop(c, pose_at(0, 0, 0));
  loop.moves = false;
  ASSERT_TRUE(loop.run_until(TebStop::kStuck, 40, path, s.field));
  EXPECT_GE(loop.stops.size(), 20u);  // not before stuck_time_s
  EXPECT_EQ(loop.cycle(path, s.field).stop, TebStop::kStuck);  // latched
  loop.planner.reset();
  EXPECT_EQ(loop.cycle(path, s.field).stop, TebStop::kNone);
}

TEST(TebPlanner, HorizonEndIsNotAGoal) {
  const FreeScene s;
  const auto path = line_path(0, 0, 1.0f, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  for (int k = 0; k < 200; ++k) EXPECT_NE(loop.cycle(path, s.field, /*goal=*/false).stop, TebStop::kGoalReached);
  EXPECT_LT(dist(loop.pose, 1.0f, 0), 0.2f);  // it drove there, and was not told to stop
}

TEST(TebPlanner, PathLongerThanItsCapacityIsCutAndCounted) {
  const FreeScene s;
  TebConfig c;
  c.path_capacity = 20;  // 19 segments of 5 cm: less than the 3 m horizon
  const auto path = line_path(0, 0, 4, 0);
  Loop loop(c, pose_at(0, 0, 0));
  const TebOutput o = loop.cycle(path, s.field);
  EXPECT_EQ(o.stop, TebStop::kNone);
  EXPECT_GT(o.diagnostics.path_points_dropped, 0u);
  // The band ends where the kept points end, short of the goal.
  const Pose2 end = loop.planner.band_pose(loop.planner.band_size() - 1);
  EXPECT_NEAR(end.x_m, 0.05f * 19.0f, 0.06f);
  EXPECT_TRUE(loop.run_until(TebStop::kGoalReached, 400, path, s.field));  // still gets there
}

TEST(TebPlanner, BandIsKeptBetweenCyclesAndRebuiltWhenThePathChanges) {
  const FreeScene s;
  const auto path = line_path(0, 0, 4, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  EXPECT_TRUE(loop.cycle(path, s.field).diagnostics.reinitialised);
  for (int k = 0; k < 10; ++k) {
    const Pose2 robot = loop.pose;
    const TebOutput o = loop.cycle(path, s.field);
    EXPECT_FALSE(o.diagnostics.reinitialised);
    // Re-anchored: pose 0 is the robot.
    EXPECT_NEAR(loop.planner.band_pose(0).x_m, robot.x_m, 1e-4f);
    EXPECT_NEAR(loop.planner.band_pose(0).y_m, robot.y_m, 1e-4f);
  }
  // The robot far from its band (carried away, odometry jump): rebuilt from where it is.
  loop.pose.y_m += 1.0f;
  EXPECT_TRUE(loop.cycle(path, s.field).diagnostics.reinitialised);
  EXPECT_GT(loop.planner.band_pose(0).y_m, 0.9f);
  EXPECT_FALSE(loop.cycle(path, s.field).diagnostics.reinitialised);
  const auto other = line_path(loop.pose.x_m, loop.pose.y_m, 1.0f, 1.5f);
  EXPECT_TRUE(loop.cycle(other, s.field).diagnostics.reinitialised);
  EXPECT_FALSE(loop.cycle(other, s.field).diagnostics.reinitialised);
  loop.planner.reset();
  EXPECT_TRUE(loop.cycle(other, s.field).diagnostics.reinitialised);
}

TEST(TebPlanner, ObstacleAppearingCloseAheadAtSpeedIsNotHit) {
  map::StateGrid state;
  free_map(8.0f, 4.0f, -2.0f, -2.0f, &state);
  map::Grid<float> before, after;
  clearance_from(state, &before);
  const auto path = line_path(0, 0, 5, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  while (loop.pose.x_m < 1.5f) ASSERT_EQ(loop.cycle(path, before).stop, TebStop::kNone);
  ASSERT_GT(loop.velocity.v_mps, 0.35f);  // at cruise speed
  // 0.75 m ahead, surface 0.55 m from the robot's centre: 0.35 m to the robot's edge, about
  // the distance it needs to brake.
  fill_disc(&state, loop.pose.x_m + 0.75f, 0.05f, 0.2f);
  clearance_from(state, &after);
  for (int k = 0; k < 300; ++k) {
    const TebStop s = loop.cycle(path, after).stop;
    if (s == TebStop::kGoalReached) break;
  }
  EXPECT_GT(loop.min_clearance, loop.config.robot_radius_m);
  EXPECT_EQ(loop.limit_violations, 0);
}

TEST(TebPlanner, GoalCloserToAnObstacleThanTheMarginIsReached) {
  map::StateGrid state;
  free_map(8.0f, 4.0f, -2.0f, -2.0f, &state);
  test::fill_rect(&state, 3.21f, -1.0f, 3.6f, 1.0f, map::CellState::kOccupied);  // a wall behind the goal
  map::Grid<float> field;
  clearance_from(state, &field);
  // The goal is 0.225 m from the wall's first cell centres: inside radius + margin (0.35 m), so
  // no pose at the goal can satisfy the clearance term unrelaxed.
  const auto path = line_path(0, 0, 3.0f, 0);
  Loop loop(TebConfig{}, pose_at(0, 0, 0));
  ASSERT_TRUE(loop.run_until(TebStop::kGoalReached, 400, path, field));
  EXPECT_LE(dist(loop.pose, 3.0f, 0), loop.config.goal_tolerance_m);
  EXPECT_GT(loop.min_clearance, loop.config.robot_radius_m);
}

// A cluttered scene: posts (discs) round the curved path y = amp sin(freq x), x in [0, 6] m,
// in a room 7.5 x 5.5 m with walls beyond |y| = 2.8 m.
struct Post {
  float x, y, r;
};
struct PostScene {
  float amp, freq;
  std::vector<Post> posts;
  Pose2 start;
};

struct SceneRun {
  TebStop last = TebStop::kNone;
  bool ended = false;      // at the goal, stuck, or stopped (kNoFeasibleBand) for 30 cycles
  float max_spin = 0.0f;   // largest rotation (rad) while within 5 cm of one spot
  float extra_turn = 0.0f; // net rotation beyond what the path asks: ±2π is a loop
  float min_clearance = 0.0f, min_v = 0.0f;
  int limit_violations = 0;
};

SceneRun run_scene(const PostScene& sc, int euler_steps = 0) {
  std::vector<Eigen::Vector2f> path;
  for (int k = 0; k <= 120; ++k) {
    const float x = 0.05f * static_cast<float>(k);
    path.emplace_back(x, sc.amp * std::sin(sc.freq * x));
  }
  map::StateGrid state;
  free_map(9.0f, 6.0f, -1.5f, -3.0f, &state);
  test::fill_rect(&state, -1.5f, 2.8f, 7.5f, 3.0f, map::CellState::kOccupied);
  test::fill_rect(&state, -1.5f, -3.0f, 7.5f, -2.8f, map::CellState::kOccupied);
  for (const Post& p : sc.posts) fill_disc(&state, p.x, p.y, p.r);
  map::Grid<float> field;
  clearance_from(state, &field);

  Loop loop(TebConfig{}, sc.start);
  loop.euler_steps = euler_steps;
  SceneRun r;
  float anchor_x = loop.pose.x_m, anchor_y = loop.pose.y_m, unwrapped = loop.pose.yaw_rad, anchor_yaw = unwrapped;
  int held = 0;
  for (int k = 0; k < 700 && !r.ended; ++k) {
    const float before = loop.pose.yaw_rad;
    r.last = loop.cycle(path, field).stop;
    unwrapped += wrap(loop.pose.yaw_rad - before);
    if (dist(loop.pose, anchor_x, anchor_y) > 0.05f) {
      anchor_x = loop.pose.x_m;
      anchor_y = loop.pose.y_m;
      anchor_yaw = unwrapped;
    }
    r.max_spin = std::fmax(r.max_spin, std::fabs(unwrapped - anchor_yaw));
    held = r.last == TebStop::kNoFeasibleBand ? held + 1 : 0;
    r.ended = r.last == TebStop::kGoalReached || r.last == TebStop::kStuck || held >= 30;
  }
  auto dir = [&](std::size_t j) { return std::atan2(path[j + 1].y() - path[j].y(), path[j + 1].x() - path[j].x()); };
  const float need = dir(path.size() - 2) - dir(0) - wrap(sc.start.yaw_rad - dir(0));
  r.extra_turn = (unwrapped - sc.start.yaw_rad) - need;
  r.min_clearance = loop.min_clearance;
  r.min_v = loop.min_v();
  r.limit_violations = loop.limit_violations;
  return r;
}

void expect_safe_and_ended(const SceneRun& r) {
  EXPECT_TRUE(r.ended) << "still " << to_string(r.last) << " after 70 s";
  EXPECT_GT(r.min_clearance, TebConfig{}.robot_radius_m - 0.005f);
  EXPECT_GE(r.min_v, 0.0f);
  EXPECT_EQ(r.limit_violations, 0);
  EXPECT_LT(r.max_spin, kPi + 0.5f);  // half a turn at a start facing away, never a full one
}

// Scenes that once went wrong (kept as numbers: a generator's floats are not portable).
TEST(TebPlanner, TurnsInPlaceTakeTheShortWayRoundInClutter) {
  // Where the band bunched between posts the solver once wound a turn in place the long way
  // round and the robot looped. Odometry is integrated in 10 ms Euler steps (it drifts off the
  // commanded arcs, as real odometry does).
  const PostScene scenes[] = {
      {-0.553417802f, 0.463328093f,
       {{1.2743367f, -0.221774995f, 0.177154198f}, {1.02681339f, -0.869375765f, 0.190182209f},
        {4.01707888f, -0.962552547f, 0.138476312f}, {4.12383509f, -0.281645805f, 0.140932858f},
        {4.64375591f, -1.11907184f, 0.311134219f}},
       pose_at(0.0f, 0.264606506f, 0.349699795f)},
      {-0.928821921f, 0.508115768f,
       {{5.43910742f, -0.0844005644f, 0.34836179f}, {1.71444821f, -1.56211257f, 0.160415471f},
        {2.31334543f, -0.102289915f, 0.191028059f}, {2.96098733f, -0.551885605f, 0.286334336f},
        {4.62443686f, -1.1854459f, 0.348161012f}, {2.71305633f, -1.5475781f, 0.211726025f}},
       pose_at(0.0f, 0.224919796f, 0.698926628f)},
  };
  for (const PostScene& sc : scenes) {
    SCOPED_TRACE(testing::Message() << "scene with path amplitude " << sc.amp);
    const SceneRun r = run_scene(sc, /*euler_steps=*/10);
    expect_safe_and_ended(r);
    EXPECT_LT(std::fabs(r.extra_turn), 3.5f);  // no loop: ±2π of extra turning
  }
}

TEST(TebPlanner, HorizonEndWithinAnObstaclesReachMovesPastIt) {
  // The band's end, held hard, once sat in a post's reach and folded the poses before it: the
  // robot ended stuck in both scenes. The first is blocked further on (a gap narrower than the
  // robot), the second passable.
  struct Case {
    PostScene scene;
    TebStop expected;
  };
  const Case cases[] = {
      {{0.0278866291f, 0.760946751f,
        {{4.12780523f, 0.596461117f, 0.19157061f}, {0.831522465f, -0.542360961f, 0.177433982f},
         {2.11964989f, 0.759835064f, 0.15549852f}, {3.21332431f, -0.272479296f, 0.179571107f},
         {2.61881614f, 0.088321209f, 0.234753162f}, {2.03708386f, 0.318060875f, 0.301620334f}},
        pose_at(0.0f, 0.0209701899f, -0.991142511f)},
       TebStop::kNoFeasibleBand},
      {{-0.813783407f, 0.647534728f,
        {{5.39225292f, 0.257111758f, 0.161988735f}, {2.28207636f, -0.0162184238f, 0.232780963f},
         {4.14706135f, -0.652196646f, 0.231895596f}, {4.75959396f, -0.302206755f, 0.110275038f},
         {1.762007f, -1.40210629f, 0.271203548f}, {4.3587122f, -0.513550937f, 0.112857178f},
         {3.18234396f, -0.30706504f, 0.197203249f}},
        pose_at(0.0f, -0.294516653f, -0.726905465f)},
       TebStop::kGoalReached},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << "scene with path amplitude " << c.scene.amp);
    const SceneRun r = run_scene(c.scene);
    expect_safe_and_ended(r);
    EXPECT_EQ(r.last, c.expected) << to_string(r.last);
  }
}

TEST(TebPlanner, BandsThatFoldOrRunBackwardsAreRebuiltSoTheRobotNeverLoops) {
  const PostScene scenes[] = {
      {0.0278866291f, 0.760946751f,
       {{4.12780523f, 0.596461117f, 0.19157061f}, {0.831522465f, -0.542360961f, 0.177433982f},
        {2.11964989f, 0.759835064f, 0.15549852f}, {3.21332431f, -0.272479296f, 0.179571107f},
        {2.61881614f, 0.088321209f, 0.234753162f}, {2.03708386f, 0.318060875f, 0.301620334f}},
       pose_at(0.0f, 0.0209701899f, -0.991142511f)},
      {0.457014441f, 0.343819499f,
       {{4.41704702f, 1.17683709f, 0.306189716f}, {1.77426088f, 0.819788575f, 0.301839799f},
        {1.33434296f, -0.007270962f, 0.330372304f}, {1.79442942f, 0.246553987f, 0.164787814f},
        {2.91228604f, 0.587139964f, 0.301333368f}},
       pose_at(0.0f, -0.280463457f, 0.773851693f)},
      {0.762615085f, 0.380665898f,
       {{4.52499962f, 1.34318733f, 0.283849895f}, {4.96658945f, 1.46319652f, 0.327447593f},
        {4.62327147f, 1.33440912f, 0.104096912f}, {3.31678319f, 1.42774701f, 0.210308611f},
        {1.14807475f, 0.470330626f, 0.189648986f}, {1.19477737f, 0.0114337206f, 0.20459564f},
        {2.94297981f, 1.30357027f, 0.104092628f}},
       pose_at(0.0f, -0.233448893f, 0.275219321f)},
  };
  for (const PostScene& sc : scenes) {
    const SceneRun r = run_scene(sc);
    SCOPED_TRACE(testing::Message() << "scene with path amplitude " << sc.amp);
    expect_safe_and_ended(r);
    EXPECT_LT(std::fabs(r.extra_turn), 3.5f);  // no loop: ±2π of extra turning
  }
}

TEST(TebPlanner, DitheringAgainstPostsIsReportedStuck) {
  // The band keeps finding and losing a way past posts: the robot alternated between creeping
  // and stopping on one spot and never said it was stuck.
  struct Case {
    PostScene scene;
    int euler_steps;
  };
  const Case cases[] = {
      {{-0.00843703747f, 0.398285121f,
        {{2.32240868f, 0.568322003f, 0.333571374f}, {1.0419054f, -0.030408483f, 0.287995428f},
         {2.30802464f, 0.687152445f, 0.117806986f}},
        pose_at(0.0f, 0.0787236616f, -0.744815767f)},
       0},
      {{-0.124990761f, 0.720443726f,
        {{4.48453856f, -0.687950194f, 0.287697226f}, {2.90287709f, -0.591658652f, 0.257214576f},
         {1.88598824f, -0.503976583f, 0.269812435f}, {1.37595081f, -0.354915857f, 0.302252412f},
         {5.104074f, -0.411702216f, 0.264983594f}, {1.59577966f, 0.377846956f, 0.169543922f}},
        pose_at(0.0f, -0.112934969f, 0.867666662f)},
       0},
      {{-0.95965153f, 0.433624893f,
        {{4.13836956f, -0.973421872f, 0.160809651f}, {3.95579529f, -1.09417045f, 0.234299153f},
         {1.39797199f, -0.554209948f, 0.29683879f}, {4.113873f, -0.892907798f, 0.165519595f},
         {4.26312256f, -1.36188102f, 0.170550093f}},
        pose_at(0.0f, -0.194450468f, 0.356516451f)},
       10},
      {{-0.630948842f, 0.339196324f,
        {{2.90720034f, -1.01838231f, 0.223405078f}, {3.05601859f, -1.03801429f, 0.142001182f},
         {1.40463197f, -0.449188828f, 0.120435432f}, {2.49313092f, -0.322265804f, 0.130345285f},
         {4.08902264f, -0.488664627f, 0.158307031f}, {3.83900762f, -1.15319657f, 0.293309748f}},
        pose_at(0.0f, -0.0126241753f, 1.28654897f)},
       10},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << "scene with path amplitude " << c.scene.amp);
    const SceneRun r = run_scene(c.scene, c.euler_steps);
    expect_safe_and_ended(r);
    EXPECT_EQ(r.last, TebStop::kStuck) << to_string(r.last);
  }
}

// Passable clutter that each part of the planner is needed for: without the forward-drive term,
// the segment-midpoint clearance samples, the path term's ramp from the robot, the horizon
// end's heading (reset each cycle and held softly) or the rebuild of a band driven backwards,
// one or more of these ends stopped short (kNoFeasibleBand) instead of at the goal.
TEST(TebPlanner, PassableClutterIsDrivenToTheGoal) {
  const PostScene scenes[] = {
      // seed 61
      {0.648938894f, 0.731215715f,
       {{1.48111689f, 1.13179886f, 0.235583305f}, {3.19591784f, 0.452682316f, 0.341231614f}, {3.21170187f, -0.417852938f, 0.159329936f}},
       pose_at(0.0f, 0.25418663f, 0.350315869f)},
      // seed 83
      {-0.485915124f, 0.58282876f,
       {{4.82854795f, 0.0846835226f, 0.326713383f}, {4.34139204f, -0.615181565f, 0.306841671f}, {1.2812084f, -0.573387027f, 0.196429104f}, {2.56299615f, -0.94259274f, 0.285852283f}, {3.59561944f, -0.752868593f, 0.101026289f}, {2.06975031f, -1.2405858f, 0.243497729f}},
       pose_at(0.0f, -0.0161096882f, -0.853649676f)},
      // seed 86
      {-0.594786108f, 0.796535492f,
       {{4.93326616f, -0.0823010206f, 0.128201559f}, {4.45948219f, 0.553923249f, 0.156856686f}, {4.57875919f, 0.517388999f, 0.204619676f}},
       pose_at(0.0f, 0.053530708f, 0.455806434f)},
      // seed 123
      {0.392938375f, 0.65647769f,
       {{2.76888871f, -0.0656835735f, 0.272721201f}, {3.55519223f, 0.652676821f, 0.279867232f}, {3.16309118f, 0.216013774f, 0.295006931f}},
       pose_at(0.0f, 0.288458526f, -0.167903468f)},
      // seed 157
      {0.594804168f, 0.512202859f,
       {{3.5348146f, 0.184506536f, 0.118361481f}, {2.33515167f, 1.14759922f, 0.279132962f}, {1.66742039f, 0.659430027f, 0.101462856f}, {2.1425426f, 0.665169001f, 0.21343556f}, {3.17248082f, 0.501688361f, 0.195137113f}},
       pose_at(0.0f, -0.198360667f, 0.440629244f)},
      // seed 198
      {0.219603181f, 0.62691015f,
       {{1.80768871f, -0.103739202f, 0.148847237f}, {1.38692868f, 0.611438215f, 0.208511278f}, {2.94851017f, 0.206169859f, 0.220205069f}, {5.15834856f, -0.685125947f, 0.285928011f}, {1.15342736f, -0.00518448651f, 0.251277328f}, {3.63997316f, -0.0392246544f, 0.302088797f}, {1.32363737f, -0.247963533f, 0.17188853f}},
       pose_at(0.0f, 0.017846955f, 2.88027358f)},
      // seed 211
      {0.562736154f, 0.365551233f,
       {{3.72543621f, 1.29047227f, 0.330515712f}, {1.30070841f, 0.889258862f, 0.345015556f}, {3.40333676f, 0.216806859f, 0.338638902f}, {5.40351439f, 0.870385885f, 0.295611292f}, {1.85563922f, 0.68806529f, 0.104826137f}, {3.0550735f, 0.197564125f, 0.308306307f}},
       pose_at(0.0f, 0.281895638f, -0.33593446f)},
  };
  for (const PostScene& sc : scenes) {
    SCOPED_TRACE(testing::Message() << "scene with path amplitude " << sc.amp);
    const SceneRun r = run_scene(sc);
    expect_safe_and_ended(r);
    EXPECT_EQ(r.last, TebStop::kGoalReached) << to_string(r.last);
  }
}

// Random posts round a random curved path, random starts (some facing away). Whatever happens,
// the robot never comes closer than its radius, never reverses, never breaks a limit, never
// spins on the spot, and every run ends: at the goal, or stopped with a reason it keeps giving.
TEST(TebPlanner, ClutteredScenesNeverCollideReverseOrSpinAndAlwaysEndWithAReason) {
  int goals = 0, runs = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    segment::Pcg32 rng(seed);
    auto uniform = [&rng]() { return static_cast<float>(rng.next()) / 4294967296.0f; };
    PostScene sc;
    sc.amp = 1.6f * (uniform() - 0.5f);
    sc.freq = 0.3f + 0.5f * uniform();
    const int posts = 2 + static_cast<int>(rng.below(5));
    for (int i = 0; i < posts; ++i) {
      const float x = 1.0f + 3.8f * uniform();
      const float y = sc.amp * std::sin(sc.freq * x) + 1.4f * (uniform() - 0.5f);
      sc.posts.push_back({x + 0.4f * (uniform() - 0.5f), y, 0.1f + 0.22f * uniform()});
    }
    const float yaw = uniform() < 0.3f ? kPi * (2.0f * uniform() - 1.0f) : 0.6f * (uniform() - 0.5f);
    sc.start = pose_at(0.0f, 0.5f * (uniform() - 0.5f), yaw);
    bool clear_start = true;
    for (const Post& p : sc.posts) clear_start = clear_start && std::hypot(p.x, p.y - sc.start.y_m) > p.r + 0.45f;
    if (!clear_start) continue;
    ++runs;
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    const SceneRun r = run_scene(sc);
    expect_safe_and_ended(r);
    goals += r.last == TebStop::kGoalReached ? 1 : 0;
  }
  ASSERT_GE(runs, 8);
  EXPECT_GE(goals * 10, runs * 6);  // most scenes are passable: it is not just stopping
}

TEST(TebPlanner, InvalidConfigIsNamed) {
  EXPECT_FALSE(validate(TebConfig{}));
  struct Case {
    const char* field;
    void (*spoil)(TebConfig&);
  };
  const Case cases[] = {
      {"capacity", [](TebConfig& c) { c.capacity = 2; }},
      {"capacity", [](TebConfig& c) { c.horizon_m = 20.0f; }},  // too small for the horizon
      {"dt_s", [](TebConfig& c) { c.dt_s = 0.0f; }},
      {"dt_s", [](TebConfig& c) { c.dt_s = NAN; }},
      {"v_max_mps", [](TebConfig& c) { c.v_max_mps = -1.0f; }},
      {"v_max_backward_mps", [](TebConfig& c) { c.v_max_backward_mps = -0.1f; }},
      {"omega_max_radps", [](TebConfig& c) { c.omega_max_radps = 0.0f; }},
      {"acc_lin_mps2", [](TebConfig& c) { c.acc_lin_mps2 = 0.0f; }},
      {"acc_ang_radps2", [](TebConfig& c) { c.acc_ang_radps2 = INFINITY; }},
      {"robot_radius_m", [](TebConfig& c) { c.robot_radius_m = 0.0f; }},
      {"clearance_margin_m", [](TebConfig& c) { c.clearance_margin_m = -0.1f; }},
      {"collision_margin_m", [](TebConfig& c) { c.collision_margin_m = -0.01f; }},
      {"cruise_fraction", [](TebConfig& c) { c.cruise_fraction = 1.5f; }},
      {"weights.obstacle", [](TebConfig& c) { c.weights.obstacle = -1.0f; }},
      {"weights.goal", [](TebConfig& c) { c.weights.goal = 0.0f; }},
      {"weights.kinematics", [](TebConfig& c) { c.weights.kinematics = NAN; }},
      {"iterations", [](TebConfig& c) { c.iterations = 0; }},
      {"goal_tolerance_m", [](TebConfig& c) { c.goal_tolerance_m = 0.0f; }},
      {"feasibility_poses", [](TebConfig& c) { c.feasibility_poses = 0; }},
      {"control_period_s", [](TebConfig& c) { c.control_period_s = 0.0f; }},
      {"stuck_time_s", [](TebConfig& c) { c.stuck_time_s = 0.0f; }},
  };
  const FreeScene s;
  const auto path = line_path(0, 0, 4, 0);
  for (const Case& k : cases) {
    TebConfig c;
    k.spoil(c);
    ASSERT_TRUE(validate(c)) << k.field;
    EXPECT_STREQ(validate(c).field, k.field);
    TebPlanner p(c);
    EXPECT_STREQ(p.config_error(), k.field);
    TebInput in;
    in.velocity.v_mps = 0.3f;
    in.path = path.data();
    in.path_size = path.size();
    const TebOutput o = p.step(in, s.field);
    EXPECT_EQ(o.stop, TebStop::kInvalidConfig);
    EXPECT_EQ(o.command.v_mps, 0.0f);
    EXPECT_EQ(o.command.omega_radps, 0.0f);
  }
}

TEST(TebPlanner, InvalidInputStopsWithZeroCommand) {
  const FreeScene s;
  auto path = line_path(0, 0, 4, 0);
  TebPlanner p{TebConfig{}};
  auto good = [&]() {
    TebInput in;
    in.velocity.v_mps = 0.3f;  // moving: the stop is still v = ω = 0
    in.velocity.omega_radps = 0.2f;
    in.path = path.data();
    in.path_size = path.size();
    return in;
  };
  ASSERT_EQ(p.step(good(), s.field).stop, TebStop::kNone);
  auto expect_refused = [&](const TebInput& in, const map::Grid<float>& field) {
    const TebOutput o = p.step(in, field);
    EXPECT_EQ(o.stop, TebStop::kInvalidInput);
    EXPECT_EQ(o.command.v_mps, 0.0f);
    EXPECT_EQ(o.command.omega_radps, 0.0f);
  };
  TebInput in = good();
  in.pose.x_m = NAN;
  expect_refused(in, s.field);
  in = good();
  in.pose.yaw_rad = INFINITY;
  expect_refused(in, s.field);
  in = good();
  in.velocity.v_mps = NAN;
  expect_refused(in, s.field);
  in = good();
  in.path_size = 0;
  expect_refused(in, s.field);
  in = good();
  in.path = nullptr;
  expect_refused(in, s.field);
  in = good();
  in.has_goal_yaw = true;
  in.goal_yaw_rad = NAN;
  expect_refused(in, s.field);
  path[40].y() = NAN;
  expect_refused(good(), s.field);
  path[40].y() = 0.0f;
  const map::Grid<float> empty;
  expect_refused(good(), empty);
  // And it recovers once the input is good again.
  EXPECT_EQ(p.step(good(), s.field).stop, TebStop::kNone);
}

TEST(TebPlanner, HundredCyclesAllocateNothing) {
  map::StateGrid state;
  free_map(8.0f, 4.0f, -2.0f, -2.0f, &state);
  map::Grid<float> before, after;
  clearance_from(state, &before);
  fill_disc(&state, 2.0f, 0.0f, 0.2f);
  clearance_from(state, &after);
  const auto path = line_path(0, 0, 4, 0);
  TebPlanner planner{TebConfig{}};
  Pose2 pose;
  Twist2 vel;
  int detours = 0;
  hal::alloc_guard::Scope scope;
  for (int k = 0; k < 100; ++k) {
    TebInput in;
    in.pose = pose;
    in.velocity = vel;
    in.path = path.data();
    in.path_size = path.size();
    const TebOutput o = planner.step(in, k < 30 ? before : after);  // rebuild, warm start, detour
    detours += o.diagnostics.detour_poses > 0 ? 1 : 0;
    vel = o.command;
    pose.x_m += vel.v_mps * std::cos(pose.yaw_rad) * 0.1f;
    pose.y_m += vel.v_mps * std::sin(pose.yaw_rad) * 0.1f;
    pose.yaw_rad += vel.omega_radps * 0.1f;
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(detours, 0);  // the detour path ran inside the guarded cycles
}

TEST(TebOptimizer, IterationsLowerTheCostOfADisturbedBandAndTermsAddUp) {
  const FreeScene s;
  TebConfig c;
  c.iterations = 40;  // a band far from its optimum: the damping starts small and grows
  TebOptimizer opt;
  opt.reserve_at_init(c);
  std::vector<TebPathPoint> path;
  for (int k = 0; k <= 40; ++k) path.push_back({0.05 * k, 0.0, 0.05 * k});
  TebProblem p;
  p.clearance = &s.field;
  p.path = path.data();
  p.path_size = path.size();
  p.end_x_m = 2.0;
  FixedVector<Pose2d> band(c.capacity);
  for (int k = 0; k <= 20; ++k) band.push_back({0.1 * k, k == 0 || k == 20 ? 0.0 : 0.15 * std::sin(0.9 * k), 0.0});
  TebCostTerms before;
  const double f0 = opt.cost(p, band, &before);
  EXPECT_NEAR(before.total(), f0, 1e-12);
  EXPECT_GT(before.path, 0.0);
  EXPECT_GT(before.kinematics, 0.0);  // headings along x, chords zig-zagging
  const TebSolveResult r = opt.optimize(p, band);
  EXPECT_LE(r.iterations, c.iterations);
  EXPECT_NEAR(r.initial_cost, f0, 1e-9);
  EXPECT_LT(r.final_cost, 0.01 * f0);
  EXPECT_NEAR(opt.cost(p, band), r.final_cost, 1e-9);
  EXPECT_EQ(band[0].y_m, 0.0);  // pose 0 (the robot) is not a variable
  for (const Pose2d& q : band) EXPECT_LT(std::fabs(q.y_m), 0.05);  // pulled onto the path
}

TEST(TebBandedCholesky, SolvesABandedSystemLikeADenseSolver) {
  const std::size_t n = 30, b = 8;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = (i > b ? i - b : 0); j <= i; ++j) {
      const double v = i == j ? 20.0 + static_cast<double>(i % 3) : std::sin(static_cast<double>(3 * i + j));
      a(i, j) = v;
      a(j, i) = v;
    }
  }
  Eigen::VectorXd rhs(n);
  for (std::size_t i = 0; i < n; ++i) rhs(i) = std::cos(static_cast<double>(i));
  BandedCholesky ch;
  ch.reserve_at_init(40, b);
  ch.clear(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = (i > b ? i - b : 0); j <= i; ++j) ch.lower(i, j) = a(i, j);
  }
  ASSERT_TRUE(ch.factor());
  std::vector<double> x(n);
  ch.solve(rhs.data(), x.data());
  const Eigen::VectorXd ref = a.ldlt().solve(rhs);
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(x[i], ref(static_cast<Eigen::Index>(i)), 1e-10);
}

TEST(TebBandedCholesky, RefusesAMatrixThatIsNotPositiveDefinite) {
  BandedCholesky ch;
  ch.reserve_at_init(3, 1);
  ch.clear(2);
  ch.lower(0, 0) = 1.0;
  ch.lower(1, 0) = 2.0;  // [[1, 2], [2, 1]]: eigenvalues 3 and -1
  ch.lower(1, 1) = 1.0;
  EXPECT_FALSE(ch.factor());
}

}  // namespace
}  // namespace stereonav::plan
