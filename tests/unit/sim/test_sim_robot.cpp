// The simulated diff-drive body: straight lines, arcs, the wheel ramp, pushes.
#include <gtest/gtest.h>

#include <cmath>

#include "stereonav/algo/common/angle.h"
#include "stereonav/sim/sim_robot.h"

namespace stereonav::sim {
namespace {

RobotGeometry instant() {
  RobotGeometry g;
  g.wheel_radius_m = 0.1f;
  g.track_m = 0.5f;
  g.wheel_accel_turns_s2 = 1e6f;
  return g;
}

TEST(SimRobot, EqualWheelSpeedsDriveStraightAlongTheHeading) {
  SimRobot r(instant(), {1.f, 2.f, static_cast<float>(kPi / 2)});
  const double turns = 1.0 / (2.0 * kPi * 0.1);  // 1 m/s
  r.set_wheel_setpoints(turns, turns);
  for (int k = 0; k < 100; ++k) r.step(0.01);
  EXPECT_NEAR(r.pose().x_m, 1.f, 1e-3f);
  EXPECT_NEAR(r.pose().y_m, 3.f, 1e-2f);  // 1 s at 1 m/s (the first step ramps)
  EXPECT_NEAR(r.distance_m(), 1.0, 1e-2);
  EXPECT_NEAR(r.twist().v_mps, 1.f, 1e-4f);
}

TEST(SimRobot, OppositeWheelSpeedsTurnInPlace) {
  SimRobot r(instant(), {0.f, 0.f, 0.f});
  // omega = (vr - vl) / track: 0.25 m/s each way -> 1 rad/s.
  const double turns = 0.25 / (2.0 * kPi * 0.1);
  r.set_wheel_setpoints(-turns, turns);
  for (int k = 0; k < 100; ++k) r.step(0.01);
  EXPECT_NEAR(r.pose().x_m, 0.f, 1e-6f);
  EXPECT_NEAR(r.pose().yaw_rad, 1.f, 1e-2f);
}

TEST(SimRobot, WheelsRampWithinTheAccelerationLimit) {
  RobotGeometry g = instant();
  g.wheel_accel_turns_s2 = 2.f;
  SimRobot r(g, {});
  r.set_wheel_setpoints(1.0, 1.0);
  r.step(0.1);
  EXPECT_NEAR(r.wheel_turns_s(0), 0.2, 1e-9);
  for (int k = 0; k < 10; ++k) r.step(0.1);
  EXPECT_NEAR(r.wheel_turns_s(1), 1.0, 1e-9);
}

TEST(SimRobot, APushMovesTheBodyButNotTheEncoders) {
  SimRobot r(instant(), {0.f, 0.f, 0.f});
  r.push(0.3f, -0.2f, 0.5f);
  EXPECT_FLOAT_EQ(r.pose().x_m, 0.3f);
  EXPECT_FLOAT_EQ(r.pose().y_m, -0.2f);
  EXPECT_FLOAT_EQ(r.pose().yaw_rad, 0.5f);
  EXPECT_EQ(r.wheel_position_turns(0), 0.0);
  EXPECT_EQ(r.distance_m(), 0.0);
}

}  // namespace
}  // namespace stereonav::sim
