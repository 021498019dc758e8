// One navigation cycle: costmap refresh, replanning triggers, waypoint advance, local planner.
#include "stereonav/algo/plan/navigator.h"

#include <cmath>

namespace stereonav::plan {

const char* to_string(ReplanReason r) {
  switch (r) {
    case ReplanReason::kNone: return "none";
    case ReplanReason::kNewGoal: return "new_goal";
    case ReplanReason::kStrayed: return "strayed";
    case ReplanReason::kBlockedAhead: return "blocked_ahead";
    case ReplanReason::kLocalBlocked: return "local_blocked";
    case ReplanReason::kGoalRecheck: return "goal_recheck";
  }
  return "unknown";
}

const char* to_string(NavStage s) {
  switch (s) {
    case NavStage::kCostmap: return "costmap";
    case NavStage::kGlobal: return "plan";
    case NavStage::kLocal: return "local";
    case NavStage::kCount: break;
  }
  return "unknown";
}

ConfigError validate(const NavigatorConfig& c) {
  if (const ConfigError e = validate(c.inflation)) return in_section("inflation", e);
  if (const ConfigError e = validate(c.global)) return in_section("global", e);
  if (const ConfigError e = validate(c.waypoints)) return in_section("waypoints", e);
  if (const ConfigError e = validate(c.teb)) return in_section("teb", e);
  if (c.max_path_points < 2) return "max_path_points";
  return nullptr;
}

namespace {
struct ScopedNav {
  ScopedNav(NavTimer* t, NavStage s) : timer(t), stage(s) {
    if (timer != nullptr) timer->nav_begin(stage);
  }
  ~ScopedNav() {
    if (timer != nullptr) timer->nav_end(stage);
  }
  ScopedNav(const ScopedNav&) = delete;
  ScopedNav& operator=(const ScopedNav&) = delete;
  NavTimer* timer;
  NavStage stage;
};

// The TEB keeps at most path_capacity points of its input: copying more each cycle would be waste.
std::size_t local_path_capacity(const NavigatorConfig& c) {
  const std::size_t a = c.teb.path_capacity, b = std::size_t{c.max_path_points} + 1;
  return a < b ? a : b;
}
}  // namespace

Navigator::Navigator(int max_width, int max_height, const NavigatorConfig& c)
    : config_(c),
      costmap_(max_width, max_height),
      planner_(max_width, max_height, c.global),
      tracker_(c.waypoints, c.max_path_points),
      teb_(c.teb),
      local_path_(new Eigen::Vector2f[local_path_capacity(c)]),
      local_capacity_(local_path_capacity(c)) {}

void Navigator::set_goal(Point2 goal) {
  goal_ = goal;
  has_goal_ = true;
  pending_ = ReplanReason::kNewGoal;
  arrived_ = false;
  rechecked_ = false;
  replans_ = 0;
  tracker_.clear();
  teb_.reset();
}

void Navigator::clear_goal() {
  has_goal_ = false;
  pending_ = ReplanReason::kNone;
  tracker_.clear();
  teb_.reset();
}

bool Navigator::replan(const Pose2& pose, NavigatorStatus* s, NavTimer* timer) {
  PlanResult r;
  Status st;
  {
    ScopedNav t(timer, NavStage::kGlobal);
    st = planner_.plan(costmap_, {pose.x_m, pose.y_m}, goal_, &r);
  }
  outcome_ = r.outcome;
  ++replans_;
  pending_ = ReplanReason::kNone;
  map_changed_since_plan_ = false;
  if (st != Status::kOk || !r.has_path || tracker_.set_path(planner_.path(), r.reachable) != Status::kOk) {
    tracker_.clear();
    reachable_ = false;
    s->has_path = false;
    return false;
  }
  reachable_ = r.reachable;
  if (reachable_) rechecked_ = false;  // a later arrival short of it may recheck again
  return true;
}

NavigatorStatus Navigator::step(const map::StateGrid& states, bool map_changed, const Pose2& pose,
                                const Twist2& velocity, const std::uint8_t* stale, NavTimer* timer) {
  NavigatorStatus s;
  if (map_changed || !costmap_ready_) {
    ScopedNav t(timer, NavStage::kCostmap);
    const Point2 at{pose.x_m, pose.y_m};
    costmap_ready_ = costmap_.build(states, config_.inflation, std::isfinite(pose.x_m) && std::isfinite(pose.y_m) ? &at : nullptr, stale) == Status::kOk;
  }
  if (!has_goal_ || !costmap_ready_ || !std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) ||
      !std::isfinite(pose.yaw_rad)) {
    s.replans = replans_;
    return s;  // nothing to do, or nothing safe to do: stand still
  }
  if (map_changed) map_changed_since_plan_ = true;
  ReplanReason why = pending_;
  // (Arrived: standing still, nothing to regenerate for.)
  if (why == ReplanReason::kNone && map_changed && !arrived_ && tracker_.blocked_ahead(costmap_)) why = ReplanReason::kBlockedAhead;
  if (why == ReplanReason::kNone && !arrived_) {
    s.waypoint_event = tracker_.update(pose);
    if (s.waypoint_event == WaypointEvent::kStrayed) why = ReplanReason::kStrayed;
  }
  if (why != ReplanReason::kNone) {
    s.replanned = why;
    if (!replan(pose, &s, timer)) {
      s.plan_outcome = outcome_;
      s.replans = replans_;
      return s;  // no path: stopped
    }
    s.waypoint_event = tracker_.update(pose);
  }
  s.has_path = tracker_.size() > 0;
  s.reachable = reachable_;
  s.plan_outcome = outcome_;
  s.replans = replans_;

  // The local planner follows the waypoints from the next unreached one; the last waypoint is a
  // stop point either way (the goal, or the closest reachable point).
  const std::size_t first = tracker_.done() ? tracker_.size() - 1 : tracker_.next_index();
  std::size_t n = 0;
  for (std::size_t k = first; k < tracker_.size() && n < local_capacity_; ++k) {
    local_path_[n++] = {tracker_[k].x_m, tracker_[k].y_m};
  }
  TebInput in;
  in.pose = pose;
  in.velocity = velocity;
  in.path = local_path_.get();
  in.path_size = n;
  in.path_ends_at_goal = first + n == tracker_.size();  // false when the copy stopped short
  TebOutput out;
  {
    ScopedNav t(timer, NavStage::kLocal);
    out = teb_.step(in, costmap_.clearance_m());
  }
  s.local_stop = out.stop;
  s.command = out.command;
  // The band holds the robot off a closest-reachable point inside its clearance margin only if the
  // TEB cannot settle there; standing within the waypoint tolerance of it and stuck is arrival.
  const bool at_end = tracker_.done() && (out.stop == TebStop::kGoalReached || (out.stop == TebStop::kStuck && !reachable_));
  if (at_end && !reachable_ && map_changed_since_plan_ && !rechecked_) {
    // Short of an unreachable goal, with a map that changed since the plan (a wrong obstacle since
    // cleared, unseen space since seen): plan once more before calling this the end.
    pending_ = ReplanReason::kGoalRecheck;
    rechecked_ = true;
  } else if (at_end) {
    arrived_ = true;
  }
  s.goal_reached = arrived_;
  if (out.stop == TebStop::kNoFeasibleBand || (out.stop == TebStop::kStuck && !arrived_)) {
    // The band cannot pass (or made no progress): the map may have closed the path without the
    // caller flagging it, or the band wandered; regenerate the path from here next cycle and
    // rebuild the band. The robot stands still meanwhile.
    pending_ = ReplanReason::kLocalBlocked;
    teb_.reset();
  }
  return s;
}

}  // namespace stereonav::plan
