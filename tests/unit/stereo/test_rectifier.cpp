// Rectification: the maps invert OpenCV's distortion + rectification model (round trip of a grid),
// an image distorted and unrectified analytically comes back, borders without source are 0, and
// the per-frame remap never allocates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/stereo/rectifier.h"

namespace stereonav::stereo {
namespace {

constexpr int kW = 640, kH = 480;

// A realistic, imperfect rig: different intrinsics, radial + tangential distortion, the right
// camera rotated by about a degree and 12 cm to the right.
StereoCalibration imperfect_rig() {
  StereoCalibration c;
  c.image_width = kW;
  c.image_height = kH;
  c.K1 = {520, 0, 322.5, 0, 518, 236.0, 0, 0, 1};
  c.K2 = {515, 0, 318.0, 0, 514, 243.5, 0, 0, 1};
  c.D1 = {-0.28, 0.09, 0.0008, -0.0005, 0.0};
  c.D2 = {-0.26, 0.08, -0.0006, 0.0004, 0.0};
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.006, -0.015, 0.004), R);
  for (int i = 0; i < 9; ++i) c.R[static_cast<std::size_t>(i)] = R.at<double>(i / 3, i % 3);
  c.T = {-0.12, 0.002, 0.001};
  return c;
}

// undistortPoints' default 5 iterations leave ~0.05 px with this much distortion.
const cv::TermCriteria kExact(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12);

cv::Mat matrix3(const std::array<double, 9>& a) { return cv::Mat(3, 3, CV_64F, const_cast<double*>(a.data())).clone(); }

// Raw pixel -> rectified pixel with OpenCV's model (the inverse of what the maps encode).
cv::Point2d raw_to_rectified(const StereoCalibration& c, const RectifiedGeometry& g, int eye, cv::Point2d raw) {
  std::vector<cv::Point2d> in{raw}, out;
  const cv::Mat K = matrix3(eye == 0 ? c.K1 : c.K2);
  const cv::Mat D(eye == 0 ? c.D1 : c.D2, true);
  cv::undistortPoints(in, out, K, D, cv::Mat(eye == 0 ? g.R1 : g.R2), cv::Mat(eye == 0 ? g.P1 : g.P2), kExact);
  return out[0];
}

// A smooth analytic picture of the rectified plane (low frequency: bilinear sampling is exact to
// well under a grey level).
double pattern(double u, double v) { return 127.5 + 100.0 * std::sin(u * 0.05) * std::cos(v * 0.043); }

TEST(Rectifier, MapsRoundTripThroughTheDistortionModel) {
  const StereoCalibration c = imperfect_rig();
  Rectifier r;
  r.init(c, 0.0);
  const RectifiedGeometry& g = r.geometry();
  EXPECT_NEAR(g.baseline_m, std::sqrt(0.12 * 0.12 + 0.002 * 0.002 + 0.001 * 0.001), 1e-9);
  double worst = 0;
  for (int eye = 0; eye < 2; ++eye) {
    for (int v = 10; v < kH; v += 37) {
      for (int u = 10; u < kW; u += 41) {
        const cv::Point2f raw = r.source_of(eye, u, v);
        const cv::Point2d back = raw_to_rectified(c, g, eye, cv::Point2d(raw.x, raw.y));
        worst = std::max(worst, std::hypot(back.x - u, back.y - v));
      }
    }
  }
  EXPECT_LT(worst, 0.02);  // pixels
}

TEST(Rectifier, AnUnrectifiedImageComesBack) {
  const StereoCalibration c = imperfect_rig();
  Rectifier r;
  r.init(c, 0.0);
  const RectifiedGeometry& g = r.geometry();
  for (int eye = 0; eye < 2; ++eye) {
    // Distort + unrectify: every raw pixel shows the pattern at its rectified position.
    hal::ImageBuffer raw(kW, kH, hal::PixelFormat::kMono8), rect(kW, kH, hal::PixelFormat::kMono8);
    std::vector<cv::Point2d> px, rp;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) px.emplace_back(x, y);
    const cv::Mat K = matrix3(eye == 0 ? c.K1 : c.K2);
    const cv::Mat D(eye == 0 ? c.D1 : c.D2, true);
    cv::undistortPoints(px, rp, K, D, cv::Mat(eye == 0 ? g.R1 : g.R2), cv::Mat(eye == 0 ? g.P1 : g.P2), kExact);
    for (std::size_t i = 0; i < px.size(); ++i) {
      raw.view().data[i] = static_cast<std::uint8_t>(std::lround(pattern(rp[i].x, rp[i].y)));
    }
    ASSERT_TRUE(r.rectify(eye, raw.view(), rect.view()));
    double sum = 0, worst = 0;
    int n = 0;
    for (int v = 4; v < kH - 4; ++v) {
      for (int u = 4; u < kW - 4; ++u) {
        const double e = std::fabs(rect.view().data[v * kW + u] - pattern(u, v));
        sum += e;
        worst = std::max(worst, e);
        ++n;
      }
    }
    EXPECT_LT(sum / n, 0.8) << "eye " << eye;  // grey levels
    EXPECT_LT(worst, 3.0) << "eye " << eye;
  }
}

TEST(Rectifier, PixelsWithoutSourceAreBlack) {
  Rectifier r;
  r.init(imperfect_rig(), 1.0);  // alpha 1: every source pixel kept, so the corners have none
  hal::ImageBuffer raw(kW, kH, hal::PixelFormat::kMono8), rect(kW, kH, hal::PixelFormat::kMono8);
  std::fill(raw.view().data, raw.view().data + kW * kH, 200);
  ASSERT_TRUE(r.rectify(0, raw.view(), rect.view()));
  const cv::Point2f corner = r.source_of(0, 0, 0);
  ASSERT_TRUE(corner.x < -0.5f || corner.y < -0.5f);  // the premise: no source there
  EXPECT_EQ(rect.view().data[0], 0);
  EXPECT_EQ(rect.view().data[(kH / 2) * kW + kW / 2], 200);
}

TEST(Rectifier, RefusesViewsOfAnotherSize) {
  Rectifier r;
  r.init(imperfect_rig());
  hal::ImageBuffer raw(kW, kH - 1, hal::PixelFormat::kMono8), rect(kW, kH, hal::PixelFormat::kMono8);
  EXPECT_FALSE(r.rectify(0, raw.view(), rect.view()));
  EXPECT_FALSE(r.rectify(2, rect.view(), rect.view()));
}

TEST(Rectifier, RefusesAVerticalRig) {
  StereoCalibration c = imperfect_rig();
  c.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  c.T = {0.0, -0.12, 0.0};
  Rectifier r;
  EXPECT_THROW(r.init(c), CalibrationError);
}

TEST(Rectifier, RemapNeverAllocates) {
  Rectifier r;
  r.init(imperfect_rig());
  hal::ImageBuffer l(kW, kH, hal::PixelFormat::kMono8), rr(kW, kH, hal::PixelFormat::kMono8);
  hal::ImageBuffer lo(kW, kH, hal::PixelFormat::kMono8), ro(kW, kH, hal::PixelFormat::kMono8);
  hal::alloc_guard::ProcessScope guard;
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(r.rectify(l.view(), rr.view(), lo.view(), ro.view()));
  EXPECT_EQ(guard.allocations(), 0u);
}

// The finding behind writing our own remap (docs/stereo.md): cv::remap allocates scratch on every
// call, even with preallocated output and fixed-point maps. If OpenCV stops doing so, this fails
// and the docs (and perhaps the choice) should be revisited.
TEST(Rectifier, OpenCvRemapAllocatesPerCall) {
  cv::Mat src(kH, kW, CV_8U, cv::Scalar(9)), dst(kH, kW, CV_8U), mx(kH, kW, CV_32F), my(kH, kW, CV_32F), m1, m2;
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      mx.at<float>(v, u) = u * 0.99f + 1.3f;
      my.at<float>(v, u) = v * 1.01f - 0.7f;
    }
  cv::convertMaps(mx, my, m1, m2, CV_16SC2);
  cv::remap(src, dst, m1, m2, cv::INTER_LINEAR);
  hal::alloc_guard::ProcessScope guard;
  cv::remap(src, dst, m1, m2, cv::INTER_LINEAR);
  const auto n = guard.allocations();
  std::printf("cv::remap: %llu allocations per call\n", static_cast<unsigned long long>(n));
  EXPECT_GT(n, 0u);
}

}  // namespace
}  // namespace stereonav::stereo
