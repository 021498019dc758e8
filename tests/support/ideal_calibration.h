// A rectified pair's calibration for tests on image pairs that come rectified (Middlebury, the PCL
// pair): no distortion, R = I, principal point at the centre, focal length `f_px`, baseline 0.1 m.
#pragma once

#include "stereonav/stereo/calibration.h"

namespace stereonav::test {

inline stereo::StereoCalibration ideal_calibration(int width, int height, double f_px) {
  stereo::StereoCalibration c;
  c.image_width = width;
  c.image_height = height;
  c.K1 = {f_px, 0, (width - 1) / 2.0, 0, f_px, (height - 1) / 2.0, 0, 0, 1};
  c.K2 = c.K1;
  c.D1 = {0, 0, 0, 0, 0};
  c.D2 = c.D1;
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.T = {-0.1, 0, 0};
  return c;
}

}  // namespace stereonav::test
