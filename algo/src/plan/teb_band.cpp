// The TEB band's shape over time: building it from the path, the warm start (time shift and
// re-anchoring), its size and re-timing, and the repairs of a band the solver cannot fix (folds,
// backward stretches, turns in place the long way round).
#include "stereonav/algo/plan/teb_planner.h"

#include <cmath>

#include "stereonav/algo/plan/teb_path.h"

namespace stereonav::plan {
namespace {

// A heading error above this at band (re)build starts the band with a turn in place: arcing
// into a path behind the robot would need a loop (or reversing).
constexpr double kTurnInPlaceRad = kPi / 3.0;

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

  Pose2d r;
  r.x_m = in.pose.x_m;
  r.y_m = in.pose.y_m;
  r.yaw_rad = robot_yaw;
  band_.push_back(r);
  for (std::size_t k = 1; k <= nr; ++k) {
    Pose2d t = r;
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
    Pose2d q;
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
  Pose2d robot;
  robot.x_m = in.pose.x_m;
  robot.y_m = in.pose.y_m;
  robot.yaw_rad = in.pose.yaw_rad;
  double best = 1e300, best_pos = 1e300, t_robot = 0.0;
  for (std::size_t j = 0; j <= last_seg; ++j) {
    const Pose2d& a = band_[j];
    const Pose2d& b = band_[j + 1];
    const double sx = b.x_m - a.x_m, sy = b.y_m - a.y_m, len2 = sx * sx + sy * sy;
    double f;
    if (len2 > 1e-6) {
      f = clampd(((robot.x_m - a.x_m) * sx + (robot.y_m - a.y_m) * sy) / len2, 0.0, 1.0);
    } else {
      const double turn = wrap_angle(b.yaw_rad - a.yaw_rad);  // a turn in place: progress is heading
      f = std::fabs(turn) > 1e-6 ? clampd(wrap_angle(robot.yaw_rad - a.yaw_rad) / turn, 0.0, 1.0) : 0.0;
    }
    const Pose2d q = lerp(a, b, f);
    const double dp2 = (robot.x_m - q.x_m) * (robot.x_m - q.x_m) + (robot.y_m - q.y_m) * (robot.y_m - q.y_m);
    const double dy = rr * wrap_angle(robot.yaw_rad - q.yaw_rad);
    if (dp2 + dy * dy < best) {
      best = dp2 + dy * dy;
      best_pos = std::sqrt(dp2);
      t_robot = static_cast<double>(j) + f;
    }
  }
  // A robot that tracks its commands stays within centimetres of the band; one far off it was
  // pushed or its odometry jumped: the band starts afresh from where it is.
  if (best_pos > config_.reinit_distance_m) return false;
  // Time moves on even when the robot does not: a band that starts with a wait would otherwise
  // keep that wait for ever (re-anchored where the robot still is). A robot lagging the band
  // then gets a first segment that asks it to catch up.
  const double clock = static_cast<double>(config_.control_period_s) / config_.dt_s;
  if (t_robot < clock) t_robot = clock < static_cast<double>(n - 1) ? clock : static_cast<double>(n - 1);

  scratch_.clear();
  const std::size_t j = static_cast<std::size_t>(t_robot) < n - 1 ? static_cast<std::size_t>(t_robot) : n - 2;
  const Pose2d at_robot = lerp(band_[j], band_[j + 1], t_robot - static_cast<double>(j));
  robot.yaw_rad = at_robot.yaw_rad + wrap_angle(robot.yaw_rad - at_robot.yaw_rad);
  scratch_.push_back(robot);
  const double t_end = static_cast<double>(n - 1);
  for (double t = t_robot + 1.0; t < t_end - 0.25; t += 1.0) {
    const std::size_t i = static_cast<std::size_t>(t);
    scratch_.push_back(lerp(band_[i], band_[i + 1], t - static_cast<double>(i)));
  }
  scratch_.push_back(band_[n - 1]);
  band_.clear();
  for (const Pose2d& q : scratch_) band_.push_back(q);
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
  for (const Pose2d& q : scratch_) band_.push_back(q);
}

}  // namespace stereonav::plan
