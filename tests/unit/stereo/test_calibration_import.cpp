// Calibration import (calibration_import.h) on files written the way the tools write them:
// ROS camera_calibration's camera_info pair (its R1/R2/P1/P2 computed here with OpenCV's
// stereoRectify, as camera_calibration does), a ZED factory .conf, and refusals naming the key.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "stereonav/stereo/calibration_import.h"

namespace stereonav::stereo {
namespace {

namespace fs = std::filesystem;

std::string tmp(const std::string& name) { return (fs::temp_directory_path() / ("stereonav_import_" + name)).string(); }
void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// "data: [a, b, ...]" on one line, as camera_calibration's ost.yaml writer does.
std::string flow(const cv::Mat& m) {
  std::string s = "[";
  for (int i = 0; i < m.rows * m.cols; ++i) {
    char b[40];
    std::snprintf(b, sizeof b, "%s%.17g", i ? ", " : "", m.at<double>(i / m.cols, i % m.cols));
    s += b;
  }
  return s + "]";
}
std::string camera_info(const std::string& name, const cv::Mat& K, const cv::Mat& D, const cv::Mat& R, const cv::Mat& P) {
  return "image_width: 1280\nimage_height: 720\ncamera_name: " + name + "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: " +
         flow(K) + "\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: " + flow(D) +
         "\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: " + flow(R) + "\nprojection_matrix:\n  rows: 3\n  cols: 4\n  data: " +
         flow(P) + "\n";
}

struct Rig {
  cv::Mat K1 = (cv::Mat_<double>(3, 3) << 700.0, 0, 640.5, 0, 701.0, 358.0, 0, 0, 1);
  cv::Mat K2 = (cv::Mat_<double>(3, 3) << 702.0, 0, 636.0, 0, 702.5, 362.0, 0, 0, 1);
  cv::Mat D1 = (cv::Mat_<double>(1, 5) << -0.1, 0.01, 0.001, -0.0005, 0.0);
  cv::Mat D2 = (cv::Mat_<double>(1, 5) << -0.11, 0.012, -0.0002, 0.0003, 0.0);
  cv::Mat R, T = (cv::Mat_<double>(3, 1) << -0.1198, 0.0011, -0.0023);
  Rig() { cv::Rodrigues(cv::Vec3d(0.004, -0.012, 0.002), R); }
};

TEST(CalibrationImport, RosCameraInfoPairGivesBackTheStereoExtrinsics) {
  const Rig rig;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(rig.K1, rig.D1, rig.K2, rig.D2, cv::Size(1280, 720), rig.R, rig.T, R1, R2, P1, P2, Q);
  write(tmp("left.yaml"), camera_info("left", rig.K1, rig.D1, R1, P1));
  write(tmp("right.yaml"), camera_info("right", rig.K2, rig.D2, R2, P2));
  const StereoCalibration c = import_ros(tmp("left.yaml"), tmp("right.yaml"));
  EXPECT_EQ(c.image_width, 1280);
  EXPECT_EQ(c.image_height, 720);
  for (int i = 0; i < 9; ++i) {
    EXPECT_DOUBLE_EQ(c.K1[i], rig.K1.at<double>(i / 3, i % 3));
    EXPECT_DOUBLE_EQ(c.K2[i], rig.K2.at<double>(i / 3, i % 3));
    EXPECT_NEAR(c.R[i], rig.R.at<double>(i / 3, i % 3), 1e-12) << i;
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.T[i], rig.T.at<double>(i), 1e-12) << i;
  ASSERT_EQ(c.D1.size(), 5u);
  EXPECT_DOUBLE_EQ(c.D2[1], 0.012);
}

TEST(CalibrationImport, RosListsBrokenOverLinesAreRead) {
  const Rig rig;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(rig.K1, rig.D1, rig.K2, rig.D2, cv::Size(1280, 720), rig.R, rig.T, R1, R2, P1, P2, Q);
  std::string left = camera_info("left", rig.K1, rig.D1, R1, P1);
  for (std::size_t at = left.find(", "); at != std::string::npos; at = left.find(", ", at + 40)) left.replace(at, 2, ",\n         ");
  write(tmp("left2.yaml"), left);
  write(tmp("right2.yaml"), camera_info("right", rig.K2, rig.D2, R2, P2));
  EXPECT_NEAR(import_ros(tmp("left2.yaml"), tmp("right2.yaml")).baseline_m(), cv::norm(rig.T), 1e-12);
}

TEST(CalibrationImport, RosFilesSwappedOrFisheyeAreRefusedNamingTheKey) {
  const Rig rig;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(rig.K1, rig.D1, rig.K2, rig.D2, cv::Size(1280, 720), rig.R, rig.T, R1, R2, P1, P2, Q);
  write(tmp("l.yaml"), camera_info("left", rig.K1, rig.D1, R1, P1));
  write(tmp("r.yaml"), camera_info("right", rig.K2, rig.D2, R2, P2));
  try {
    import_ros(tmp("r.yaml"), tmp("l.yaml"));
    FAIL() << "swapped files accepted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("projection_matrix"), std::string::npos) << e.what();
  }
  std::string fish = camera_info("left", rig.K1, rig.D1, R1, P1);
  fish.replace(fish.find("plumb_bob"), 9, "equidistant");
  write(tmp("fish.yaml"), fish);
  try {
    import_ros(tmp("fish.yaml"), tmp("r.yaml"));
    FAIL() << "fisheye accepted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("distortion_model"), std::string::npos) << e.what();
  }
}

constexpr const char* kZedConf =
    "[LEFT_CAM_2K]\nfx=1400.1\nfy=1400.2\ncx=1104.3\ncy=621.4\nk1=-0.17\nk2=0.027\np1=0\np2=0\nk3=0\n\n"
    "[LEFT_CAM_HD]\nfx=700.05\nfy=700.1\ncx=640.2\ncy=359.7\nk1=-0.171\nk2=0.0261\np1=0.0002\np2=-0.0003\nk3=-0.0011\n\n"
    "[RIGHT_CAM_HD]\nfx = 699.8\nfy = 699.9\ncx = 638.4\ncy = 361.1\nk1 = -0.169\nk2 = 0.0255\np1 = 0.0001\np2 = -0.0002\nk3 = -0.001\n\n"
    "[STEREO]\nBaseline=119.97\nTY_HD=0.21\nTZ_HD=-0.35\nCV_HD=0.0021\nRX_HD=-0.0008\nRZ_HD=0.0004\n\n[MISC]\nSensor_ID=1\n";

TEST(CalibrationImport, ZedConfGivesTheResolutionsIntrinsicsAndTheBaselineInMetres) {
  write(tmp("SN1.conf"), kZedConf);
  const StereoCalibration c = import_zed(tmp("SN1.conf"), "HD");
  EXPECT_EQ(c.image_width, 1280);
  EXPECT_EQ(c.image_height, 720);
  EXPECT_DOUBLE_EQ(c.K1[0], 700.05);
  EXPECT_DOUBLE_EQ(c.K1[2], 640.2);
  EXPECT_DOUBLE_EQ(c.K2[5], 361.1);  // spaces around '=' are fine
  EXPECT_DOUBLE_EQ(c.D1[4], -0.0011);
  EXPECT_DOUBLE_EQ(c.T[0], -0.11997);  // the right camera +x of the left: OpenCV's T.x < 0
  EXPECT_DOUBLE_EQ(c.T[1], 0.00021);
  EXPECT_DOUBLE_EQ(c.T[2], -0.00035);
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(-0.0008, 0.0021, 0.0004), R);  // [RX, CV, RZ] as a rotation vector
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(c.R[i], R.val[i]);
}

TEST(CalibrationImport, ZedResolutionMissingOrUnknownIsNamed) {
  write(tmp("SN2.conf"), kZedConf);
  try {
    import_zed(tmp("SN2.conf"), "2K");  // no RIGHT_CAM_2K section
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("[RIGHT_CAM_2K] fx: missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(import_zed(tmp("SN2.conf"), "4K"), CalibrationError);
}

}  // namespace
}  // namespace stereonav::stereo
