// Rectification of a raw stereo pair: OpenCV stereoRectify + initUndistortRectifyMap once at init,
// then a bilinear fixed-point remap of both views per frame into caller-owned buffers.
// cv::remap allocates scratch Mats on every call (docs/stereo.md), so the per-frame remap is ours:
// the maps are converted at init into packed integer taps (source pixel + 5-bit weights, the same
// 1/32-pixel precision as OpenCV's CV_16SC2 + CV_16UC1 maps) and applied without allocating.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "stereonav/hal/camera.h"
#include "stereonav/stereo/calibration.h"

namespace stereonav::stereo {

// The rectified pair's geometry (OpenCV stereoRectify with CALIB_ZERO_DISPARITY): both views share
// f and (cx, cy); the right camera sits baseline_m along the left rectified optical +x.
struct RectifiedGeometry {
  int width = 0, height = 0;  // pixels, = the calibration's image size
  double f_px = 0.0;          // rectified focal length, pixels
  double cx_px = 0.0, cy_px = 0.0;
  double baseline_m = 0.0;
  cv::Matx33d R1, R2;         // raw camera frame -> rectified frame, left and right
  cv::Matx34d P1, P2;         // rectified projections (OpenCV)
  cv::Matx44d Q;              // disparity-to-depth (OpenCV), for reference
};

class Rectifier {
 public:
  // alpha: stereoRectify's free scaling, 0 = every rectified pixel is valid (cropped), 1 = every
  // source pixel is kept (black borders). Init-time: allocates the maps. Throws CalibrationError
  // for an invalid calibration.
  void init(const StereoCalibration& calib, double alpha = 0.0);
  const RectifiedGeometry& geometry() const { return geometry_; }

  // Rectifies one view (eye 0 = left, 1 = right): Mono8 views of the calibration size (any stride).
  // Rectified pixels whose source lies outside the raw image are 0. Never allocates. False (output
  // untouched) for a view of the wrong size or format.
  bool rectify(int eye, const hal::ImageView& raw, hal::ImageView rectified) const;
  // Both views.
  bool rectify(const hal::ImageView& left_raw, const hal::ImageView& right_raw, hal::ImageView left_rectified,
               hal::ImageView right_rectified) const;

  // The raw-image position a rectified pixel samples (what the maps say), for tests and tools.
  cv::Point2f source_of(int eye, int u, int v) const;

 private:
  // One output pixel's source: top-left tap (x, y) and weights (0..32) toward x+1 and y+1.
  // x = -1 marks a pixel with no source (written as 0).
  struct Tap {
    std::int16_t x, y;
    std::uint8_t wx, wy;
  };
  static_assert(sizeof(Tap) == 6, "packed taps: 6 bytes per rectified pixel");

  RectifiedGeometry geometry_;
  std::vector<Tap> taps_[2];
  cv::Mat map_x_[2], map_y_[2];  // float maps kept for source_of()
};

// The view of a continuous Mono8 / CV_16S cv::Mat as hal::ImageView (no copy).
hal::ImageView as_view(cv::Mat& m);
// A cv::Mat header over an ImageView's pixels (no copy); `type` CV_8U or CV_16S/CV_16U.
cv::Mat as_mat(const hal::ImageView& v, int type);

}  // namespace stereonav::stereo
