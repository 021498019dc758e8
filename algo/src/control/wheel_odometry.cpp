// Wheel odometry: exact arc integration of each encoder increment.
#include <cmath>

#include "stereonav/algo/common/angle.h"
#include "stereonav/algo/control/wheel_odometry.h"

namespace stereonav::control {
namespace {
double wrap(double a) {
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}
}  // namespace

void WheelOdometry::reset(const OdometryPose& pose) {
  pose_ = pose;
  have_ref_ = false;
}

bool WheelOdometry::update(const double axis_pos_turns[2], std::int64_t stamp_ns) {
  if (!std::isfinite(axis_pos_turns[0]) || !std::isfinite(axis_pos_turns[1])) {
    ++rejected_;
    return false;
  }
  if (!have_ref_) {
    ref_[0] = axis_pos_turns[0];
    ref_[1] = axis_pos_turns[1];
    pose_.stamp_ns = stamp_ns;
    have_ref_ = true;
    return true;
  }
  const double dt = static_cast<double>(stamp_ns - pose_.stamp_ns) * 1e-9;
  if (!(dt > 0.0)) {
    ++rejected_;
    return false;
  }
  const double d_axis[2] = {axis_pos_turns[0] - ref_[0], axis_pos_turns[1] - ref_[1]};
  if (std::fabs(d_axis[0]) > max_axis_turns_s_ * dt || std::fabs(d_axis[1]) > max_axis_turns_s_ * dt) {
    // An encoder reset or a wrap: re-reference without moving.
    ref_[0] = axis_pos_turns[0];
    ref_[1] = axis_pos_turns[1];
    pose_.stamp_ns = stamp_ns;
    ++rejected_;
    return false;
  }
  double d_wheel[2];
  kin_.axis_to_wheel_m(d_axis, d_wheel);
  const double ds = 0.5 * (d_wheel[0] + d_wheel[1]);
  const double dyaw = (d_wheel[1] - d_wheel[0]) / kin_.config().track_width_m;
  // Exact for a constant-curvature arc; the midpoint heading when dyaw is tiny.
  double dx, dy;
  if (std::fabs(dyaw) < 1e-9) {
    dx = ds * std::cos(pose_.yaw_rad + 0.5 * dyaw);
    dy = ds * std::sin(pose_.yaw_rad + 0.5 * dyaw);
  } else {
    const double r = ds / dyaw;
    dx = r * (std::sin(pose_.yaw_rad + dyaw) - std::sin(pose_.yaw_rad));
    dy = -r * (std::cos(pose_.yaw_rad + dyaw) - std::cos(pose_.yaw_rad));
  }
  pose_.x_m += dx;
  pose_.y_m += dy;
  pose_.yaw_rad = wrap(pose_.yaw_rad + dyaw);
  pose_.v_mps = ds / dt;
  pose_.omega_radps = dyaw / dt;
  pose_.stamp_ns = stamp_ns;
  ref_[0] = axis_pos_turns[0];
  ref_[1] = axis_pos_turns[1];
  return true;
}

}  // namespace stereonav::control
