// The TEB cost f(B) = Σ γ_k Γ_k(B) as squared residuals, and a fixed-iteration Levenberg–Marquardt
// solver on the band's poses (pose 0 fixed at the robot). Residuals couple at most three
// consecutive poses, so the normal equations are banded (half-bandwidth 8) and solved with
// BandedCholesky. All memory is sized at init.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/teb_banded_cholesky.h"
#include "stereonav/algo/plan/teb_config.h"
#include "stereonav/algo/plan/teb_types.h"

namespace stereonav::plan {

// What one cycle's optimisation sees besides the band.
struct TebProblem {
  const map::Grid<float>* clearance = nullptr;
  const TebPathPoint* path = nullptr;  // local window, at least one point
  std::size_t path_size = 0;
  double end_x_m = 0.0, end_y_m = 0.0;  // the last pose is tied here
  double end_yaw_rad = 0.0;
  // Weight of the last pose's heading tie: weights.goal for a goal yaw, weights.path at a
  // horizon end (the band should leave along the path), 0 at a goal without yaw.
  double end_yaw_weight = 0.0;
  bool end_is_goal = false;   // final goal: the band ends at rest
  // Clearance at the end target (metres). A goal closer to an obstacle than radius + margin
  // must still be reachable: near it the obstacle threshold relaxes (see obstacle_threshold).
  double end_clearance_m = 1e9;
  // The path term ramps in over this much band length from the robot (metres): a robot beside
  // the path must turn and join it, not be pulled sideways (or back) at its first poses.
  double path_join_m = 0.5;
  double v_start_mps = 0.0;   // robot's current velocity: the first acceleration term
  double omega_start_radps = 0.0;
};

// f(B) split by term (each already multiplied by its weight γ_k).
struct TebCostTerms {
  double obstacle = 0.0, path = 0.0, goal = 0.0, length = 0.0, smoothness = 0.0;
  double velocity = 0.0, acceleration = 0.0, kinematics = 0.0, forward = 0.0;
  double total() const {
    return obstacle + path + goal + length + smoothness + velocity + acceleration + kinematics + forward;
  }
};

struct TebSolveResult {
  double initial_cost = 0.0;
  double final_cost = 0.0;
  TebCostTerms final_terms;
  std::uint32_t iterations = 0;
};

// The clearance a band point at (x, y) is asked to keep: radius + margin, except within reach of
// an end target that itself has less, where it is c_end + distance to the end (never below the
// radius): the most any point there can have, as a distance field changes by at most 1 m/m.
inline double obstacle_threshold(const TebConfig& c, const TebProblem& p, double x, double y) {
  const double thr = static_cast<double>(c.robot_radius_m) + c.clearance_margin_m;
  if (p.end_clearance_m >= thr) return thr;
  double t = p.end_clearance_m + std::hypot(x - p.end_x_m, y - p.end_y_m);
  t = t > static_cast<double>(c.robot_radius_m) ? t : static_cast<double>(c.robot_radius_m);
  return t < thr ? t : thr;
}

class TebOptimizer {
 public:
  static constexpr std::size_t kBandwidth = 8;  // 3 poses x 3 variables, minus the diagonal

  void reserve_at_init(const TebConfig& c);

  // Runs up to config.iterations LM steps on poses 1 .. n-1 of `band` (n >= 2).
  TebSolveResult optimize(const TebProblem& p, FixedVector<Pose2d>& band);

  // f(B) without derivatives (tests, diagnostics), optionally split by term.
  double cost(const TebProblem& p, const FixedVector<Pose2d>& band, TebCostTerms* terms = nullptr);

 private:
  struct Normal {  // H (banded) and g of one linearisation
    BandedCholesky h;
    FixedVector<double> g;
    TebCostTerms terms;
  };
  // f at `band`, split into `terms`; with `n` also assembles H = Σ w JᵀJ and g = Σ w Jᵀr.
  double evaluate(const TebProblem& p, const Pose2d* band, std::size_t count, Normal* n, TebCostTerms* terms);

  struct Segment {  // pose i -> i+1 at the current linearisation point
    double dx = 0.0, dy = 0.0;   // chord (metres)
    double v = 0.0, omega = 0.0; // signed speed (m/s), turn rate (rad/s)
    double ux = 0.0, uy = 0.0;   // dv / d(x, y) of pose i+1; pose i gets the negative
  };

  TebConfig c_;
  FixedVector<Segment> seg_;
  Normal normal_[2];  // current and trial linearisation: a rejected step costs no re-assembly
  BandedCholesky system_;
  FixedVector<double> step_;
  FixedVector<Pose2d> trial_;
};

}  // namespace stereonav::plan
