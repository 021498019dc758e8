// Frame conventions: optical (x right, y down, z forward) → robot (x forward, y left, z up).
#include <gtest/gtest.h>

#include "stereonav/algo/cloud/extrinsics.h"

namespace stereonav::cloud {
namespace {

void expect_near(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

TEST(Extrinsics, LevelCameraMapsOpticalAxesToRobotAxes) {
  const RigidTransform T = optical_to_robot(Extrinsics{1.0f});
  expect_near(T.apply({0, 0, 2}), {2, 0, 1});   // forward
  expect_near(T.apply({1, 0, 0}), {0, -1, 1});  // right
  expect_near(T.apply({0, 1, 0}), {0, 0, 0});   // down, to the floor
}

TEST(Extrinsics, PositivePitchLooksDown) {
  Extrinsics e;
  e.height_m = 1.0f;
  e.pitch_rad = deg_to_rad(45.0f);
  const RigidTransform T = optical_to_robot(e);
  // A point 1.41 m along the optical axis lands on the floor 1 m ahead.
  expect_near(T.apply({0, 0, std::sqrt(2.0f)}), {1, 0, 0});
}

TEST(Extrinsics, YawLeftAndOffsets) {
  Extrinsics e;
  e.yaw_rad = deg_to_rad(90.0f);
  e.x_m = 0.3f;
  e.y_m = -0.1f;
  expect_near(optical_to_robot(e).apply({0, 0, 1}), {0.3f, 0.9f, 0});
}

TEST(Extrinsics, RollRightSideDownTiltsTheRightAxisDown) {
  Extrinsics e;
  e.roll_rad = deg_to_rad(90.0f);
  expect_near(optical_to_robot(e).apply({1, 0, 0}), {0, 0, -1});
}

TEST(Extrinsics, InverseUndoesTransform) {
  Extrinsics e{0.7f, 0.2f, -0.05f, 0.3f, 0.1f, 0.2f};
  const RigidTransform T = optical_to_robot(e);
  const Eigen::Vector3f p(0.3f, -0.4f, 2.5f);
  expect_near(T.inverse().apply(T.apply(p)), p);
}

TEST(Extrinsics, PlaneTransformKeepsPointsOnThePlane) {
  Extrinsics e{0.8f, deg_to_rad(20.0f), 0.02f, 0.0f, 0.0f, 0.0f};
  const RigidTransform opt_to_robot = optical_to_robot(e);
  const Plane floor_robot{Eigen::Vector3f::UnitZ(), 0.0f};
  const Plane floor_opt = transform_plane(floor_robot, opt_to_robot.inverse());
  // The floor is 0.8 m from the camera, and its normal points toward the camera.
  EXPECT_NEAR(floor_opt.d, 0.8f, 1e-5f);
  for (const Eigen::Vector3f& q : {Eigen::Vector3f(1, 2, 0), Eigen::Vector3f(-3, 0.5f, 0)}) {
    EXPECT_NEAR(floor_opt.signed_distance(opt_to_robot.inverse().apply(q)), 0.0f, 1e-5f);
  }
}

}  // namespace
}  // namespace stereonav::cloud
