// The loop's two conversions at the robot's edges: wheel odometry (its own frame, starting at 0)
// into the map frame at the configured start pose, and the gate's body twist into axis speeds.
#pragma once

#include <cstdint>

#include "stereonav/algo/control/diff_drive_kinematics.h"
#include "stereonav/algo/common/pose2.h"

namespace stereonav::app {

// Odometry starts at `start` (map frame): the odometry pose rotated by the start yaw and moved to
// the start position; the yaw wrapped to [-pi, pi].
Pose2 odom_to_map(const Pose2& odom, const Pose2& start);

enum class SetpointOutcome : std::uint8_t {
  kOk,       // converted as asked
  kScaled,   // both axes scaled to the axis limit (the curvature kept)
  kRefused,  // no finite axis speeds for this twist: zero instead (the robot holds)
};
// The axis speeds to send for `cmd`; never non-finite (a refused twist gives zeros).
SetpointOutcome axis_setpoint(const control::DiffDriveKinematics& kin, const Twist2d& cmd,
                              double axis_turns_s[2]);

}  // namespace stereonav::app
