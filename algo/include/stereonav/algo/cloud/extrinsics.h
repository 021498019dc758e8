// Camera mounting and the frames it connects.
//   optical frame: x right, y down, z forward (what a stereo camera and PCD files give)
//   robot frame:   x forward, y left, z up, origin on the floor (under the camera when x_m = y_m = 0)
// p_robot = R * p_optical + t, with R = Rz(yaw) * Ry(pitch) * Rx(roll) * R_optical_to_body.
#pragma once

#include <Eigen/Core>

#include "stereonav/algo/common/angle.h"  // deg_to_rad: the mounting angles are configured in degrees

namespace stereonav::cloud {

struct Extrinsics {
  float height_m = 0.0f;   // camera centre above the floor
  float pitch_rad = 0.0f;  // positive = looking down
  float roll_rad = 0.0f;   // positive = right side down (rotation about the forward axis)
  float yaw_rad = 0.0f;    // positive = looking left
  float x_m = 0.0f;        // camera ahead of the robot origin
  float y_m = 0.0f;        // camera left of the robot origin
};

struct RigidTransform {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();

  Eigen::Vector3f apply(const Eigen::Vector3f& p) const { return R * p + t; }
  RigidTransform inverse() const {
    RigidTransform inv;
    inv.R = R.transpose();
    inv.t = -(inv.R * t);
    return inv;
  }
  bool is_identity() const { return R.isIdentity(0.0f) && t.isZero(0.0f); }
};

// A plane n·p + d = 0 with unit normal n.
struct Plane {
  Eigen::Vector3f n = Eigen::Vector3f::UnitZ();
  float d = 0.0f;
  float signed_distance(const Eigen::Vector3f& p) const { return n.dot(p) + d; }
};

// The transform taking optical-frame points to the robot frame.
RigidTransform optical_to_robot(const Extrinsics& e);

// A plane given in frame A, expressed in frame B, where p_B = T * p_A.
Plane transform_plane(const Plane& plane_in_a, const RigidTransform& a_to_b);

}  // namespace stereonav::cloud
