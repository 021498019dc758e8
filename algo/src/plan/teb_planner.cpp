// One TEB control cycle: input checks, goal latch, local path window, band warm start or rebuild
// (teb_band.cpp), detours and the feasibility check (teb_detour.cpp), the LM solve, the command
// within the limits, the stuck window.
#include "stereonav/algo/plan/teb_planner.h"

#include <cmath>

namespace stereonav::plan {

const char* to_string(TebStop s) {
  switch (s) {
    case TebStop::kNone: return "none";
    case TebStop::kGoalReached: return "goal_reached";
    case TebStop::kNoFeasibleBand: return "no_feasible_band";
    case TebStop::kInvalidInput: return "invalid_input";
    case TebStop::kInvalidConfig: return "invalid_config";
    case TebStop::kStuck: return "stuck";
  }
  return "unknown";
}

TebPlanner::TebPlanner(const TebConfig& c) : config_(c), config_error_(validate(c).field) {
  if (config_error_ != nullptr) return;
  optimizer_.reserve_at_init(c);
  band_.reserve_at_init(c.capacity);
  scratch_.reserve_at_init(c.capacity);
  times_.reserve_at_init(c.capacity);
  window_.reserve_at_init(c.path_capacity);
}

void TebPlanner::reset() {
  band_.clear();
  blocked_ = false;
  feasible_streak_ = 0;
  goal_latched_ = false;
  stuck_latched_ = false;
  stuck_window_open_ = false;
}

Pose2 TebPlanner::band_pose(std::size_t i) const {
  Pose2 p;
  p.x_m = static_cast<float>(band_[i].x_m);
  p.y_m = static_cast<float>(band_[i].y_m);
  p.yaw_rad = static_cast<float>(wrap_angle(band_[i].yaw_rad));
  return p;
}

bool TebPlanner::input_valid(const TebInput& in, const map::Grid<float>& clearance) const {
  if (!std::isfinite(in.pose.x_m) || !std::isfinite(in.pose.y_m) || !std::isfinite(in.pose.yaw_rad)) return false;
  if (!std::isfinite(in.velocity.v_mps) || !std::isfinite(in.velocity.omega_radps)) return false;
  if (in.path == nullptr || in.path_size == 0) return false;
  if (in.has_goal_yaw && !std::isfinite(in.goal_yaw_rad)) return false;
  const map::GridGeometry& g = clearance.geometry();
  return g.valid() && clearance.size() == g.cell_count() && std::isfinite(g.origin_x_m) &&
         std::isfinite(g.origin_y_m) && std::isfinite(g.origin_yaw_rad);
}

// The window starts at the robot's projection on the path (the nearest point of the whole
// path) and follows it for horizon_m, or a little further when the point there is closer than
// radius + margin to an obstacle: the band's end is held hard, and held inside an obstacle's
// reach it folds the poses before it. False when a path point read is not finite.
bool TebPlanner::build_window(const TebInput& in, const map::Grid<float>& clearance, TebDiagnostics& d) {
  const ClearanceField field(clearance);
  const double thr = static_cast<double>(config_.robot_radius_m) + config_.clearance_margin_m;
  auto free_end = [&](double x, double y) { return !field.inside(x, y) || field.at(x, y) >= thr; };
  const double extend_max = 2.0 * static_cast<double>(config_.detour_max_m) + config_.robot_radius_m;
  const double extend_step = field.resolution_m();
  window_.clear();
  const Eigen::Vector2f* p = in.path;
  const std::size_t m = in.path_size;
  const double rx = in.pose.x_m, ry = in.pose.y_m;
  for (std::size_t j = 0; j < m; ++j) {
    if (!std::isfinite(p[j].x()) || !std::isfinite(p[j].y())) return false;
  }
  double px = p[0].x(), py = p[0].y();
  std::size_t next = 1;  // first path point after the projection
  if (m == 1) {
    // One point: the straight line from the robot to it.
    px = rx;
    py = ry;
    next = 0;
  } else {
    double best = 1e300;
    for (std::size_t j = 0; j + 1 < m; ++j) {
      const double ax = p[j].x(), ay = p[j].y();
      const double sx = p[j + 1].x() - ax, sy = p[j + 1].y() - ay;
      const double len2 = sx * sx + sy * sy;
      const double t = len2 > 1e-18 ? clampd(((rx - ax) * sx + (ry - ay) * sy) / len2, 0.0, 1.0) : 0.0;
      const double qx = ax + t * sx, qy = ay + t * sy;
      const double dd = (rx - qx) * (rx - qx) + (ry - qy) * (ry - qy);
      if (dd < best) {
        best = dd;
        px = qx;
        py = qy;
        next = j + 1;
      }
    }
  }
  double horizon = static_cast<double>(config_.horizon_m);
  TebPathPoint w;
  w.x_m = px;
  w.y_m = py;
  w.s_m = 0.0;
  window_.push_back(w);
  bool reached_end = true;
  for (std::size_t j = next; j < m; ++j) {
    const TebPathPoint& last = window_[window_.size() - 1];
    const double qx = p[j].x(), qy = p[j].y();
    const double ds = std::hypot(qx - last.x_m, qy - last.y_m);
    if (ds < 1e-9) continue;
    bool cut = false;
    while (last.s_m + ds >= horizon) {
      const double f = (horizon - last.s_m) / ds;
      TebPathPoint e;
      e.x_m = last.x_m + f * (qx - last.x_m);
      e.y_m = last.y_m + f * (qy - last.y_m);
      e.s_m = horizon;
      if (!free_end(e.x_m, e.y_m) && horizon < config_.horizon_m + extend_max) {
        horizon += extend_step;
        continue;
      }
      if (window_.full()) window_[window_.size() - 1] = e; else window_.push_back(e);
      reached_end = j + 1 == m && f >= 1.0 - 1e-9;
      cut = true;
      break;
    }
    if (cut) break;
    if (window_.full()) {
      d.path_points_dropped = static_cast<std::uint32_t>(m - j);
      reached_end = false;
      break;
    }
    TebPathPoint e;
    e.x_m = qx;
    e.y_m = qy;
    e.s_m = last.s_m + ds;
    window_.push_back(e);
  }
  const std::size_t k = window_.size();
  end_x_ = window_[k - 1].x_m;
  end_y_ = window_[k - 1].y_m;
  end_is_goal_ = reached_end && in.path_ends_at_goal;
  tie_end_yaw_ = end_is_goal_ && in.has_goal_yaw;
  if (tie_end_yaw_) {
    end_yaw_ = in.goal_yaw_rad;
  } else if (k >= 2) {
    end_yaw_ = std::atan2(window_[k - 1].y_m - window_[k - 2].y_m, window_[k - 1].x_m - window_[k - 2].x_m);
  } else {
    end_yaw_ = in.pose.yaw_rad;
  }
  return true;
}

// The stuck window: how long the robot has stayed within stuck_distance_m of one spot. After
// stuck_time_s it is stuck unless it was cleanly blocked: a robot that, once it reported
// kNoFeasibleBand, kept reporting it is blocked and says so; one that never reported it (wheels
// spinning, a band that waits) or drove again after it (trying and stopping on the spot) is
// stuck. True once latched.
bool TebPlanner::update_stuck(double x, double y, bool driving) {
  if (!stuck_window_open_ || std::hypot(x - stuck_x_, y - stuck_y_) >= config_.stuck_distance_m) {
    stuck_window_open_ = true;
    stuck_x_ = x;
    stuck_y_ = y;
    stuck_elapsed_s_ = 0.0;
    stuck_blocked_seen_ = !driving;
    stuck_dithered_ = false;
    return false;
  }
  stuck_elapsed_s_ += config_.control_period_s;
  if (!driving) stuck_blocked_seen_ = true;
  if (driving && stuck_blocked_seen_) stuck_dithered_ = true;
  if (stuck_elapsed_s_ >= config_.stuck_time_s && (stuck_dithered_ || !stuck_blocked_seen_)) stuck_latched_ = true;
  return stuck_latched_;
}

Twist2 TebPlanner::limit(const Twist2& want, const Twist2& current) const {
  const float dv = config_.acc_lin_mps2 * config_.control_period_s;
  const float dw = config_.acc_ang_radps2 * config_.control_period_s;
  Twist2 out;
  float v = want.v_mps, w = want.omega_radps;
  v = v < current.v_mps - dv ? current.v_mps - dv : (v > current.v_mps + dv ? current.v_mps + dv : v);
  w = w < current.omega_radps - dw ? current.omega_radps - dw : (w > current.omega_radps + dw ? current.omega_radps + dw : w);
  // The velocity limits win over the acceleration window (odometry above a limit is braked).
  v = v < -config_.v_max_backward_mps ? -config_.v_max_backward_mps : (v > config_.v_max_mps ? config_.v_max_mps : v);
  w = w < -config_.omega_max_radps ? -config_.omega_max_radps : (w > config_.omega_max_radps ? config_.omega_max_radps : w);
  out.v_mps = v;
  out.omega_radps = w;
  return out;
}

Twist2 TebPlanner::brake(const Twist2& current) const { return limit(Twist2{}, current); }

TebOutput TebPlanner::step(const TebInput& in, const map::Grid<float>& clearance) {
  TebOutput out;
  TebDiagnostics& d = out.diagnostics;
  if (config_error_ != nullptr) {
    out.stop = TebStop::kInvalidConfig;
    return out;
  }
  if (!input_valid(in, clearance) || !build_window(in, clearance, d)) {
    out.stop = TebStop::kInvalidInput;
    d.band_size = static_cast<std::uint32_t>(band_.size());
    return out;
  }
  const Twist2 current = in.velocity;
  const double tol = config_.goal_tolerance_m;
  const double rx = in.pose.x_m, ry = in.pose.y_m;
  auto stop_with = [&](TebStop reason) {
    out.stop = reason;
    out.command = brake(current);
    d.band_size = static_cast<std::uint32_t>(band_.size());
    // A blocked robot stays in the stuck window (see update_stuck); any other stop ends it.
    if (reason == TebStop::kNoFeasibleBand) {
      if (update_stuck(rx, ry, false)) {
        out.stop = TebStop::kStuck;
        blocked_ = false;
      }
    } else {
      stuck_window_open_ = false;
    }
    return out;
  };

  if (stuck_latched_) return stop_with(TebStop::kStuck);

  // Goal: latched once reached, so the robot does not hunt around the goal point; a goal that
  // moves, or a robot pushed well away, re-arms it.
  const double gx = in.path[in.path_size - 1].x(), gy = in.path[in.path_size - 1].y();
  const double goal_dist = std::hypot(gx - rx, gy - ry);
  if (in.path_ends_at_goal) {
    if (goal_latched_ && (std::hypot(gx - latched_x_, gy - latched_y_) > tol || goal_dist > 3.0 * tol)) {
      goal_latched_ = false;
      band_.clear();
    }
    if (goal_latched_) return stop_with(TebStop::kGoalReached);
    if (goal_dist <= tol) {
      const double yaw_err = in.has_goal_yaw ? wrap_angle(in.goal_yaw_rad - in.pose.yaw_rad) : 0.0;
      if (std::fabs(yaw_err) <= config_.goal_yaw_tolerance_rad) {
        goal_latched_ = true;
        latched_x_ = gx;
        latched_y_ = gy;
        band_.clear();
        return stop_with(TebStop::kGoalReached);
      }
      // At the goal position: turn in place, slowing so the turn ends on the goal yaw.
      Twist2 want;
      const double w = std::fmin(static_cast<double>(config_.omega_max_radps),
                                 std::sqrt(2.0 * config_.acc_ang_radps2 * std::fabs(yaw_err)));
      want.omega_radps = static_cast<float>(yaw_err > 0.0 ? w : -w);
      out.command = limit(want, current);
      d.turning_to_goal_yaw = true;
      stuck_window_open_ = false;
      band_.clear();
      return out;
    }
  } else {
    goal_latched_ = false;
  }

  // Band: warm start unless the end moved a lot (a new path / goal) or the robot left the band.
  bool rebuild = band_.size() < 2 ||
                 std::hypot(band_[band_.size() - 1].x_m - end_x_, band_[band_.size() - 1].y_m - end_y_) >
                     config_.reinit_distance_m;
  if (!rebuild && !shift_band(in)) rebuild = true;
  if (!rebuild && knotted()) rebuild = true;
  if (rebuild) {
    init_band(in);
    d.reinitialised = true;
  } else {
    Pose2d& e = band_[band_.size() - 1];
    e.x_m = end_x_;
    e.y_m = end_y_;
    // A horizon end moves along the path every cycle: its heading follows the path there, or
    // a free end heading drifts as the end moves and the last segments end up driven backwards.
    if (tie_end_yaw_ || !end_is_goal_) e.yaw_rad += wrap_angle(end_yaw_ - e.yaw_rad);
    unwind_turns();
  }
  TebProblem p;
  p.clearance = &clearance;
  p.path = window_.data();
  p.path_size = window_.size();
  p.end_x_m = end_x_;
  p.end_y_m = end_y_;
  p.end_yaw_rad = end_yaw_;
  p.end_yaw_weight = tie_end_yaw_ ? config_.weights.goal : (end_is_goal_ ? 0.0f : config_.weights.path);
  p.end_is_goal = end_is_goal_;
  {
    const ClearanceField field(clearance);
    p.end_clearance_m = field.inside(end_x_, end_y_) ? field.at(end_x_, end_y_) : 1e9;
  }
  p.path_join_m = std::fmax(0.5, 3.0 * std::hypot(window_[0].x_m - rx, window_[0].y_m - ry));
  p.v_start_mps = current.v_mps;
  p.omega_start_radps = current.omega_radps;
  d.detour_poses = seed_detours(clearance, p);
  if (!rebuild) {
    // A band with more poses than its motion needs plans to wait somewhere: with ΔT fixed that
    // is a fixed point (the robot waits, the band shifts by nothing), so re-time it at once.
    // After the detours, so a longer way around gets its poses now.
    const std::size_t want = desired_size(in);
    if (want != band_.size()) resize_band(want);
  }

  const TebSolveResult res = optimizer_.optimize(p, band_);
  unwind_turns();  // the solve may have wound a turn up again; the command comes from this band
  d.iterations = res.iterations;
  d.initial_cost = static_cast<float>(res.initial_cost);
  d.final_cost = static_cast<float>(res.final_cost);
  d.final_terms = res.final_terms;
  d.band_size = static_cast<std::uint32_t>(band_.size());
  {
    const ClearanceField field(clearance);
    double mc = 1e30;
    for (const Pose2d& q : band_) {
      const double c = field.inside(q.x_m, q.y_m) ? field.at(q.x_m, q.y_m) : 0.0;
      mc = c < mc ? c : mc;
    }
    d.min_clearance_m = static_cast<float>(mc);
  }

  // Once stopped, a band that is feasible again must stay so for resume_cycles cycles: a band
  // rebuilt against a blockage is sometimes feasible for a single cycle, and driving on for that
  // one cycle would make the robot creep into the blockage.
  if (!feasible(clearance, &d.first_collision_pose)) {
    blocked_ = true;
    feasible_streak_ = 0;
    return stop_with(TebStop::kNoFeasibleBand);
  }
  if (blocked_ && ++feasible_streak_ < config_.resume_cycles) return stop_with(TebStop::kNoFeasibleBand);

  // The command is the band's first segment: its signed chord speed and its turn, over ΔT.
  const Pose2d& q0 = band_[0];
  const Pose2d& q1 = band_[1];
  const double dx = q1.x_m - q0.x_m, dy = q1.y_m - q0.y_m;
  const double along = std::cos(q0.yaw_rad) * dx + std::sin(q0.yaw_rad) * dy;
  const double v = (along < 0.0 ? -1.0 : 1.0) * std::hypot(dx, dy) / config_.dt_s;
  const double w = wrap_angle(q1.yaw_rad - q0.yaw_rad) / config_.dt_s;
  Twist2 want;
  want.v_mps = static_cast<float>(v);
  want.omega_radps = static_cast<float>(w);
  blocked_ = false;
  out.command = limit(want, current);
  // The commanded motion itself must be able to stop clear; slower if not, else brake.
  if (!stop_path_clear(in.pose, out.command, clearance)) {
    bool found = false;
    for (float scale : {0.5f, 0.25f, 0.0f}) {
      Twist2 slower = want;
      slower.v_mps = want.v_mps * scale;
      const Twist2 c = limit(slower, current);
      if (stop_path_clear(in.pose, c, clearance)) {
        out.command = c;
        found = true;
        break;
      }
    }
    if (!found) {
      d.first_collision_pose = 0;
      blocked_ = true;
      feasible_streak_ = 0;
      return stop_with(TebStop::kNoFeasibleBand);
    }
  }

  if (update_stuck(rx, ry, true)) return stop_with(TebStop::kStuck);
  return out;
}

}  // namespace stereonav::plan
