// The global path as waypoints (paper eq. 11-12): points P_i with a tolerance radius r, at most
// `spacing_m` apart and including every vertex of the planned straight segments, of which the
// local planner sees a window of n at a time. A waypoint is advanced when reached; the tracker
// says when the robot has strayed from the path or the map has closed it, so the caller replans.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"

namespace stereonav::plan {

struct WaypointConfig {
  int window = 16;            // n: waypoints handed to the local planner (eq. 12)
  float spacing_m = 0.5f;     // at most this far apart along the path
  float tolerance_m = 0.25f;  // r (eq. 11): a waypoint within r of the robot is reached
  float stray_m = 0.6f;       // farther than this from the current leg: the robot strayed
};
ConfigError validate(const WaypointConfig& c);

enum class WaypointEvent : std::uint8_t {
  kNone,
  kAdvanced,     // one or more waypoints were reached
  kGoalReached,  // the last waypoint of a path that reaches the goal was reached
  kStrayed,      // farther than stray_m from the current leg: regenerate
  kNoPath,       // nothing to follow
};
const char* to_string(WaypointEvent e);

class WaypointTracker {
 public:
  // Room for paths of up to max_points waypoints after resampling. Init-time only.
  WaypointTracker(const WaypointConfig& c, std::size_t max_points);

  // Resamples the planned vertices (start first). kCapacityExceeded when they do not fit (the
  // tracker is then empty: the robot has nothing to follow); kInvalidArgument for < 1 vertex.
  Status set_path(const FixedVector<Point2>& vertices, bool reaches_goal);
  void clear();

  // Advances past reached waypoints and checks the robot against the current leg.
  WaypointEvent update(const Pose2& robot);

  // True when a leg still ahead (once all are passed: the stop point, which the local planner still
  // drives to) now passes closer than the lethal radius to a blocked cell (a new obstacle on the
  // path): regenerate.
  bool blocked_ahead(const Costmap& cm) const;

  // The window Q: up to `window` waypoints from the next unreached one.
  const Point2* window() const { return points_.data() + next_; }
  std::size_t window_size() const;
  std::size_t next_index() const { return next_; }
  std::size_t size() const { return points_.size(); }
  const Point2& operator[](std::size_t k) const { return points_[k]; }
  bool reaches_goal() const { return reaches_goal_; }
  bool done() const { return next_ >= points_.size(); }
  // Distance (m) from p to the current leg (previous waypoint -> next one).
  float distance_to_leg(float x_m, float y_m) const;
  const WaypointConfig& config() const { return config_; }

 private:
  WaypointConfig config_;
  FixedVector<Point2> points_;
  Point2 start_;          // where the path began: the first leg's origin
  std::size_t next_ = 0;  // first unreached waypoint
  bool reaches_goal_ = false;
};

}  // namespace stereonav::plan
