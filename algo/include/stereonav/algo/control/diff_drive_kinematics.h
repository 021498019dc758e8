// Differential-drive kinematics: body twist (v m/s forward, w rad/s counter-clockwise) <-> the two
// controller axes' speeds in turns/s (motor side). Axis 0 = left wheel, 1 = right wheel.
//   wheel_left  = (v - w * track/2) / (2 pi r)   [wheel turns/s]
//   wheel_right = (v + w * track/2) / (2 pi r)
//   axis_i      = wheel_i * gear_ratio * direction_i
#pragma once

#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::control {

struct DiffDriveConfig {
  double wheel_radius_m = 0.08;
  double track_width_m = 0.40;        // distance between the wheels' contact points
  double gear_ratio = 1.0;            // axis (motor) turns per wheel turn
  double direction[2] = {1.0, -1.0};  // +1 / -1: axis turns positive when the wheel rolls forward
  double max_axis_turns_s = 10.0;     // per-axis speed limit; both scaled together beyond it
};

// The first invalid field: radius, track, gear ratio and max speed must be finite and > 0, the
// directions exactly +1 or -1.
ConfigError validate(const DiffDriveConfig& c);


class DiffDriveKinematics {
 public:
  explicit DiffDriveKinematics(const DiffDriveConfig& c) : c_(c) {}
  // Axis speeds for a twist. When one axis would exceed max_axis_turns_s both are scaled by the
  // same factor (the path's curvature is kept); returns true when it scaled. Non-finite input ->
  // zeros, returns true.
  bool to_axis(const Twist2d& t, double axis_turns_s[2]) const;
  // The twist that axis speeds (or axis position increments, in turns) produce.
  Twist2d from_axis(const double axis_turns_s[2]) const;
  // Wheel ground travel (metres) of each wheel for axis increments (turns).
  void axis_to_wheel_m(const double axis_turns[2], double wheel_m[2]) const;
  const DiffDriveConfig& config() const { return c_; }

 private:
  DiffDriveConfig c_;
};

}  // namespace stereonav::control
