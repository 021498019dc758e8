// Odometry -> map frame; body twist -> axis speeds (see robot_motion.h).
#include "run/robot_motion.h"

#include <cmath>

#include "stereonav/algo/common/angle.h"

namespace stereonav::app {

Pose2 odom_to_map(const Pose2& o, const Pose2& start) {
  const float c = std::cos(start.yaw_rad), s = std::sin(start.yaw_rad);
  return {start.x_m + c * o.x_m - s * o.y_m, start.y_m + s * o.x_m + c * o.y_m,
          static_cast<float>(std::remainder(static_cast<double>(o.yaw_rad + start.yaw_rad), 2.0 * kPi))};
}

SetpointOutcome axis_setpoint(const control::DiffDriveKinematics& kin, const Twist2d& cmd,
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
