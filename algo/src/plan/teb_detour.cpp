// Around and against obstacles: detour seeding before the solve, the feasibility check of the
// band's first poses and of the commanded motion's stopping path.
#include "stereonav/algo/plan/teb_planner.h"

#include <cmath>

namespace stereonav::plan {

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
    scratch_[k] = Pose2d{};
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
// the robot radius + collision margin from every blocked cell; outside the grid counts as blocked.
// A robot already closer may still leave: samples no closer than it is now are accepted.
bool TebPlanner::feasible(const map::Grid<float>& clearance, std::int32_t* first_bad) const {
  const ClearanceField field(clearance);
  const double rr = static_cast<double>(config_.robot_radius_m) + config_.collision_margin_m;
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
    const Pose2d& a = band_[i];
    const Pose2d& b = band_[i + 1];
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
// acceleration limits; true when that whole stopping path keeps the robot radius + collision
// margin (or, for a robot already closer, does not get closer). The band is checked pose by pose;
// this checks the motion actually commanded, which lags the band when the limits clip it.
bool TebPlanner::stop_path_clear(const Pose2& pose, const Twist2& cmd, const map::Grid<float>& clearance) const {
  const ClearanceField field(clearance);
  const double rr = static_cast<double>(config_.robot_radius_m) + config_.collision_margin_m;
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

}  // namespace stereonav::plan
