// A planar pose and velocity in the map frame (x, y metres; yaw radians, counter-clockwise from +x).
#pragma once

namespace stereonav::map {

struct Pose2 {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float yaw_rad = 0.0f;
};

// A differential-drive robot's body velocity: forward speed and turn rate.
struct Twist2 {
  float v_mps = 0.0f;
  float omega_radps = 0.0f;
};

}  // namespace stereonav::map
