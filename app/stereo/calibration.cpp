// StereoCalibration checks: an inconsistent calibration is refused at init with the key named,
// never used to build rectification maps.
#include "stereonav/stereo/calibration.h"

#include <cmath>

namespace stereonav::stereo {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw CalibrationError(source + ": " + key + ": " + why);
}

void check_camera_matrix(const std::array<double, 9>& k, const StereoCalibration& c, const std::string& source,
                         const std::string& key) {
  for (double v : k) {
    if (!std::isfinite(v)) fail(source, key, "has a non-finite element");
  }
  if (!(k[0] > 0.0) || !(k[4] > 0.0)) fail(source, key, "focal lengths fx, fy must be positive");
  if (k[2] < 0.0 || k[2] > c.image_width || k[5] < 0.0 || k[5] > c.image_height) {
    fail(source, key, "principal point lies outside the image");
  }
  if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    fail(source, key, "is not a pinhole camera matrix (expected [fx s cx; 0 fy cy; 0 0 1])");
  }
}

void check_distortion(const std::vector<double>& d, const std::string& source, const std::string& key) {
  const std::size_t n = d.size();
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    fail(source, key, "must have 4, 5, 8, 12 or 14 coefficients, has " + std::to_string(n));
  }
  for (double v : d) {
    if (!std::isfinite(v)) fail(source, key, "has a non-finite coefficient");
  }
}

}  // namespace

double StereoCalibration::baseline_m() const { return std::sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]); }

void validate(const StereoCalibration& c, const std::string& source) {
  if (c.image_width <= 0) fail(source, "image_width", "must be a positive number of pixels");
  if (c.image_height <= 0) fail(source, "image_height", "must be a positive number of pixels");
  check_camera_matrix(c.K1, c, source, "K1");
  check_camera_matrix(c.K2, c, source, "K2");
  check_distortion(c.D1, source, "D1");
  check_distortion(c.D2, source, "D2");
  for (double v : c.R) {
    if (!std::isfinite(v)) fail(source, "R", "has a non-finite element");
  }
  // R R^T = I and det R = +1 (a reflection would flip the rectified pair).
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) dot += c.R[3 * i + k] * c.R[3 * j + k];
      if (std::fabs(dot - (i == j ? 1.0 : 0.0)) > 1e-6) fail(source, "R", "is not orthonormal");
    }
  }
  const auto& r = c.R;
  const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                     r[2] * (r[3] * r[7] - r[4] * r[6]);
  if (std::fabs(det - 1.0) > 1e-6) fail(source, "R", "has determinant " + std::to_string(det) + ", expected +1");
  for (double v : c.T) {
    if (!std::isfinite(v)) fail(source, "T", "has a non-finite element");
  }
  if (!(c.baseline_m() > 0.0)) fail(source, "T", "baseline is zero");
}

}  // namespace stereonav::stereo
