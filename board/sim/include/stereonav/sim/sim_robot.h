// The simulated diff-drive body: two wheels whose speeds follow their setpoints within a wheel
// acceleration limit (the motor controllers' velocity loop), integrated exactly along arcs, plus
// pushes (a platform disturbance the wheels do not see). Allocation-free.
#pragma once

#include "stereonav/algo/common/pose2.h"

namespace stereonav::sim {

struct RobotGeometry {
  float radius_m = 0.25f;        // footprint circle (collisions)
  float height_m = 0.6f;         // boxes whose bottom is above this pass over the robot
  float track_m = 0.40f;         // wheel separation
  float wheel_radius_m = 0.08f;
  float wheel_accel_turns_s2 = 4.f;  // the motor controllers' ramp, wheel turns/s per second
};

class SimRobot {
 public:
  SimRobot(const RobotGeometry& g, const Pose2& start) : g_(g), pose_(start) {}

  // Wheel speed setpoints (turns/s at the wheel; left = 0, right = 1, + drives forward).
  void set_wheel_setpoints(double left_turns_s, double right_turns_s) {
    target_[0] = left_turns_s;
    target_[1] = right_turns_s;
  }
  // Advances the body by dt_s: wheels ramp toward their setpoints, the pose follows the arc.
  void step(double dt_s);
  // Moves the body (world frame) and turns it; the wheels keep turning as they were.
  void push(float dx_m, float dy_m, float dyaw_rad);

  const Pose2& pose() const { return pose_; }
  Twist2 twist() const;               // body velocity from the actual wheel speeds
  double wheel_turns_s(int k) const { return wheel_[k]; }
  double wheel_position_turns(int k) const { return position_[k]; }  // encoders
  double distance_m() const { return distance_m_; }  // driven, pushes excluded
  const RobotGeometry& geometry() const { return g_; }

 private:
  RobotGeometry g_;
  Pose2 pose_;
  double target_[2] = {0.0, 0.0};
  double wheel_[2] = {0.0, 0.0};
  double position_[2] = {0.0, 0.0};
  double distance_m_ = 0.0;
};

}  // namespace stereonav::sim
