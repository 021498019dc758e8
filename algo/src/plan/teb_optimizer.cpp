// TEB cost terms (residuals and Jacobians) and the fixed-iteration Levenberg–Marquardt loop.
#include "stereonav/algo/plan/teb_optimizer.h"

#include <cmath>

#include "stereonav/algo/plan/teb_path.h"

namespace stereonav::plan {
namespace {

// One residual's Jacobian: at most three poses x three variables. Pose 0 is fixed (the robot),
// so its entries are dropped; variable index of pose i component k is 3 (i - 1) + k.
struct Row {
  std::size_t idx[9];
  double j[9];
  int k = 0;
  void add(std::size_t pose, std::size_t comp, double v) {
    if (pose == 0) return;
    idx[k] = 3 * (pose - 1) + comp;
    j[k] = v;
    ++k;
  }
};

}  // namespace

void TebOptimizer::reserve_at_init(const TebConfig& c) {
  c_ = c;
  const std::size_t vars = 3 * static_cast<std::size_t>(c.capacity);
  for (Normal& n : normal_) {
    n.h.reserve_at_init(vars, kBandwidth);
    n.g.reserve_at_init(vars);
  }
  system_.reserve_at_init(vars, kBandwidth);
  step_.reserve_at_init(vars);
  trial_.reserve_at_init(c.capacity);
  seg_.reserve_at_init(c.capacity);
}

double TebOptimizer::cost(const TebProblem& p, const FixedVector<Pose2d>& band, TebCostTerms* terms) {
  TebCostTerms t;
  const double f = band.size() < 2 ? 0.0 : evaluate(p, band.data(), band.size(), nullptr, &t);
  if (terms != nullptr) *terms = t;
  return f;
}

double TebOptimizer::evaluate(const TebProblem& p, const Pose2d* q, std::size_t n, Normal* nm, TebCostTerms* terms) {
  const TebWeights& w = c_.weights;
  const std::size_t vars = 3 * (n - 1);
  if (nm != nullptr) {
    nm->h.clear(vars);
    nm->g.resize(vars);
    for (double& v : nm->g) v = 0.0;
  }
  *terms = TebCostTerms{};
  double* bucket = &terms->obstacle;  // the term being evaluated (set before each group)
  auto term = [&](float weight, double r, const Row& row) {
    const double wt = static_cast<double>(weight);
    *bucket += wt * r * r;
    if (nm == nullptr) return;
    for (int a = 0; a < row.k; ++a) {
      nm->g[row.idx[a]] += wt * row.j[a] * r;
      for (int b = 0; b < row.k; ++b) {
        if (row.idx[b] <= row.idx[a]) nm->h.lower(row.idx[a], row.idx[b]) += wt * row.j[a] * row.j[b];
      }
    }
  };

  const double dt = static_cast<double>(c_.dt_s);
  const ClearanceField field(*p.clearance);

  // Γ_obstacle: one-sided, at poses and at segment midpoints (a segment must not cut a corner).
  auto obstacle = [&](double x, double y, std::size_t a, std::size_t b, double share) {
    if (!field.inside(x, y)) return;
    const double c = field.at(x, y);
    const double thr = obstacle_threshold(c_, p, x, y);
    if (c >= thr) return;
    double gx, gy;
    field.gradient(x, y, &gx, &gy);
    Row r;
    r.add(a, 0, -gx * share);
    r.add(a, 1, -gy * share);
    if (b != a) {
      r.add(b, 0, -gx * share);
      r.add(b, 1, -gy * share);
    }
    term(w.obstacle, thr - c, r);
  };
  bucket = &terms->obstacle;
  for (std::size_t i = 1; i < n; ++i) obstacle(q[i].x_m, q[i].y_m, i, i, 1.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    obstacle(0.5 * (q[i].x_m + q[i + 1].x_m), 0.5 * (q[i].y_m + q[i + 1].y_m), i, i + 1, 0.5);
  }

  // Γ_path: distance to the global path, associated monotonically along it so a band that
  // bends around an obstacle keeps to its stretch of path (and a U-shaped path is not confused).
  bucket = &terms->path;
  {
    PathHit prev = nearest_on_path(p.path, p.path_size, q[0].x_m, q[0].y_m, 0, 1e300);
    double arc = 0.0;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const double step = std::hypot(q[i].x_m - q[i - 1].x_m, q[i].y_m - q[i - 1].y_m);
      arc += step;
      const double limit = prev.s + 2.0 * (step + prev.d) + 0.5;
      const PathHit h = nearest_on_path(p.path, p.path_size, q[i].x_m, q[i].y_m, prev.seg, limit);
      prev = h;
      const double ramp = arc < p.path_join_m ? arc / p.path_join_m : 1.0;
      if (ramp <= 0.0) continue;
      // The ramp is a constant of this linearisation (its derivative is left out on purpose:
      // it would pull poses back toward the robot to lower their weight).
      const double sq = std::sqrt(ramp);
      Row r;
      r.add(i, 0, h.nx * sq);
      r.add(i, 1, h.ny * sq);
      term(w.path, h.r * sq, r);
    }
  }

  // Γ_goal: the last pose on the goal / horizon end.
  bucket = &terms->goal;
  {
    const std::size_t e = n - 1;
    Row rx, ry;
    rx.add(e, 0, 1.0);
    ry.add(e, 1, 1.0);
    term(w.goal, q[e].x_m - p.end_x_m, rx);
    term(w.goal, q[e].y_m - p.end_y_m, ry);
    if (p.end_yaw_weight > 0.0) {
      Row rt;
      rt.add(e, 2, 1.0);
      term(static_cast<float>(p.end_yaw_weight), wrap_angle(q[e].yaw_rad - p.end_yaw_rad), rt);
    }
  }

  // Per segment: length, velocity limits, non-holonomic kinematics, forward drive.
  seg_.resize(n - 1);
  const double vmax = static_cast<double>(c_.v_max_mps), vback = static_cast<double>(c_.v_max_backward_mps);
  const double wmax = static_cast<double>(c_.omega_max_radps);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const std::size_t a = i, b = i + 1;
    Segment& s = seg_[i];
    s.dx = q[b].x_m - q[a].x_m;
    s.dy = q[b].y_m - q[a].y_m;
    const double len = std::hypot(s.dx, s.dy);
    const double ca = std::cos(q[a].yaw_rad), sa = std::sin(q[a].yaw_rad);
    const double cb = std::cos(q[b].yaw_rad), sb = std::sin(q[b].yaw_rad);
    const double proj = ca * s.dx + sa * s.dy;  // chord along pose a's heading
    const double sign = proj < 0.0 ? -1.0 : 1.0;
    s.v = sign * len / dt;
    s.omega = wrap_angle(q[b].yaw_rad - q[a].yaw_rad) / dt;
    s.ux = len > 1e-9 ? sign * s.dx / (len * dt) : 0.0;
    s.uy = len > 1e-9 ? sign * s.dy / (len * dt) : 0.0;

    Row lx, ly;
    lx.add(a, 0, -1.0);
    lx.add(b, 0, 1.0);
    ly.add(a, 1, -1.0);
    ly.add(b, 1, 1.0);
    bucket = &terms->length;
    term(w.length, s.dx, lx);
    term(w.length, s.dy, ly);

    bucket = &terms->velocity;

    if (s.v > vmax || s.v < -vback) {
      const double over = s.v > vmax ? s.v - vmax : -vback - s.v;
      const double dir = s.v > vmax ? 1.0 : -1.0;
      Row r;
      r.add(a, 0, -dir * s.ux);
      r.add(a, 1, -dir * s.uy);
      r.add(b, 0, dir * s.ux);
      r.add(b, 1, dir * s.uy);
      term(w.velocity, over, r);
    }
    if (std::fabs(s.omega) > wmax) {
      const double dir = s.omega > 0.0 ? 1.0 : -1.0;
      Row r;
      r.add(a, 2, -dir / dt);
      r.add(b, 2, dir / dt);
      term(w.velocity, std::fabs(s.omega) - wmax, r);
    }

    // The chord bisects the two headings: the motion is an arc the wheels can drive.
    bucket = &terms->kinematics;
    {
      const double sc = ca + cb, ss = sa + sb;
      Row r;
      r.add(a, 0, ss);
      r.add(b, 0, -ss);
      r.add(a, 1, -sc);
      r.add(b, 1, sc);
      r.add(a, 2, -sa * s.dy - ca * s.dx);
      r.add(b, 2, -sb * s.dy - cb * s.dx);
      term(w.kinematics, sc * s.dy - ss * s.dx, r);
    }
    bucket = &terms->forward;
    if (proj < 0.0) {
      Row r;
      r.add(a, 0, ca);
      r.add(b, 0, -ca);
      r.add(a, 1, sa);
      r.add(b, 1, -sa);
      r.add(a, 2, sa * s.dx - ca * s.dy);
      term(w.forward, -proj, r);
    }
  }

  // Γ_smooth: second differences of positions and (scaled) headings.
  const double rr = static_cast<double>(c_.robot_radius_m);
  bucket = &terms->smoothness;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    Row rx, ry, rt;
    rx.add(i - 1, 0, 1.0);
    rx.add(i, 0, -2.0);
    rx.add(i + 1, 0, 1.0);
    ry.add(i - 1, 1, 1.0);
    ry.add(i, 1, -2.0);
    ry.add(i + 1, 1, 1.0);
    rt.add(i - 1, 2, rr);
    rt.add(i, 2, -2.0 * rr);
    rt.add(i + 1, 2, rr);
    term(w.smoothness, q[i - 1].x_m - 2.0 * q[i].x_m + q[i + 1].x_m, rx);
    term(w.smoothness, q[i - 1].y_m - 2.0 * q[i].y_m + q[i + 1].y_m, ry);
    term(w.smoothness,
         rr * (wrap_angle(q[i + 1].yaw_rad - q[i].yaw_rad) - wrap_angle(q[i].yaw_rad - q[i - 1].yaw_rad)), rt);
  }

  // Γ_acc: from the robot's current velocity, between segments, and to rest at a final goal.
  const double amax = static_cast<double>(c_.acc_lin_mps2), alpha = static_cast<double>(c_.acc_ang_radps2);
  auto lin_acc = [&](double acc, const Row& r) {
    if (std::fabs(acc) <= amax) return;
    Row s = r;
    const double dir = acc > 0.0 ? 1.0 : -1.0;
    for (int k = 0; k < s.k; ++k) s.j[k] *= dir;
    term(w.acceleration, std::fabs(acc) - amax, s);
  };
  auto ang_acc = [&](double acc, const Row& r) {
    if (std::fabs(acc) <= alpha) return;
    Row s = r;
    const double dir = acc > 0.0 ? 1.0 : -1.0;
    for (int k = 0; k < s.k; ++k) s.j[k] *= dir;
    term(w.acceleration, std::fabs(acc) - alpha, s);
  };
  bucket = &terms->acceleration;
  {
    const Segment& s0 = seg_[0];
    Row r, t;
    r.add(1, 0, s0.ux / dt);
    r.add(1, 1, s0.uy / dt);
    lin_acc((s0.v - p.v_start_mps) / dt, r);
    t.add(1, 2, 1.0 / (dt * dt));
    ang_acc((s0.omega - p.omega_start_radps) / dt, t);
  }
  for (std::size_t i = 0; i + 2 < n; ++i) {
    const Segment& s1 = seg_[i];
    const Segment& s2 = seg_[i + 1];
    Row r, t;
    r.add(i, 0, s1.ux / dt);
    r.add(i, 1, s1.uy / dt);
    r.add(i + 1, 0, (-s2.ux - s1.ux) / dt);
    r.add(i + 1, 1, (-s2.uy - s1.uy) / dt);
    r.add(i + 2, 0, s2.ux / dt);
    r.add(i + 2, 1, s2.uy / dt);
    lin_acc((s2.v - s1.v) / dt, r);
    t.add(i, 2, 1.0 / (dt * dt));
    t.add(i + 1, 2, -2.0 / (dt * dt));
    t.add(i + 2, 2, 1.0 / (dt * dt));
    ang_acc((s2.omega - s1.omega) / dt, t);
  }
  if (p.end_is_goal) {
    const std::size_t i = n - 2;
    const Segment& s = seg_[i];
    Row r, t;
    r.add(i, 0, s.ux / dt);
    r.add(i, 1, s.uy / dt);
    r.add(i + 1, 0, -s.ux / dt);
    r.add(i + 1, 1, -s.uy / dt);
    lin_acc(-s.v / dt, r);
    t.add(i, 2, 1.0 / (dt * dt));
    t.add(i + 1, 2, -1.0 / (dt * dt));
    ang_acc(-s.omega / dt, t);
  }
  return terms->total();
}

TebSolveResult TebOptimizer::optimize(const TebProblem& p, FixedVector<Pose2d>& band) {
  TebSolveResult res;
  const std::size_t n = band.size();
  if (n < 2) return res;
  const std::size_t vars = 3 * (n - 1);
  trial_.resize(n);
  step_.resize(vars);
  int cur = 0;
  double f = evaluate(p, band.data(), n, &normal_[cur], &normal_[cur].terms);
  res.initial_cost = f;
  double lambda = 1e-3;
  for (std::uint32_t it = 0; it < c_.iterations; ++it) {
    ++res.iterations;
    // Marquardt: (H + λ diag(H) + ε I) δ = -g; the ε keeps unconstrained directions (e.g. the
    // heading of a pose whose chord is zero) from making H singular.
    system_.assign(normal_[cur].h);
    for (std::size_t k = 0; k < vars; ++k) system_.lower(k, k) += lambda * system_.lower(k, k) + 1e-6;
    if (!system_.factor()) {
      lambda *= 10.0;
      continue;
    }
    for (std::size_t k = 0; k < vars; ++k) step_[k] = -normal_[cur].g[k];
    system_.solve(step_.data(), step_.data());
    double max_step = 0.0;
    trial_[0] = band[0];
    for (std::size_t i = 1; i < n; ++i) {
      const double* d = &step_[3 * (i - 1)];
      trial_[i].x_m = band[i].x_m + d[0];
      trial_[i].y_m = band[i].y_m + d[1];
      trial_[i].yaw_rad = band[i].yaw_rad + d[2];
      for (int k = 0; k < 3; ++k) max_step = std::fabs(d[k]) > max_step ? std::fabs(d[k]) : max_step;
    }
    const double ft = evaluate(p, trial_.data(), n, &normal_[1 - cur], &normal_[1 - cur].terms);
    if (ft < f) {
      for (std::size_t i = 1; i < n; ++i) band[i] = trial_[i];
      f = ft;
      cur = 1 - cur;
      lambda = lambda / 3.0 > 1e-9 ? lambda / 3.0 : 1e-9;
      if (max_step < 1e-5) break;  // converged: the rest of the iterations would change nothing
    } else {
      lambda = lambda * 4.0 < 1e9 ? lambda * 4.0 : 1e9;
    }
  }
  res.final_cost = f;
  res.final_terms = normal_[cur].terms;
  return res;
}

}  // namespace stereonav::plan
