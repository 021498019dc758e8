// One TEB control cycle: input checks, goal latch, local path window, band warm start (time shift,
// re-anchor, resize) or rebuild, detour seeding, LM solve, feasibility check, (v, ω) within limits.
#include "stereonav/algo/plan/teb_planner.h"

#include <cmath>

#include "stereonav/algo/plan/teb_path.h"

namespace stereonav::plan {
namespace {

constexpr double kPi = 3.14159265358979323846;
// A heading error above this at band (re)build starts the band with a turn in place: arcing
// into a path behind the robot would need a loop (or reversing).
constexpr double kTurnInPlaceRad = kPi / 3.0;

double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

TebPose lerp(const TebPose& a, const TebPose& b, double f) {
  TebPose p;
  p.x_m = a.x_m + f * (b.x_m - a.x_m);
  p.y_m = a.y_m + f * (b.y_m - a.y_m);
  p.yaw_rad = a.yaw_rad + f * wrap_angle(b.yaw_rad - a.yaw_rad);
  return p;
}

// Shortest time to drive `d` metres from speed v0 at acceleration a and cruise speed vr, ending
// at rest when `stop` (trapezoid or triangle profile).
double min_drive_time_s(double d, double v0, double vr, double a, bool stop) {
  if (d <= 0.0) return 0.0;
  v0 = clampd(v0, 0.0, vr);
  const double d_acc = (vr * vr - v0 * v0) / (2.0 * a);
  const double d_dec = stop ? vr * vr / (2.0 * a) : 0.0;
  if (d >= d_acc + d_dec) return (vr - v0) / a + (stop ? vr / a : 0.0) + (d - d_acc - d_dec) / vr;
  if (!stop) return (std::sqrt(v0 * v0 + 2.0 * a * d) - v0) / a;
  if (v0 * v0 / (2.0 * a) >= d) return 2.0 * d / (v0 > 1e-9 ? v0 : 1e-9);
  const double vp = std::sqrt((2.0 * a * d + v0 * v0) / 2.0);
  return (vp - v0) / a + vp / a;
}

}  // namespace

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

TebPlanner::TebPlanner(const TebConfig& c) : config_(c), config_error_(validate(c)) {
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

map::Pose2 TebPlanner::band_pose(std::size_t i) const {
  map::Pose2 p;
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

// A fresh band: the robot, a turn in place when the path starts behind it, then poses along the
// path at cruise spacing, the robot's offset from the path blended out over the first stretch.
void TebPlanner::init_band(const TebInput& in) {
  band_.clear();
  const double dt = config_.dt_s;
  const double v_ref = static_cast<double>(config_.cruise_fraction) * config_.v_max_mps;
  const double w_ref = static_cast<double>(config_.cruise_fraction) * config_.omega_max_radps;
  const double length = window_[window_.size() - 1].s_m;
  const double ox = in.pose.x_m - window_[0].x_m, oy = in.pose.y_m - window_[0].y_m;
  const double blend = std::fmax(0.5, 3.0 * std::hypot(ox, oy));
  const std::size_t cap = config_.capacity;

  auto at_arc = [&](double s, std::size_t* hint, double* x, double* y) {
    std::size_t j = *hint;
    while (j + 2 < window_.size() && window_[j + 1].s_m < s) ++j;
    *hint = j;
    if (window_.size() == 1) {
      *x = window_[0].x_m;
      *y = window_[0].y_m;
      return;
    }
    const TebPathPoint& a = window_[j];
    const TebPathPoint& b = window_[j + 1];
    const double f = b.s_m > a.s_m ? clampd((s - a.s_m) / (b.s_m - a.s_m), 0.0, 1.0) : 1.0;
    *x = a.x_m + f * (b.x_m - a.x_m);
    *y = a.y_m + f * (b.y_m - a.y_m);
  };
  auto position = [&](std::size_t k, std::size_t np, std::size_t* hint, double* x, double* y) {
    const double s = length * static_cast<double>(k) / static_cast<double>(np);
    at_arc(s, hint, x, y);
    const double keep = s < blend ? 1.0 - s / blend : 0.0;
    if (k < np) {  // the end stays on the end target
      *x += keep * ox;
      *y += keep * oy;
    }
  };

  std::size_t np = static_cast<std::size_t>(std::ceil(length / (v_ref * dt)));
  np = np < 1 ? 1 : np;
  std::size_t hint = 0;
  double x1, y1;
  position(1, np, &hint, &x1, &y1);
  const double robot_yaw = in.pose.yaw_rad;
  const double chord_yaw = std::hypot(x1 - in.pose.x_m, y1 - in.pose.y_m) > 1e-6
                               ? std::atan2(y1 - in.pose.y_m, x1 - in.pose.x_m)
                               : robot_yaw;
  const double turn = wrap_angle(chord_yaw - robot_yaw);
  std::size_t nr = std::fabs(turn) > kTurnInPlaceRad ? static_cast<std::size_t>(std::ceil(std::fabs(turn) / (w_ref * dt))) : 0;
  if (nr + 2 > cap) nr = cap - 2;
  if (1 + nr + np > cap) np = cap - 1 - nr;  // validate() sizes capacity so this is rare

  TebPose r;
  r.x_m = in.pose.x_m;
  r.y_m = in.pose.y_m;
  r.yaw_rad = robot_yaw;
  band_.push_back(r);
  for (std::size_t k = 1; k <= nr; ++k) {
    TebPose t = r;
    t.yaw_rad = robot_yaw + turn * static_cast<double>(k) / static_cast<double>(nr);
    band_.push_back(t);
  }
  double prev_yaw = band_[band_.size() - 1].yaw_rad;
  double px = r.x_m, py = r.y_m;
  hint = 0;
  for (std::size_t k = 1; k <= np; ++k) {
    double x, y;
    position(k, np, &hint, &x, &y);
    double heading;
    if (k < np) {
      std::size_t h2 = hint;
      double nx, ny;
      position(k + 1, np, &h2, &nx, &ny);
      heading = std::atan2(ny - py, nx - px);  // central chord: the tangent of a smooth curve
    } else if (tie_end_yaw_ || !end_is_goal_) {
      heading = end_yaw_;
    } else {
      heading = std::hypot(x - px, y - py) > 1e-9 ? std::atan2(y - py, x - px) : prev_yaw;
    }
    TebPose q;
    q.x_m = x;
    q.y_m = y;
    q.yaw_rad = prev_yaw + wrap_angle(heading - prev_yaw);
    band_.push_back(q);
    prev_yaw = q.yaw_rad;
    px = x;
    py = y;
  }
}

// Warm start: find where along the band (in units of ΔT) the robot now is, and re-sample the
// band from there, so pose k is again k ΔT ahead of the robot; pose 0 becomes the robot.
bool TebPlanner::shift_band(const TebInput& in) {
  const std::size_t n = band_.size();
  const double rr = config_.robot_radius_m;
  const std::size_t look = 2 + static_cast<std::size_t>(std::ceil(3.0 * config_.control_period_s / config_.dt_s));
  const std::size_t last_seg = n - 2 < look ? n - 2 : look;
  TebPose robot;
  robot.x_m = in.pose.x_m;
  robot.y_m = in.pose.y_m;
  robot.yaw_rad = in.pose.yaw_rad;
  double best = 1e300, best_pos = 1e300, t_robot = 0.0;
  for (std::size_t j = 0; j <= last_seg; ++j) {
    const TebPose& a = band_[j];
    const TebPose& b = band_[j + 1];
    const double sx = b.x_m - a.x_m, sy = b.y_m - a.y_m, len2 = sx * sx + sy * sy;
    double f;
    if (len2 > 1e-6) {
      f = clampd(((robot.x_m - a.x_m) * sx + (robot.y_m - a.y_m) * sy) / len2, 0.0, 1.0);
    } else {
      const double turn = wrap_angle(b.yaw_rad - a.yaw_rad);  // a turn in place: progress is heading
      f = std::fabs(turn) > 1e-6 ? clampd(wrap_angle(robot.yaw_rad - a.yaw_rad) / turn, 0.0, 1.0) : 0.0;
    }
    const TebPose q = lerp(a, b, f);
    const double dp2 = (robot.x_m - q.x_m) * (robot.x_m - q.x_m) + (robot.y_m - q.y_m) * (robot.y_m - q.y_m);
    const double dy = rr * wrap_angle(robot.yaw_rad - q.yaw_rad);
    if (dp2 + dy * dy < best) {
      best = dp2 + dy * dy;
      best_pos = std::sqrt(dp2);
      t_robot = static_cast<double>(j) + f;
    }
  }
  // A robot that tracks its commands stays within centimetres of the band. Further off (pushed,
  // slipping, odometry jump) the old band's first poses point sideways or back, a local minimum
  // the solver may not leave (the robot would wait forever); a rebuilt band starts drivable.
  if (best_pos > 0.5 * rr) return false;
  // Time moves on even when the robot does not: a band that starts with a wait would otherwise
  // keep that wait for ever (re-anchored where the robot still is). A robot lagging the band
  // then gets a first segment that asks it to catch up.
  const double clock = static_cast<double>(config_.control_period_s) / config_.dt_s;
  if (t_robot < clock) t_robot = clock < static_cast<double>(n - 1) ? clock : static_cast<double>(n - 1);

  scratch_.clear();
  const std::size_t j = static_cast<std::size_t>(t_robot) < n - 1 ? static_cast<std::size_t>(t_robot) : n - 2;
  const TebPose at_robot = lerp(band_[j], band_[j + 1], t_robot - static_cast<double>(j));
  robot.yaw_rad = at_robot.yaw_rad + wrap_angle(robot.yaw_rad - at_robot.yaw_rad);
  scratch_.push_back(robot);
  const double t_end = static_cast<double>(n - 1);
  for (double t = t_robot + 1.0; t < t_end - 0.25; t += 1.0) {
    const std::size_t i = static_cast<std::size_t>(t);
    scratch_.push_back(lerp(band_[i], band_[i + 1], t - static_cast<double>(i)));
  }
  scratch_.push_back(band_[n - 1]);
  band_.clear();
  for (const TebPose& q : scratch_) band_.push_back(q);
  return true;
}

// Poses the band needs: its drive time at cruise speed with the acceleration ramps (from the
// robot's speed; to rest at a final goal) plus its turns in place, over ΔT.
std::size_t TebPlanner::desired_size(const TebInput& in) const {
  const double v_ref = static_cast<double>(config_.cruise_fraction) * config_.v_max_mps;
  const double w_ref = static_cast<double>(config_.cruise_fraction) * config_.omega_max_radps;
  const double a_ref = static_cast<double>(config_.cruise_fraction) * config_.acc_lin_mps2;
  double length = 0.0, turn_s = 0.0;
  for (std::size_t i = 0; i + 1 < band_.size(); ++i) {
    const double l = std::hypot(band_[i + 1].x_m - band_[i].x_m, band_[i + 1].y_m - band_[i].y_m);
    const double w = std::fabs(wrap_angle(band_[i + 1].yaw_rad - band_[i].yaw_rad));
    length += l;
    // A segment that turns more than it drives is paced by the turn.
    const double extra = w / w_ref - l / v_ref;
    turn_s += extra > 0.0 ? extra : 0.0;
  }
  const double t = min_drive_time_s(length, in.velocity.v_mps, v_ref, a_ref, end_is_goal_) + turn_s;
  std::size_t n = static_cast<std::size_t>(std::ceil(t / config_.dt_s - 1e-6)) + 1;
  n = n < 2 ? 2 : n;
  return n > config_.capacity ? config_.capacity : n;
}

// A band that doubles back on its path (a chord more than ~100° off the path's direction there)
// holds a fold or a loop the solver will not undo in a few iterations: rebuild instead.
bool TebPlanner::knotted() const {
  const double v_ref = static_cast<double>(config_.cruise_fraction) * config_.v_max_mps;
  const double min_chord = 0.3 * v_ref * config_.dt_s;  // shorter ones are turns in place
  const double cos_limit = std::cos(100.0 * kPi / 180.0);
  const std::size_t n = band_.size();
  PathHit prev = nearest_on_path(window_.data(), window_.size(), band_[0].x_m, band_[0].y_m, 0, 1e300);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dx = band_[i + 1].x_m - band_[i].x_m, dy = band_[i + 1].y_m - band_[i].y_m;
    const double len = std::hypot(dx, dy);
    const double mx = band_[i].x_m + 0.5 * dx, my = band_[i].y_m + 0.5 * dy;
    const PathHit h = nearest_on_path(window_.data(), window_.size(), mx, my, prev.seg,
                                      prev.s + 2.0 * (len + prev.d) + 0.5);
    prev = h;
    if (len < min_chord) continue;
    if (window_.size() >= 2 && (dx * h.tx + dy * h.ty) / len < cos_limit) return true;
    // Driven backwards faster than allowed: headings flipped against their chords (kinematics
    // holds for reverse motion too), a minimum the forward term alone does not leave.
    const double along = std::cos(band_[i].yaw_rad) * dx + std::sin(band_[i].yaw_rad) * dy;
    if (along < cos_limit * len && len / config_.dt_s > config_.v_max_backward_mps + 0.25 * v_ref) return true;
  }
  return false;
}

// A turn in place (consecutive chords shorter than 0.3 of a cruise step) of more than half a
// turn is the long way round: the solver can wind headings up where the band bunches (it only
// sees wrapped differences). Positions are kept; the headings take the short way.
void TebPlanner::unwind_turns() {
  const double v_ref = static_cast<double>(config_.cruise_fraction) * config_.v_max_mps;
  const double short_chord = 0.3 * v_ref * config_.dt_s;
  const std::size_t n = band_.size();
  std::size_t a = 0;
  while (a + 2 < n) {
    std::size_t j = a;
    double net = 0.0;
    while (j + 1 < n && std::hypot(band_[j + 1].x_m - band_[j].x_m, band_[j + 1].y_m - band_[j].y_m) < short_chord) {
      net += wrap_angle(band_[j + 1].yaw_rad - band_[j].yaw_rad);
      ++j;
    }
    // Exactly half a turn (a goal straight behind) is left alone: either way is as short, and
    // flipping between them would be worse than either.
    if (j >= a + 2 && std::fabs(net) > kPi + 0.3) {
      const double shorter = wrap_angle(net);
      const double y0 = band_[a].yaw_rad;
      for (std::size_t k = a + 1; k <= j; ++k) {
        band_[k].yaw_rad = y0 + shorter * static_cast<double>(k - a) / static_cast<double>(j - a);
      }
      // Keep the rest of the band continuous with the changed end of the run.
      for (std::size_t k = j + 1; k < n; ++k) {
        band_[k].yaw_rad = band_[k - 1].yaw_rad + wrap_angle(band_[k].yaw_rad - band_[k - 1].yaw_rad);
      }
    }
    a = j > a ? j : a + 1;
  }
}

// Re-samples the band to n poses, evenly in the time each stretch needs at cruise speed.
void TebPlanner::resize_band(std::size_t n) {
  const double v_ref = static_cast<double>(config_.cruise_fraction) * config_.v_max_mps;
  const double w_ref = static_cast<double>(config_.cruise_fraction) * config_.omega_max_radps;
  const std::size_t m = band_.size();
  times_.resize(m);
  times_[0] = 0.0;
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const double l = std::hypot(band_[i + 1].x_m - band_[i].x_m, band_[i + 1].y_m - band_[i].y_m);
    const double w = std::fabs(wrap_angle(band_[i + 1].yaw_rad - band_[i].yaw_rad));
    times_[i + 1] = times_[i] + std::fmax(std::fmax(l / v_ref, w / w_ref), 1e-6);
  }
  const double total = times_[m - 1];
  scratch_.clear();
  std::size_t seg = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = total * static_cast<double>(k) / static_cast<double>(n - 1);
    while (seg + 2 < m && times_[seg + 1] < t) ++seg;
    const double f = clampd((t - times_[seg]) / (times_[seg + 1] - times_[seg]), 0.0, 1.0);
    scratch_.push_back(lerp(band_[seg], band_[seg + 1], f));
  }
  scratch_[0] = band_[0];
  scratch_[n - 1] = band_[m - 1];
  band_.clear();
  for (const TebPose& q : scratch_) band_.push_back(q);
}

// Where the field's gradient cannot bend the band, poses are moved sideways before the solve,
// all of a run to the same side (the side where the worst of them finds free space first):
// inside an obstacle the distance field is flat, and in front of an obstacle dead ahead its
// gradient points back along the band, so the solver would only compress the band against it.
std::uint32_t TebPlanner::seed_detours(const map::Grid<float>& clearance, const TebProblem& problem) {
  const ClearanceField field(clearance);
  const double rr = config_.robot_radius_m;
  auto thr_at = [&](double x, double y) { return obstacle_threshold(config_, problem, x, y); };
  const double step = std::fmax(0.5 * field.resolution_m(), 0.01);
  const double max_off = config_.detour_max_m;
  const std::size_t n = band_.size();

  auto normal = [&](std::size_t i, double* nx, double* ny) {
    double tx = band_[i + 1].x_m - band_[i - 1].x_m, ty = band_[i + 1].y_m - band_[i - 1].y_m;
    double l = std::hypot(tx, ty);
    if (l < 1e-9) {
      tx = std::cos(band_[i].yaw_rad);
      ty = std::sin(band_[i].yaw_rad);
      l = 1.0;
    }
    *nx = -ty / l;
    *ny = tx / l;
  };
  auto violates = [&](std::size_t i) {
    const double x = band_[i].x_m, y = band_[i].y_m;
    if (!field.inside(x, y)) return false;
    const double c = field.at(x, y);
    if (c >= thr_at(x, y)) return false;
    if (c < rr) return true;
    double gx, gy, nx, ny;
    field.gradient(x, y, &gx, &gy);
    normal(i, &nx, &ny);
    const double g = std::hypot(gx, gy);
    // Less than ~25° of the push is sideways: the obstacle is dead ahead (or behind).
    return g > 1e-9 && std::fabs(gx * nx + gy * ny) < 0.42 * g;
  };
  // Offset (metres) along (nx, ny) where the clearance first reaches thr; < 0 when none within
  // max_off, or when the way there dives into another obstacle (never jump through a wall).
  auto probe = [&](double x, double y, double nx, double ny) {
    double prev = field.at(x, y);
    for (double o = step; o <= max_off + 1e-9; o += step) {
      const double px = x + o * nx, py = y + o * ny;
      if (!field.inside(px, py)) return -1.0;
      const double c = field.at(px, py);
      if (c >= thr_at(px, py)) return o;
      if (c < rr && c < prev - 1e-9) return -1.0;
      prev = c;
    }
    return -1.0;
  };

  // scratch_ holds per pose the unit normal (x_m, y_m) of the original band, then the direction
  // it is moved in, and the offset (yaw_rad, metres); applied once every run is decided.
  scratch_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    scratch_[k] = TebPose{};
    if (k > 0 && k + 1 < n) normal(k, &scratch_[k].x_m, &scratch_[k].y_m);
  }
  bool any = false;
  std::size_t i = 1;
  while (i + 1 < n) {
    if (!violates(i)) {
      ++i;
      continue;
    }
    const std::size_t a = i;
    while (i + 1 < n && violates(i)) ++i;
    const std::size_t b = i;  // run [a, b)
    std::size_t worst = a;
    for (std::size_t k = a; k < b; ++k) {
      if (field.at(band_[k].x_m, band_[k].y_m) < field.at(band_[worst].x_m, band_[worst].y_m)) worst = k;
    }
    const double nx = scratch_[worst].x_m, ny = scratch_[worst].y_m;
    const double left = probe(band_[worst].x_m, band_[worst].y_m, nx, ny);
    const double right = probe(band_[worst].x_m, band_[worst].y_m, -nx, -ny);
    if (left < 0.0 && right < 0.0) continue;
    // Ties go left: a fixed rule, so the choice cannot flip between cycles.
    const double side = right >= 0.0 && (left < 0.0 || right < left - 0.5 * step) ? -1.0 : 1.0;
    // One direction for the whole run (the worst pose's normal): each pose's own normal can
    // point across the obstacle where the band is kinked.
    const double dx = side * nx, dy = side * ny;
    for (std::size_t k = a; k < b; ++k) {
      const double o = probe(band_[k].x_m, band_[k].y_m, dx, dy);
      if (o > 0.0) {
        scratch_[k].x_m = dx;
        scratch_[k].y_m = dy;
        scratch_[k].yaw_rad = o;
        any = true;
      }
    }
  }
  if (!any) return 0;

  // Taper the offsets into the neighbouring poses (a detour, not a step), forward then back.
  const double v_ref = static_cast<double>(config_.cruise_fraction) * config_.v_max_mps;
  const double taper = 0.5 * v_ref * config_.dt_s;  // metres per pose: about 27° off the path
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t s = 2; s + 1 < n; ++s) {
      const std::size_t k = pass == 0 ? s : n - 1 - s;
      const std::size_t from = pass == 0 ? k - 1 : k + 1;
      const double carried = scratch_[from].yaw_rad - taper;
      if (carried > scratch_[k].yaw_rad) {
        scratch_[k].x_m = scratch_[from].x_m;  // the same direction as the run it tapers
        scratch_[k].y_m = scratch_[from].y_m;
        scratch_[k].yaw_rad = carried;
      }
    }
  }
  std::uint32_t moved = 0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double o = scratch_[k].yaw_rad;
    if (o == 0.0) continue;
    const double x = band_[k].x_m + o * scratch_[k].x_m, y = band_[k].y_m + o * scratch_[k].y_m;
    // A tapered pose must not be pushed into something else.
    const double before = field.at(band_[k].x_m, band_[k].y_m);
    const double after = field.inside(x, y) ? field.at(x, y) : 0.0;
    if (after < rr && after < before) {
      scratch_[k].yaw_rad = 0.0;
      continue;
    }
    band_[k].x_m = x;
    band_[k].y_m = y;
    ++moved;
  }
  // Headings along the new chords, so the kinematic term starts from a drivable detour.
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (scratch_[k - 1].yaw_rad == 0.0 && scratch_[k].yaw_rad == 0.0 && scratch_[k + 1].yaw_rad == 0.0) continue;
    const double tx = band_[k + 1].x_m - band_[k - 1].x_m, ty = band_[k + 1].y_m - band_[k - 1].y_m;
    if (std::hypot(tx, ty) < 1e-6) continue;
    band_[k].yaw_rad += wrap_angle(std::atan2(ty, tx) - band_[k].yaw_rad);
  }
  return moved;
}

// The first feasibility_poses poses and the segments to them, sampled every half cell, must keep
// the robot radius from every blocked cell; outside the grid counts as blocked. A robot already
// closer than its radius may still leave: samples no closer than it is now are accepted.
bool TebPlanner::feasible(const map::Grid<float>& clearance, std::int32_t* first_bad) const {
  const ClearanceField field(clearance);
  const double rr = config_.robot_radius_m;
  const std::size_t n = band_.size();
  // Once stopped for an infeasible band, resuming needs twice the span free: without this
  // hysteresis a band whose first collision sits right at the edge of the span flips the
  // robot between creeping and stopping.
  const std::size_t span = (blocked_ ? 2u : 1u) * static_cast<std::size_t>(config_.feasibility_poses);
  const std::size_t k_max = span < n - 1 ? span : n - 1;
  const double c0 = field.inside(band_[0].x_m, band_[0].y_m) ? field.at(band_[0].x_m, band_[0].y_m) : 0.0;
  const double spacing = 0.5 * field.resolution_m();
  *first_bad = -1;
  for (std::size_t i = 0; i < k_max; ++i) {
    const TebPose& a = band_[i];
    const TebPose& b = band_[i + 1];
    const double len = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    std::size_t samples = static_cast<std::size_t>(std::ceil(len / spacing));
    samples = samples < 1 ? 1 : (samples > 256 ? 256 : samples);
    for (std::size_t k = 1; k <= samples; ++k) {
      const double f = static_cast<double>(k) / static_cast<double>(samples);
      const double x = a.x_m + f * (b.x_m - a.x_m), y = a.y_m + f * (b.y_m - a.y_m);
      const double c = field.inside(x, y) ? field.at(x, y) : -1.0;
      if (c >= rr || (c >= 0.0 && c >= c0 - 1e-6)) continue;
      *first_bad = static_cast<std::int32_t>(i + 1);
      return false;
    }
  }
  return true;
}

// Where the robot goes if it drives `cmd` for one control period and then brakes at the
// acceleration limits; true when that whole stopping path keeps the robot radius (or, for a
// robot already closer, does not get closer). The band is checked pose by pose; this checks the
// motion actually commanded, which lags the band when the limits clip it.
bool TebPlanner::stop_path_clear(const map::Pose2& pose, const map::Twist2& cmd, const map::Grid<float>& clearance) const {
  const ClearanceField field(clearance);
  const double rr = config_.robot_radius_m;
  double x = pose.x_m, y = pose.y_m, th = pose.yaw_rad;
  const double c0 = field.inside(x, y) ? field.at(x, y) : 0.0;
  double v = cmd.v_mps, w = cmd.omega_radps;
  const double a = config_.acc_lin_mps2, alpha = config_.acc_ang_radps2;
  const double h = 0.02;  // s: 1 cm at 0.5 m/s, finer than the grid
  double t = 0.0;
  for (int k = 0; k < 1000 && (t < config_.control_period_s || v != 0.0 || w != 0.0); ++k) {
    if (t >= config_.control_period_s) {  // braking
      v = v > 0.0 ? std::fmax(0.0, v - a * h) : std::fmin(0.0, v + a * h);
      w = w > 0.0 ? std::fmax(0.0, w - alpha * h) : std::fmin(0.0, w + alpha * h);
    }
    x += v * std::cos(th) * h;
    y += v * std::sin(th) * h;
    th += w * h;
    t += h;
    const double c = field.inside(x, y) ? field.at(x, y) : -1.0;
    if (c < rr && !(c >= 0.0 && c >= c0 - 1e-6)) return false;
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

map::Twist2 TebPlanner::limit(const map::Twist2& want, const map::Twist2& current) const {
  const float dv = config_.acc_lin_mps2 * config_.control_period_s;
  const float dw = config_.acc_ang_radps2 * config_.control_period_s;
  map::Twist2 out;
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

map::Twist2 TebPlanner::brake(const map::Twist2& current) const { return limit(map::Twist2{}, current); }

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
  const map::Twist2 current = in.velocity;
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
      map::Twist2 want;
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
    TebPose& e = band_[band_.size() - 1];
    e.x_m = end_x_;
    e.y_m = end_y_;
    // A horizon end moves along the path every cycle: its heading follows the path there, or
    // a free end heading drifts as the end moves and the last segments end up driven backwards.
    if (tie_end_yaw_) e.yaw_rad += wrap_angle(end_yaw_ - e.yaw_rad);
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
    for (const TebPose& q : band_) {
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
  const TebPose& q0 = band_[0];
  const TebPose& q1 = band_[1];
  const double dx = q1.x_m - q0.x_m, dy = q1.y_m - q0.y_m;
  const double along = std::cos(q0.yaw_rad) * dx + std::sin(q0.yaw_rad) * dy;
  double v = (along < 0.0 ? -1.0 : 1.0) * std::hypot(dx, dy) / config_.dt_s;
  const double w = wrap_angle(q1.yaw_rad - q0.yaw_rad) / config_.dt_s;
  if (end_is_goal_) {
    // Never faster than the robot can still stop from before the goal: no overshoot to undo.
    const double v_stop = std::sqrt(2.0 * config_.acc_lin_mps2 * goal_dist);
    v = v > v_stop ? v_stop : v;
  }
  map::Twist2 want;
  want.v_mps = static_cast<float>(v);
  want.omega_radps = static_cast<float>(w);
  // Resuming needs a band that leads somewhere: one that is feasible only because it waits in
  // place (a band reshaping itself against a blockage) keeps the stop, and its reason.
  if (blocked_) {
    const bool moves = std::fabs(v) > 0.02 * config_.v_max_mps || std::fabs(w) > 0.02 * config_.omega_max_radps;
    if (!moves) return stop_with(TebStop::kNoFeasibleBand);
    blocked_ = false;
  }
  out.command = limit(want, current);
  // The commanded motion itself must be able to stop clear; slower if not, else brake.
  if (!stop_path_clear(in.pose, out.command, clearance)) {
    bool found = false;
    for (float scale : {0.5f, 0.25f, 0.0f}) {
      map::Twist2 slower = want;
      slower.v_mps = want.v_mps * scale;
      const map::Twist2 c = limit(slower, current);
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
