#include "stereonav/algo/cloud/extrinsics.h"

#include <Eigen/Geometry>

namespace stereonav::cloud {

RigidTransform optical_to_robot(const Extrinsics& e) {
  // Optical axes expressed in the body frame (x fwd, y left, z up): x_opt = -y_body,
  // y_opt = -z_body, z_opt = x_body.
  Eigen::Matrix3f optical_to_body;
  optical_to_body << 0, 0, 1,
                    -1, 0, 0,
                     0, -1, 0;
  // Ry(+pitch) turns the forward axis toward -z, i.e. the camera looks down for positive pitch.
  const Eigen::Matrix3f body_to_robot =
      (Eigen::AngleAxisf(e.yaw_rad, Eigen::Vector3f::UnitZ()) *
       Eigen::AngleAxisf(e.pitch_rad, Eigen::Vector3f::UnitY()) *
       Eigen::AngleAxisf(e.roll_rad, Eigen::Vector3f::UnitX()))
          .toRotationMatrix();
  RigidTransform T;
  T.R = body_to_robot * optical_to_body;
  T.t = Eigen::Vector3f(e.x_m, e.y_m, e.height_m);
  return T;
}

Plane transform_plane(const Plane& plane_in_a, const RigidTransform& a_to_b) {
  // n_a·p_a + d_a = 0 and p_a = R^T (p_b - t)  =>  (R n_a)·p_b + (d_a - (R n_a)·t) = 0.
  Plane out;
  out.n = a_to_b.R * plane_in_a.n;
  out.d = plane_in_a.d - out.n.dot(a_to_b.t);
  return out;
}

}  // namespace stereonav::cloud
