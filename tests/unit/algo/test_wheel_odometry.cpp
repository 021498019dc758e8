// Wheel odometry: encoder positions (axis turns) -> pose, exact on arcs, robust to resets.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stereonav/algo/common/angle.h"
#include "stereonav/algo/control/wheel_odometry.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::control {
namespace {

constexpr std::int64_t kMs = 1000000;

DiffDriveConfig cfg() {
  DiffDriveConfig c;
  c.wheel_radius_m = 1.0 / (2.0 * kPi);  // 1 wheel turn = 1 m
  c.track_width_m = 0.5;
  c.gear_ratio = 2.0;                    // 2 axis turns per wheel turn
  c.direction[0] = 1.0;
  c.direction[1] = -1.0;
  return c;
}

TEST(WheelOdometry, FirstSampleOnlySetsTheReference) {
  WheelOdometry odo(cfg());
  const double p[2] = {100.0, -50.0};
  EXPECT_TRUE(odo.update(p, 0));
  EXPECT_EQ(odo.pose().x_m, 0.0);
  EXPECT_EQ(odo.pose().y_m, 0.0);
}

TEST(WheelOdometry, StraightLine) {
  WheelOdometry odo(cfg());
  double p[2] = {0.0, 0.0};
  odo.update(p, 0);
  for (int i = 1; i <= 100; ++i) {
    p[0] = 0.02 * i;   // axis turns: 1 cm of wheel travel per step
    p[1] = -0.02 * i;
    ASSERT_TRUE(odo.update(p, i * 10 * kMs));
  }
  EXPECT_NEAR(odo.pose().x_m, 1.0, 1e-9);
  EXPECT_NEAR(odo.pose().y_m, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().v_mps, 1.0, 1e-9);
}

TEST(WheelOdometry, QuarterCircleLeftIsExact) {
  // Radius R = 1 m: left wheel on R - 0.25, right on R + 0.25; a quarter turn ends at (1, 1).
  WheelOdometry odo(cfg());
  double p[2] = {0.0, 0.0};
  odo.update(p, 0);
  const double arc = 0.5 * kPi;
  const int steps = 7;  // few, big steps: exact arc integration must not care
  for (int i = 1; i <= steps; ++i) {
    const double s = arc * i / steps;
    p[0] = (s * 0.75) * 2.0;
    p[1] = -(s * 1.25) * 2.0;
    ASSERT_TRUE(odo.update(p, i * 100 * kMs));
  }
  EXPECT_NEAR(odo.pose().x_m, 1.0, 1e-9);
  EXPECT_NEAR(odo.pose().y_m, 1.0, 1e-9);
  EXPECT_NEAR(odo.pose().yaw_rad, 0.5 * kPi, 1e-9);
  EXPECT_NEAR(odo.pose().as_pose2().yaw_rad, static_cast<float>(0.5 * kPi), 1e-6);
}

TEST(WheelOdometry, YawWrapsIntoMinusPiPi) {
  WheelOdometry odo(cfg());
  double p[2] = {0.0, 0.0};
  odo.update(p, 0);
  // Spin on the spot by 1.5 turns in 30 steps.
  for (int i = 1; i <= 30; ++i) {
    const double s = 0.25 * 3.0 * kPi * i / 30.0;  // wheel travel for yaw = 3 pi
    p[0] = -s * 2.0;
    p[1] = -s * 2.0;
    odo.update(p, i * 10 * kMs);
  }
  EXPECT_NEAR(std::fabs(odo.pose().yaw_rad), kPi, 1e-9);
  EXPECT_NEAR(odo.pose().x_m, 0.0, 1e-9);
}

TEST(WheelOdometry, ImplausibleJumpIsRejectedAndReReferenced) {
  WheelOdometry odo(cfg(), 50.0);
  double p[2] = {0.0, 0.0};
  odo.update(p, 0);
  p[0] = 1000.0;  // an encoder reset / wrap, 10 ms later
  EXPECT_FALSE(odo.update(p, 10 * kMs));
  EXPECT_EQ(odo.pose().x_m, 0.0);
  EXPECT_EQ(odo.rejected(), 1u);
  p[0] = 1000.02;
  p[1] = -0.02;
  EXPECT_TRUE(odo.update(p, 20 * kMs));
  EXPECT_NEAR(odo.pose().x_m, 0.01, 1e-9);
}

TEST(WheelOdometry, UpdateDoesNotAllocate) {
  WheelOdometry odo(cfg());
  double p[2] = {0.0, 0.0};
  hal::alloc_guard::Scope scope;
  for (int i = 0; i < 1000; ++i) {
    p[0] += 0.01;
    p[1] -= 0.012;
    odo.update(p, i * 10 * kMs);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(WheelOdometry, NonFiniteOrOldSamplesAreRejected) {
  WheelOdometry odo(cfg());
  double p[2] = {0.0, 0.0};
  odo.update(p, 10 * kMs);
  p[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(odo.update(p, 20 * kMs));
  p[0] = 0.01;
  EXPECT_FALSE(odo.update(p, 10 * kMs));  // time did not move
  EXPECT_EQ(odo.rejected(), 2u);
}

}  // namespace
}  // namespace stereonav::control
