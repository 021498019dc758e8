// The navigation loop of one control cycle: costmap from the current map, global path (replanned
// when the goal changes, the robot strays, or the map closes the path ahead), waypoints, and the
// TEB local planner's (v, omega). Fixed memory: everything is sized at construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/algo/plan/teb_planner.h"
#include "stereonav/algo/plan/waypoints.h"

namespace stereonav::plan {

struct NavigatorConfig {
  InflationConfig inflation;
  GlobalPlannerConfig global;
  WaypointConfig waypoints;
  TebConfig teb;
  std::uint32_t max_path_points = 16384;  // waypoints after resampling
};
ConfigError validate(const NavigatorConfig& c);

// kGoalRecheck: arriving at the closest reachable point of an unreachable goal after the map has
// changed since the plan: planned once more, so a goal the map has opened meanwhile is driven on to.
enum class ReplanReason : std::uint8_t { kNone, kNewGoal, kStrayed, kBlockedAhead, kLocalBlocked, kGoalRecheck };
const char* to_string(ReplanReason r);

struct NavigatorStatus {
  Twist2 command;               // zero unless driving
  bool goal_reached = false;    // at the goal (or at the closest reachable point when unreachable)
  bool has_path = false;
  bool reachable = false;       // the global path ends at the goal
  PlanOutcome plan_outcome = PlanOutcome::kInvalid;
  ReplanReason replanned = ReplanReason::kNone;  // why the path was regenerated this cycle
  WaypointEvent waypoint_event = WaypointEvent::kNoPath;
  TebStop local_stop = TebStop::kNone;
  std::uint32_t replans = 0;    // since set_goal
};

// The parts of one step() a caller may time (time is the caller's: algo has no clock).
enum class NavStage : std::uint8_t { kCostmap = 0, kGlobal, kLocal, kCount };
const char* to_string(NavStage s);
class NavTimer {
 public:
  virtual ~NavTimer() = default;
  virtual void nav_begin(NavStage s) = 0;
  virtual void nav_end(NavStage s) = 0;
};

class Navigator {
 public:
  // Buffers for maps up to max_width x max_height cells. Init-time only.
  Navigator(int max_width, int max_height, const NavigatorConfig& c);

  // A new goal (map frame): the next step() plans to it.
  void set_goal(Point2 goal);
  void clear_goal();

  // One control cycle. map_changed: `states` differs from the previous call's (rebuilds the
  // costmap and checks the path ahead). stale: the occupancy grid's stale cells (optional; see
  // Costmap::build). Allocates nothing.
  // `timer` (optional) is told when the costmap rebuild, the global search and the local planner
  // begin and end (only those that run this cycle).
  NavigatorStatus step(const map::StateGrid& states, bool map_changed, const Pose2& pose,
                       const Twist2& velocity, const std::uint8_t* stale = nullptr, NavTimer* timer = nullptr);

  const Costmap& costmap() const { return costmap_; }
  const GlobalPlanner& planner() const { return planner_; }
  const WaypointTracker& waypoints() const { return tracker_; }
  const TebPlanner& local() const { return teb_; }

 private:
  bool replan(const Pose2& pose, NavigatorStatus* s, NavTimer* timer);

  NavigatorConfig config_;
  Costmap costmap_;
  GlobalPlanner planner_;
  WaypointTracker tracker_;
  TebPlanner teb_;
  std::unique_ptr<Eigen::Vector2f[]> local_path_;  // the TEB's path input, sized at init
  std::size_t local_capacity_ = 0;
  Point2 goal_;
  ReplanReason pending_ = ReplanReason::kNone;  // replan at the next step, and why
  bool has_goal_ = false, costmap_ready_ = false, reachable_ = false, arrived_ = false;
  bool map_changed_since_plan_ = false, rechecked_ = false;  // kGoalRecheck: once per unreachable plan
  PlanOutcome outcome_ = PlanOutcome::kInvalid;
  std::uint32_t replans_ = 0;
};

}  // namespace stereonav::plan
