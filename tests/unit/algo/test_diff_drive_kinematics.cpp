// Diff-drive kinematics: twist <-> axis turns/s with radius, track, gear ratio and direction signs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stereonav/algo/common/angle.h"
#include "stereonav/algo/control/diff_drive_kinematics.h"

namespace stereonav::control {
namespace {

DiffDriveConfig cfg() {
  DiffDriveConfig c;
  c.wheel_radius_m = 0.1;
  c.track_width_m = 0.5;
  c.gear_ratio = 10.0;
  c.direction[0] = 1.0;
  c.direction[1] = -1.0;  // the right motor is mounted mirrored
  c.max_axis_turns_s = 100.0;
  return c;
}

TEST(DiffDriveKinematics, StraightAheadTurnsBothWheelsForwardWithSigns) {
  DiffDriveKinematics k(cfg());
  double a[2];
  EXPECT_FALSE(k.to_axis({2.0 * kPi * 0.1, 0.0}, a));  // 1 wheel turn/s
  EXPECT_NEAR(a[0], 10.0, 1e-12);
  EXPECT_NEAR(a[1], -10.0, 1e-12);
}

TEST(DiffDriveKinematics, TurningOnTheSpotCounterClockwiseDrivesTheRightWheelForward) {
  DiffDriveKinematics k(cfg());
  double a[2];
  k.to_axis({0.0, 1.0}, a);  // wheel speed = w * track/2 = 0.25 m/s
  const double wheel_turns = 0.25 / (2.0 * kPi * 0.1);
  EXPECT_NEAR(a[0], -wheel_turns * 10.0, 1e-12);  // left backwards
  EXPECT_NEAR(a[1], -wheel_turns * 10.0, 1e-12);  // right forwards, mirrored motor
}

TEST(DiffDriveKinematics, RoundTripIsIdentity) {
  DiffDriveKinematics k(cfg());
  double a[2];
  k.to_axis({0.3, -0.7}, a);
  const Twist2d t = k.from_axis(a);
  EXPECT_NEAR(t.v_mps, 0.3, 1e-12);
  EXPECT_NEAR(t.omega_radps, -0.7, 1e-12);
}

TEST(DiffDriveKinematics, AxisLimitScalesBothKeepingCurvature) {
  DiffDriveConfig c = cfg();
  c.max_axis_turns_s = 5.0;
  DiffDriveKinematics k(c);
  double a[2];
  EXPECT_TRUE(k.to_axis({1.0, 1.0}, a));
  EXPECT_LE(std::fabs(a[0]), 5.0 + 1e-12);
  EXPECT_NEAR(std::fmax(std::fabs(a[0]), std::fabs(a[1])), 5.0, 1e-12);
  const Twist2d t = k.from_axis(a);
  EXPECT_NEAR(t.omega_radps / t.v_mps, 1.0, 1e-12);  // same curvature
}

TEST(DiffDriveKinematics, NonFiniteTwistGivesZero) {
  DiffDriveKinematics k(cfg());
  double a[2] = {1.0, 1.0};
  EXPECT_TRUE(k.to_axis({std::numeric_limits<double>::quiet_NaN(), 0.0}, a));
  EXPECT_EQ(a[0], 0.0);
  EXPECT_EQ(a[1], 0.0);
}

TEST(DiffDriveKinematics, ValidateRejectsBadGeometry) {
  EXPECT_FALSE(validate(cfg()));
  DiffDriveConfig c = cfg();
  c.wheel_radius_m = 0.0;
  EXPECT_STREQ(validate(c).field, "wheel_radius_m");
  c = cfg();
  c.direction[1] = 0.5;
  EXPECT_STREQ(validate(c).field, "direction");
  c = cfg();
  c.track_width_m = std::numeric_limits<double>::infinity();
  EXPECT_STREQ(validate(c).field, "track_width_m");
}

}  // namespace
}  // namespace stereonav::control
