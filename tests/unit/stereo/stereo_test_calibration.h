// The calibration of stereo_test_scene.h's renderer: no distortion, R = I, the right camera
// baseline_m to the right (OpenCV convention: T = (-B, 0, 0)).
#pragma once

#include "stereonav/sim/synthetic_room.h"
#include "stereonav/stereo/calibration.h"

namespace stereonav::test {

inline stereo::StereoCalibration calibration_for(const sim::PinholeCamera& cam) {
  stereo::StereoCalibration c;
  c.image_width = static_cast<int>(cam.width);
  c.image_height = static_cast<int>(cam.height);
  c.K1 = {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1};
  c.K2 = c.K1;
  c.D1 = {0, 0, 0, 0, 0};
  c.D2 = c.D1;
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.T = {-static_cast<double>(cam.baseline_m), 0, 0};
  return c;
}

}  // namespace stereonav::test
