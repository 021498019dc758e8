// Wheel odometry: integrates the two axes' positions (turns, from the encoder estimates) into a
// planar pose in the odometry frame (x, y metres; yaw radians CCW). The first sample only sets the
// reference. An increment implying more than `max_axis_turns_s` is rejected (counted), not
// integrated: encoder resets / wrap-arounds must not teleport the robot.
#pragma once

#include <cstdint>

#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/control/diff_drive_kinematics.h"

namespace stereonav::control {

// What odometry knows at stamp_ns: the pose (yaw wrapped to (-pi, pi]) and the last increment's
// body twist, as the common types (a Pose2d and a Twist2d: either converts by reference).
struct OdometryPose : Pose2d, Twist2d {
  std::int64_t stamp_ns = 0;
  Pose2 as_pose2() const { return to_pose2(*this); }
};

class WheelOdometry {
 public:
  explicit WheelOdometry(const DiffDriveConfig& c, double max_axis_turns_s = 50.0)
      : kin_(c), max_axis_turns_s_(max_axis_turns_s) {}

  // One encoder sample (axis positions in turns, at stamp_ns). Returns false (and does not move
  // the pose) for non-finite input, time not moving forward, or an implausible jump.
  bool update(const double axis_pos_turns[2], std::int64_t stamp_ns);
  void reset(const OdometryPose& pose = {});
  const OdometryPose& pose() const { return pose_; }
  std::uint64_t rejected() const { return rejected_; }

 private:
  DiffDriveKinematics kin_;
  double max_axis_turns_s_;
  OdometryPose pose_{};
  bool have_ref_ = false;
  double ref_[2] = {0.0, 0.0};
  std::uint64_t rejected_ = 0;
};

}  // namespace stereonav::control
