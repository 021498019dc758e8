// The one planar pose and body twist of algo/ (x, y metres; yaw radians, counter-clockwise from +x;
// forward speed and turn rate of a differential-drive body). One template in two precisions: maps
// and the loop work in float (Pose2, Twist2), planning and odometry integrate in double (Pose2d,
// Twist2d), as each did before the four types became one.
#pragma once

namespace stereonav {

template <typename T>
struct BasicPose2 {
  T x_m = T(0);
  T y_m = T(0);
  T yaw_rad = T(0);
};

template <typename T>
struct BasicTwist2 {
  T v_mps = T(0);
  T omega_radps = T(0);
};

using Pose2 = BasicPose2<float>;
using Pose2d = BasicPose2<double>;
using Twist2 = BasicTwist2<float>;
using Twist2d = BasicTwist2<double>;

// Narrowing to the float pose (each field rounded once).
inline Pose2 to_pose2(const Pose2d& p) {
  return {static_cast<float>(p.x_m), static_cast<float>(p.y_m), static_cast<float>(p.yaw_rad)};
}

}  // namespace stereonav
