// Validation of the TEB planner's configuration: each rule names the field it guards.
#include <cmath>

#include "stereonav/algo/common/angle.h"
#include "stereonav/algo/plan/teb_config.h"

namespace stereonav::plan {
namespace {

bool positive(float v, float hi) { return v > 0.0f && v <= hi && std::isfinite(v); }
bool non_negative(float v, float hi) { return v >= 0.0f && v <= hi && std::isfinite(v); }

const char* validate_weights(const TebWeights& w) {
  constexpr float kMax = 1e7f;
  if (!non_negative(w.obstacle, kMax)) return "weights.obstacle";
  if (!non_negative(w.path, kMax)) return "weights.path";
  if (!positive(w.goal, kMax)) return "weights.goal";  // the band's end must be held somewhere
  if (!non_negative(w.length, kMax)) return "weights.length";
  if (!non_negative(w.smoothness, kMax)) return "weights.smoothness";
  if (!non_negative(w.velocity, kMax)) return "weights.velocity";
  if (!non_negative(w.acceleration, kMax)) return "weights.acceleration";
  if (!non_negative(w.kinematics, kMax)) return "weights.kinematics";
  if (!non_negative(w.forward, kMax)) return "weights.forward";
  return nullptr;
}

}  // namespace

ConfigError validate(const TebConfig& c) {
  if (c.capacity < 3 || c.capacity > 100000) return "capacity";
  if (c.path_capacity < 2 || c.path_capacity > 10000000) return "path_capacity";
  if (!positive(c.dt_s, 10.0f)) return "dt_s";
  if (!positive(c.v_max_mps, 100.0f)) return "v_max_mps";
  if (!non_negative(c.v_max_backward_mps, c.v_max_mps)) return "v_max_backward_mps";
  if (!positive(c.omega_max_radps, 100.0f)) return "omega_max_radps";
  if (!positive(c.acc_lin_mps2, 1000.0f)) return "acc_lin_mps2";
  if (!positive(c.acc_ang_radps2, 1000.0f)) return "acc_ang_radps2";
  if (!positive(c.robot_radius_m, 100.0f)) return "robot_radius_m";
  if (!non_negative(c.clearance_margin_m, 100.0f)) return "clearance_margin_m";
  if (!non_negative(c.collision_margin_m, 1.0f)) return "collision_margin_m";
  if (!positive(c.cruise_fraction, 1.0f)) return "cruise_fraction";
  if (!positive(c.horizon_m, 1000.0f)) return "horizon_m";
  if (const char* f = validate_weights(c.weights)) return f;
  if (c.iterations < 1 || c.iterations > 1000) return "iterations";
  if (!positive(c.goal_tolerance_m, 100.0f)) return "goal_tolerance_m";
  if (!positive(c.goal_yaw_tolerance_rad, 3.2f)) return "goal_yaw_tolerance_rad";
  if (c.feasibility_poses < 1) return "feasibility_poses";
  if (c.resume_cycles > 100000) return "resume_cycles";
  if (!positive(c.control_period_s, 10.0f)) return "control_period_s";
  if (!positive(c.reinit_distance_m, 1000.0f)) return "reinit_distance_m";
  if (!non_negative(c.detour_max_m, 100.0f)) return "detour_max_m";
  if (!positive(c.stuck_time_s, 1e6f)) return "stuck_time_s";
  if (!non_negative(c.stuck_distance_m, 100.0f)) return "stuck_distance_m";
  // The band must hold the horizon at cruise speed, a half turn in place and the speed ramps.
  const double v_ref = static_cast<double>(c.cruise_fraction) * c.v_max_mps;
  const double w_ref = static_cast<double>(c.cruise_fraction) * c.omega_max_radps;
  const double a_ref = static_cast<double>(c.cruise_fraction) * c.acc_lin_mps2;
  const double need_s = c.horizon_m / v_ref + kPi / w_ref + 2.0 * v_ref / a_ref;
  if (need_s / c.dt_s + 2.0 > static_cast<double>(c.capacity)) return "capacity";
  return nullptr;
}

}  // namespace stereonav::plan
