// Waypoint resampling, advancing and stray / blockage checks.
#include "stereonav/algo/plan/waypoints.h"

#include "stereonav/algo/plan/geometry2d.h"

#include <cmath>

namespace stereonav::plan {
namespace {

float point_segment_m(float px, float py, Point2 a, Point2 b) {
  return geometry2d::point_segment_distance(px, py, a.x_m, a.y_m, b.x_m, b.y_m);
}

bool positive(float v) { return std::isfinite(v) && v > 0.0f; }

}  // namespace

const char* to_string(WaypointEvent e) {
  switch (e) {
    case WaypointEvent::kNone: return "none";
    case WaypointEvent::kAdvanced: return "advanced";
    case WaypointEvent::kGoalReached: return "goal_reached";
    case WaypointEvent::kStrayed: return "strayed";
    case WaypointEvent::kNoPath: return "no_path";
  }
  return "unknown";
}

ConfigError validate(const WaypointConfig& c) {
  if (c.window < 2 || c.window > 4096) return "window";
  if (!positive(c.spacing_m) || c.spacing_m > 100.0f) return "spacing_m";
  if (!positive(c.tolerance_m) || c.tolerance_m > 10.0f) return "tolerance_m";
  if (!positive(c.stray_m) || c.stray_m > 100.0f || c.stray_m <= c.tolerance_m) return "stray_m";
  return nullptr;
}

WaypointTracker::WaypointTracker(const WaypointConfig& c, std::size_t max_points) : config_(c) {
  points_.reserve_at_init(max_points);
}

void WaypointTracker::clear() {
  points_.clear();
  next_ = 0;
  reaches_goal_ = false;
}

Status WaypointTracker::set_path(const FixedVector<Point2>& v, bool reaches_goal) {
  clear();
  if (v.empty() || validate(config_)) return Status::kInvalidArgument;
  // The start is where the robot is: waypoints begin after it.
  for (std::size_t k = 1; k < v.size(); ++k) {
    const Point2 a = v[k - 1], b = v[k];
    const float len = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    const int pieces = static_cast<int>(std::ceil(len / config_.spacing_m));
    for (int q = 1; q <= pieces; ++q) {
      const float t = static_cast<float>(q) / static_cast<float>(pieces);
      const Point2 p = q == pieces ? b : Point2{a.x_m + t * (b.x_m - a.x_m), a.y_m + t * (b.y_m - a.y_m)};
      if (points_.push_back(p) != Status::kOk) {
        clear();
        return Status::kCapacityExceeded;
      }
    }
  }
  if (points_.empty() && points_.push_back(v[0]) != Status::kOk) return Status::kCapacityExceeded;
  // Keep the start as the leg's origin for the first stray check.
  start_ = v[0];
  reaches_goal_ = reaches_goal;
  return Status::kOk;
}

std::size_t WaypointTracker::window_size() const {
  const std::size_t left = points_.size() - next_;
  const std::size_t n = static_cast<std::size_t>(config_.window);
  return left < n ? left : n;
}

float WaypointTracker::distance_to_leg(float x_m, float y_m) const {
  if (points_.empty()) return INFINITY;
  if (next_ >= points_.size()) {
    const Point2 e = points_[points_.size() - 1];
    return std::hypot(x_m - e.x_m, y_m - e.y_m);
  }
  const Point2 a = next_ == 0 ? start_ : points_[next_ - 1];
  return point_segment_m(x_m, y_m, a, points_[next_]);
}

WaypointEvent WaypointTracker::update(const Pose2& robot) {
  if (points_.empty()) return WaypointEvent::kNoPath;
  const float r = config_.tolerance_m;
  // Reaching any waypoint in the window (a cut corner included) passes everything before it; so
  // does passing one sideways: being beyond it along the next leg, and near that leg.
  std::size_t reached = next_;
  const std::size_t end = next_ + window_size();
  for (std::size_t k = next_; k < end; ++k) {
    const Point2 p = points_[k];
    if (std::hypot(robot.x_m - p.x_m, robot.y_m - p.y_m) <= r) {
      reached = k + 1;
    } else if (k + 1 < points_.size()) {
      const Point2 q = points_[k + 1];
      const float along = (robot.x_m - p.x_m) * (q.x_m - p.x_m) + (robot.y_m - p.y_m) * (q.y_m - p.y_m);
      if (along > 0.0f && point_segment_m(robot.x_m, robot.y_m, p, q) <= config_.stray_m) reached = k + 1;
    }
  }
  const bool advanced = reached != next_;
  next_ = reached;
  if (next_ >= points_.size()) return reaches_goal_ ? WaypointEvent::kGoalReached : WaypointEvent::kAdvanced;
  if (distance_to_leg(robot.x_m, robot.y_m) > config_.stray_m) return WaypointEvent::kStrayed;
  return advanced ? WaypointEvent::kAdvanced : WaypointEvent::kNone;
}

bool WaypointTracker::blocked_ahead(const Costmap& cm) const {
  if (points_.empty()) return false;
  const float need = cm.lethal_radius_m() - kClearanceToleranceM;
  if (next_ >= points_.size()) {
    // Within the tolerance of the stop point the band still drives to it: it must stay clear (a
    // box that appeared beside it; `stereonav soak` found the robot driving into one).
    const Point2 e = points_[points_.size() - 1];
    return cm.segment_clearance_m(e.x_m, e.y_m, e.x_m, e.y_m, need) < need;
  }
  // The first leg from the start is not checked: it may begin inside the inflation (an escape).
  std::size_t k = next_ == 0 ? 1 : next_;
  Point2 a = points_[k - 1];
  for (; k < points_.size(); ++k) {
    const Point2 b = points_[k];
    if (cm.segment_clearance_m(a.x_m, a.y_m, b.x_m, b.y_m, need) < need) return true;
    a = b;
  }
  return false;
}

}  // namespace stereonav::plan
