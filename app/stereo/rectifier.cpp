// Rectification maps at init, allocation-free bilinear remap per frame (see rectifier.h).
#include "stereonav/stereo/rectifier.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

namespace stereonav::stereo {
namespace {

constexpr int kWeightBits = 5;  // 1/32 pixel, as OpenCV's INTER_BITS
constexpr int kWeightOne = 1 << kWeightBits;

cv::Mat matrix3(const std::array<double, 9>& a) { return cv::Mat(3, 3, CV_64F, const_cast<double*>(a.data())).clone(); }

bool fits(const hal::ImageView& v, int w, int h) {
  return v.data != nullptr && v.format == hal::PixelFormat::kMono8 && v.width == w && v.height == h &&
         v.stride >= static_cast<std::size_t>(w);
}

}  // namespace

hal::ImageView as_view(cv::Mat& m) {
  const hal::PixelFormat f = m.elemSize() == 2 ? hal::PixelFormat::kDisparity16 : hal::PixelFormat::kMono8;
  return hal::ImageView{m.data, m.cols, m.rows, m.step[0], f};
}

cv::Mat as_mat(const hal::ImageView& v, int type) { return cv::Mat(v.height, v.width, type, v.data, v.stride); }

void Rectifier::init(const StereoCalibration& calib, double alpha) {
  validate(calib, "calibration");
  if (calib.image_width > 32767 || calib.image_height > 32767) {
    throw CalibrationError("calibration: image_width/image_height: above 32767 pixels");
  }
  const cv::Size size(calib.image_width, calib.image_height);
  const cv::Mat K1 = matrix3(calib.K1), K2 = matrix3(calib.K2), R = matrix3(calib.R);
  const cv::Mat D1(calib.D1, true), D2(calib.D2, true);
  const cv::Mat T = (cv::Mat_<double>(3, 1) << calib.T[0], calib.T[1], calib.T[2]);
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, alpha, size);
  if (std::fabs(P2.at<double>(1, 3)) > 1e-9 * std::fabs(P2.at<double>(0, 3))) {
    throw CalibrationError("calibration: R, T: the cameras are stacked vertically; only side-by-side pairs are supported");
  }
  geometry_.width = size.width;
  geometry_.height = size.height;
  geometry_.f_px = P1.at<double>(0, 0);
  geometry_.cx_px = P1.at<double>(0, 2);
  geometry_.cy_px = P1.at<double>(1, 2);
  // P2 = [f 0 cx -f*Tx; ...] with Tx the right camera's x in the left rectified frame (negative
  // when the right camera is on the right, as in OpenCV's convention x_r = R x_l + T).
  geometry_.baseline_m = std::fabs(P2.at<double>(0, 3) / P2.at<double>(0, 0));
  geometry_.R1 = R1;
  geometry_.R2 = R2;
  geometry_.P1 = P1;
  geometry_.P2 = P2;
  geometry_.Q = Q;

  const cv::Mat* Ks[2] = {&K1, &K2};
  const cv::Mat* Ds[2] = {&D1, &D2};
  const cv::Mat* Rs[2] = {&R1, &R2};
  const cv::Mat* Ps[2] = {&P1, &P2};
  const int w = size.width, h = size.height;
  for (int eye = 0; eye < 2; ++eye) {
    cv::initUndistortRectifyMap(*Ks[eye], *Ds[eye], *Rs[eye], *Ps[eye], size, CV_32FC1, map_x_[eye], map_y_[eye]);
    std::vector<Tap>& taps = taps_[eye];
    taps.assign(static_cast<std::size_t>(w) * h, Tap{-1, -1, 0, 0});
    for (int v = 0; v < h; ++v) {
      const float* mx = map_x_[eye].ptr<float>(v);
      const float* my = map_y_[eye].ptr<float>(v);
      for (int u = 0; u < w; ++u) {
        const float x = mx[u], y = my[u];
        // A source inside the raw image's pixel area (centres at integers, edges at -0.5, w-0.5).
        if (!(x >= -0.5f && x <= w - 0.5f && y >= -0.5f && y <= h - 0.5f)) continue;
        const float xc = std::clamp(x, 0.f, static_cast<float>(w - 1));
        const float yc = std::clamp(y, 0.f, static_cast<float>(h - 1));
        int x0 = std::min(static_cast<int>(xc), std::max(w - 2, 0));
        int y0 = std::min(static_cast<int>(yc), std::max(h - 2, 0));
        int wx = static_cast<int>(std::lround((xc - x0) * kWeightOne));
        int wy = static_cast<int>(std::lround((yc - y0) * kWeightOne));
        taps[static_cast<std::size_t>(v) * w + u] =
            Tap{static_cast<std::int16_t>(x0), static_cast<std::int16_t>(y0), static_cast<std::uint8_t>(wx),
                static_cast<std::uint8_t>(wy)};
      }
    }
  }
}

bool Rectifier::rectify(int eye, const hal::ImageView& raw, hal::ImageView out) const {
  const int w = geometry_.width, h = geometry_.height;
  if (eye < 0 || eye > 1 || !fits(raw, w, h) || !fits(out, w, h) || w < 2 || h < 2) return false;
  const Tap* tap = taps_[eye].data();
  const std::uint8_t* src = raw.data;
  const std::size_t stride = raw.stride;
  for (int v = 0; v < h; ++v) {
    std::uint8_t* dst = out.data + static_cast<std::size_t>(v) * out.stride;
    for (int u = 0; u < w; ++u, ++tap) {
      const Tap t = *tap;
      if (t.x < 0) {
        dst[u] = 0;
        continue;
      }
      const std::uint8_t* p = src + static_cast<std::size_t>(t.y) * stride + t.x;
      const int ax = t.wx, ay = t.wy;
      const int top = p[0] * (kWeightOne - ax) + p[1] * ax;
      const int bottom = p[stride] * (kWeightOne - ax) + p[stride + 1] * ax;
      dst[u] = static_cast<std::uint8_t>((top * (kWeightOne - ay) + bottom * ay + (1 << (2 * kWeightBits - 1))) >>
                                         (2 * kWeightBits));
    }
  }
  return true;
}

bool Rectifier::rectify(const hal::ImageView& left_raw, const hal::ImageView& right_raw, hal::ImageView left_rectified,
                        hal::ImageView right_rectified) const {
  return rectify(0, left_raw, left_rectified) && rectify(1, right_raw, right_rectified);
}

cv::Point2f Rectifier::source_of(int eye, int u, int v) const {
  return {map_x_[eye].at<float>(v, u), map_y_[eye].at<float>(v, u)};
}

}  // namespace stereonav::stereo
