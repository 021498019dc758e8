// A stereo camera's calibration in OpenCV stereoCalibrate's convention: intrinsics K1/D1 (left),
// K2/D2 (right), and R, T taking a point from the left camera's frame to the right camera's frame
// (x_right = R * x_left + T), T in metres.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace stereonav::stereo {

// Thrown for a missing, malformed or inconsistent calibration; what() names the file and the key.
class CalibrationError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct StereoCalibration {
  int image_width = 0;   // pixels
  int image_height = 0;  // pixels
  std::array<double, 9> K1{};  // row-major 3x3 camera matrix, pixels
  std::vector<double> D1;      // distortion (OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4 [tx ty]]]]): 4, 5, 8, 12 or 14
  std::array<double, 9> K2{};
  std::vector<double> D2;
  std::array<double, 9> R{};   // row-major rotation, left -> right
  std::array<double, 3> T{};   // metres, left -> right
  // Optional quality figures written by `stereonav calibrate` (negative when unknown).
  double rms_reprojection_px = -1.0;
  double epipolar_error_px = -1.0;

  double baseline_m() const;  // |T|
};

// Throws CalibrationError naming `source` and the offending key when sizes are not positive, a
// camera matrix is not a valid pinhole (fx, fy > 0, principal point inside the image, bottom row
// 0 0 1), a distortion vector has an unsupported length or non-finite values, R is not a rotation
// (orthonormal, det +1, within 1e-6) or T is zero or non-finite.
void validate(const StereoCalibration& calib, const std::string& source);

// Loads OpenCV FileStorage YAML: either one file with image_width, image_height, K1, D1, K2, D2,
// R, T, or `intrinsics.yml` (M1, D1, M2, D2) + `extrinsics.yml` (R, T) as written by OpenCV's
// stereo_calib sample (then pass both paths; image size from the intrinsics' image_width /
// image_height if present, else from `fallback_width/height`). Validated; throws CalibrationError.
StereoCalibration load_calibration(const std::string& path);
StereoCalibration load_calibration_pair(const std::string& intrinsics_path, const std::string& extrinsics_path,
                                        int fallback_width = 0, int fallback_height = 0);
// Writes the single-file form (readable by cv::FileStorage and by load_calibration).
void save_calibration(const StereoCalibration& calib, const std::string& path);

}  // namespace stereonav::stereo
