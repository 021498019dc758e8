// Stereo calibrations written by other tools, into ours (calibration.h), for
// `stereonav calibration import`. Each throws CalibrationError naming the file and key; the result
// is validated. Formats and their sources: docs/calibration.md "Importing a calibration".
#pragma once

#include <string>

#include "stereonav/stereo/calibration.h"

namespace stereonav::stereo {

// ROS camera_calibration / camera_info_manager: one camera_info YAML per camera (image_width,
// image_height, camera_matrix, distortion_model plumb_bob or rational_polynomial,
// distortion_coefficients, rectification_matrix, projection_matrix). R and T come from the
// rectification and projection matrices: R = R2^T R1, T = R2^T (P2[0,3] / P2[0,0], P2[1,3] / P2[1,1], 0).
StereoCalibration import_ros(const std::string& left_path, const std::string& right_path);

// A ZED factory calibration file (SN<serial>.conf, INI): [LEFT_CAM_<R>] and [RIGHT_CAM_<R>] with
// fx fy cx cy k1 k2 p1 p2 k3, [STEREO] with Baseline (mm), TY / TZ (mm, or TY_<R> / TZ_<R>) and the
// rotation vector RX_<R>, CV_<R>, RZ_<R> (radians). `resolution`: 2K (2208x1242), FHD (1920x1080),
// HD (1280x720) or VGA (672x376), per eye.
StereoCalibration import_zed(const std::string& conf_path, const std::string& resolution);

}  // namespace stereonav::stereo
