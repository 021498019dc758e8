// Configuration of the timed-elastic-band local planner: limits, band layout, cost weights γ_k.
// Defaults suit a small diff-drive robot (0.2 m radius, 0.5 m/s); docs/local-planner.md explains each.
#pragma once

#include <cstdint>

#include "stereonav/algo/common/config_error.h"

namespace stereonav::plan {

// γ_k of f(B). Each multiplies a squared residual in the unit named.
struct TebWeights {
  float obstacle = 200.0f;      // (m below robot_radius + margin)², at poses and segment midpoints
  float path = 1.0f;            // (m from the global path)²
  float goal = 1000.0f;         // (m, rad of the last pose from the goal / horizon end)²
  float length = 1.0f;          // (m of each pose-to-pose step)²: a short, evenly spaced band
  float smoothness = 1.0f;      // (m of second differences)², headings scaled by the robot radius
  float velocity = 100.0f;      // ((m/s), (rad/s) beyond the limits)²
  float acceleration = 10.0f;   // ((m/s²), (rad/s²) beyond the limits)²
  float kinematics = 1000.0f;   // (m): both headings agree with the chord (diff drive, no slip)
  float forward = 100.0f;       // (m of chord behind the heading)²: no unwanted reversing
};

struct TebConfig {
  std::uint32_t capacity = 64;         // poses in the band at most
  std::uint32_t path_capacity = 1024;  // global-path points kept per cycle (the horizon's worth)
  float dt_s = 0.25f;                  // fixed time between band poses
  float v_max_mps = 0.5f;              // forward
  float v_max_backward_mps = 0.0f;     // 0: the planner never reverses
  float omega_max_radps = 1.0f;
  float acc_lin_mps2 = 0.5f;
  float acc_ang_radps2 = 1.5f;
  float robot_radius_m = 0.2f;         // collision: clearance below this
  // The hard check (the first poses, the commanded stopping path) keeps radius + this: the pose
  // the robot is at drifts from the pose odometry gives, and it moves between cycles. A robot
  // already closer may turn or leave, never get closer. The run sets 0.03 (planner.collision_margin_m).
  float collision_margin_m = 0.0f;
  float clearance_margin_m = 0.15f;    // the obstacle cost starts at radius + margin
  float cruise_fraction = 0.8f;        // the band is laid out at this fraction of v_max / omega_max
  float horizon_m = 3.0f;              // how far along the path the band reaches
  TebWeights weights;
  std::uint32_t iterations = 10;       // LM iterations per cycle (fewer when converged)
  float goal_tolerance_m = 0.1f;
  float goal_yaw_tolerance_rad = 0.15f;  // used when the input gives a goal yaw
  std::uint32_t feasibility_poses = 6;   // first poses (and the segments to them) checked per cycle
  std::uint32_t resume_cycles = 5;       // after kNoFeasibleBand: feasible cycles in a row to drive on
  float control_period_s = 0.1f;         // one step() call per period
  float reinit_distance_m = 0.5f;        // band end target or robot this far from the band: rebuild
  float detour_max_m = 1.0f;             // lateral search for a way around a new obstacle
  float stuck_time_s = 10.0f;            // this long without moving stuck_distance_m, while
                                         // trying to drive: kStuck
  float stuck_distance_m = 0.1f;
};

// The first invalid field (e.g. "dt_s", "weights.obstacle"); false when valid.
ConfigError validate(const TebConfig& c);

}  // namespace stereonav::plan
