// Odometry -> map frame; body twist -> axis speeds (see robot_motion.h).
#include "run/robot_motion.h"

#include <cmath>

namespace stereonav::app {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

map::Pose2 odom_to_map(const map::Pose2& o, const map::Pose2& start) {
  const float c = std::cos(start.yaw_rad), s = std::sin(start.yaw_rad);
  return {start.x_m + c * o.x_m - s * o.y_m, start.y_m + s * o.x_m + c * o.y_m,
          static_cast<float>(std::remainder(static_cast<double>(o.yaw_rad + start.yaw_rad), 2.0 * kPi))};
}

SetpointOutcome axis_setpoint(const control::DiffDriveKinematics& kin, const control::BodyTwist& cmd,
                              double axis_turns_s[2]) {
  const bool finite_in = std::isfinite(cmd.v_mps) && std::isfinite(cmd.omega_radps);
  const bool scaled = kin.to_axis(cmd, axis_turns_s);
  if (!finite_in || !std::isfinite(axis_turns_s[0]) || !std::isfinite(axis_turns_s[1])) {
    axis_turns_s[0] = axis_turns_s[1] = 0.0;
    return SetpointOutcome::kRefused;
  }
  return scaled ? SetpointOutcome::kScaled : SetpointOutcome::kOk;
}

}  // namespace stereonav::app
