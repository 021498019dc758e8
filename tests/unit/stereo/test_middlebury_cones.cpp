// Accuracy on a real pair with ground truth: Middlebury 2003 "cones" (../shared/data/middlebury/,
// 450x375, already rectified; disp2.pgm = true left disparity x 4, 0 = unknown). The pair runs
// through the whole StereoPipeline with the ideal calibration of the data's README (f 1000 px,
// principal point at the centre, no distortion, R = I, T = (-0.1, 0, 0) m: rectification is the
// identity). Scored on the pixels whose true disparity is known: density = share with an estimate,
// bad = share of the estimates more than 1 px off. The semi-global matcher must be at least as
// dense as OpenCV's StereoSGBM 3-way (and >= 0.88) with no more bad pixels (issue 17).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "ideal_calibration.h"
#include "shared_data.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav::stereo {
namespace {

struct Score {
  double density = 0.0, bad = 0.0;
};


Score score(MatcherKind kind, const cv::Mat& left, const cv::Mat& right, const cv::Mat& truth, int sgm_paths = 4) {
  StereoPipelineConfig cfg;
  cfg.matcher.kind = kind;
  cfg.matcher.num_disparities = 64;
  cfg.matcher.sgm_paths = sgm_paths;
  StereoPipeline p;
  p.init(stereonav::test::ideal_calibration(left.cols, left.rows, 1000), cfg);
  cloud::PointCloud cloud(p.points_capacity());
  cv::Mat l = left.clone(), r = right.clone();
  EXPECT_EQ(p.process(as_view(l), as_view(r), cloud), Status::kOk);
  const cv::Mat& disp = p.disparity();
  std::size_t known = 0, estimated = 0, bad = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      const int t = truth.at<std::uint8_t>(y, x);
      if (t == 0) continue;
      ++known;
      const int d16 = disp.at<std::int16_t>(y, x);
      if (d16 < 0) continue;  // no match (below min_disparity 0)
      ++estimated;
      bad += std::fabs(d16 / 16.0 - t / 4.0) > 1.0 ? 1 : 0;
    }
  }
  Score s;
  s.density = static_cast<double>(estimated) / static_cast<double>(known);
  s.bad = estimated > 0 ? static_cast<double>(bad) / static_cast<double>(estimated) : 1.0;
  std::printf("%-8s %s density %.4f, bad (> 1 px) %.4f of %zu estimates\n", to_string(kind),
              kind == MatcherKind::kSgm ? (sgm_paths == 5 ? "5 paths" : "4 paths") : "", s.density, s.bad, estimated);
  return s;
}

TEST(MiddleburyCones, SemiGlobalMatcherIsDenserThanSgbmWithNoMoreBadPixels) {
  const std::string dir = stereonav::test::shared_data("middlebury/cones/");
  STEREONAV_REQUIRE_SHARED_DATA(dir + "im2.png");
  const cv::Mat left = cv::imread(dir + "im2.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "im6.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat truth = cv::imread(dir + "disp2.pgm", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(left.empty());
  ASSERT_EQ(left.size(), right.size());
  ASSERT_EQ(truth.size(), left.size());
  ASSERT_EQ(truth.type(), CV_8U);
  const Score sgbm = score(MatcherKind::kSgbm3Way, left, right, truth);
  // The default 4 paths, and the 5 paths of the one-pass route (no volume): both must hold.
  for (int paths : {4, 5}) {
    const Score sgm = score(MatcherKind::kSgm, left, right, truth, paths);
    EXPECT_GE(sgm.density, 0.88) << paths << " paths";
    EXPECT_GE(sgm.density, sgbm.density) << paths << " paths";
    EXPECT_LE(sgm.bad, sgbm.bad) << paths << " paths";
  }
}

}  // namespace
}  // namespace stereonav::stereo
