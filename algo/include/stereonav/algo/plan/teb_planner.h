// Timed-elastic-band local planner (paper eq. 13–15): a band B = (Q, τ) of poses with a fixed ΔT
// between them, deformed each control cycle by a fixed number of Levenberg–Marquardt iterations on
// f(B) = Σ γ_k Γ_k(B) (clearance, path adherence, goal, length, smoothness, velocity and
// acceleration limits, diff-drive kinematics), then checked against the clearance field and turned
// into (v, ω) for the next control period. Every buffer is sized at construction; a cycle never
// allocates. docs/local-planner.md explains the terms, the weights and the stop reasons.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/teb_config.h"
#include "stereonav/algo/plan/teb_optimizer.h"
#include "stereonav/algo/plan/teb_types.h"

namespace stereonav::plan {

// One cycle's inputs. The path is caller-owned and only read during step().
struct TebInput {
  Pose2 pose;               // robot, map frame
  Twist2 velocity;          // body velocity from odometry
  const Eigen::Vector2f* path = nullptr;  // map frame, from near the robot toward the goal
  std::size_t path_size = 0;
  bool path_ends_at_goal = true;  // last point is the final goal (stop there), else horizon end
  bool has_goal_yaw = false;      // with a final goal: also turn to goal_yaw_rad there
  float goal_yaw_rad = 0.0f;
};

enum class TebStop : std::uint8_t {
  kNone = 0,         // driving: the command follows the band
  kGoalReached,      // within tolerance of the final goal; latched until the goal changes or reset()
  kNoFeasibleBand,   // the first poses (or segments to them) come closer than the robot radius,
                     // or the commanded motion could not stop clear; held until the band has
                     // been feasible over twice the span for resume_cycles cycles
  kInvalidInput,     // NaN/Inf pose, velocity or path point, empty path, invalid clearance grid
  kInvalidConfig,    // the planner was built from a config that does not validate
  kStuck,            // moved less than stuck_distance_m for stuck_time_s while trying to drive
                     // (not a clean kNoFeasibleBand stop); latched until reset()
};

const char* to_string(TebStop s);

struct TebDiagnostics {
  float min_clearance_m = 0.0f;   // over the band's poses after optimisation (0 outside the grid)
  std::uint32_t band_size = 0;
  std::uint32_t iterations = 0;   // LM iterations run this cycle
  float initial_cost = 0.0f;      // f(B) before and after the iterations
  float final_cost = 0.0f;
  TebCostTerms final_terms;       // final_cost split by term
  bool reinitialised = false;     // the band was rebuilt from the path this cycle
  std::uint32_t detour_poses = 0; // poses moved sideways around a new obstacle before the solve
  // First checked pose (or segment end) in collision; 0: the band is clear but the commanded
  // motion (clipped by the limits) could not stop clear of an obstacle.
  std::int32_t first_collision_pose = -1;
  bool turning_to_goal_yaw = false;        // at the goal position, rotating in place
  std::uint32_t path_points_dropped = 0;   // path points beyond path_capacity (horizon shortened)
};

struct TebOutput {
  Twist2 command;  // for the next control period; zero for invalid input / config
  TebStop stop = TebStop::kNone;
  TebDiagnostics diagnostics;
};

class TebPlanner {
 public:
  // Sizes every buffer when `c` validates; otherwise every step() answers kInvalidConfig.
  explicit TebPlanner(const TebConfig& c);

  const TebConfig& config() const { return config_; }
  const char* config_error() const { return config_error_; }

  // One control cycle. `clearance`: metres from each cell centre to the nearest blocked cell
  // centre (0 in blocked cells). Never allocates.
  TebOutput step(const TebInput& in, const map::Grid<float>& clearance);

  // Forgets the band, the goal latch and the stuck window: the next step() rebuilds from the path.
  void reset();

  // The band after the last step() (pose 0 is the robot), for display and tests.
  std::size_t band_size() const { return band_.size(); }
  Pose2 band_pose(std::size_t i) const;

 private:
  bool input_valid(const TebInput& in, const map::Grid<float>& clearance) const;
  bool build_window(const TebInput& in, const map::Grid<float>& clearance, TebDiagnostics& d);
  void init_band(const TebInput& in);
  bool shift_band(const TebInput& in);  // false: the robot is not near the band any more
  void resize_band(std::size_t n);
  void unwind_turns();
  bool knotted() const;
  std::size_t desired_size(const TebInput& in) const;
  std::uint32_t seed_detours(const map::Grid<float>& clearance, const TebProblem& problem);
  bool feasible(const map::Grid<float>& clearance, std::int32_t* first_bad) const;
  bool update_stuck(double x, double y, bool driving);
  bool stop_path_clear(const Pose2& pose, const Twist2& cmd, const map::Grid<float>& clearance) const;
  Twist2 limit(const Twist2& want, const Twist2& current) const;
  Twist2 brake(const Twist2& current) const;

  TebConfig config_;
  const char* config_error_ = nullptr;
  TebOptimizer optimizer_;
  FixedVector<Pose2d> band_;
  FixedVector<Pose2d> scratch_;
  FixedVector<double> times_;         // resize_band(): cumulative time each pose needs (s)
  FixedVector<TebPathPoint> window_;  // the path from the robot's projection to the band end
  double end_x_ = 0.0, end_y_ = 0.0;  // band end target this cycle (metres)
  double end_yaw_ = 0.0;              // path direction there, or the goal yaw
  bool end_is_goal_ = false;
  bool tie_end_yaw_ = false;

  bool blocked_ = false;  // stopped with kNoFeasibleBand and not yet resumed
  std::uint32_t feasible_streak_ = 0;  // feasible cycles since, while blocked_
  bool goal_latched_ = false;
  double latched_x_ = 0.0, latched_y_ = 0.0;
  bool stuck_latched_ = false;
  double stuck_x_ = 0.0, stuck_y_ = 0.0, stuck_elapsed_s_ = 0.0;
  bool stuck_window_open_ = false;
  bool stuck_blocked_seen_ = false;  // the window saw a kNoFeasibleBand cycle
  bool stuck_dithered_ = false;      // ... and a driving cycle after it
};

}  // namespace stereonav::plan
