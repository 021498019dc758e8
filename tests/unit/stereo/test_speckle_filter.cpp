// The allocation-free speckle filter: the same image as cv::filterSpeckles on piecewise-smooth
// disparities with holes and speckles (every blob size and step threshold around the limits), on a
// real matcher output (Middlebury cones), strides wider than the image, no allocation per frame.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "shared_data.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/stereo/disparity_matcher.h"
#include "stereonav/stereo/speckle_filter.h"

namespace stereonav::stereo {
namespace {

constexpr std::int16_t kNone = -16;  // the matchers' "no match" (BlockMatcher::kNoMatch)

// Planes of slowly varying disparity with steps between them, holes, and blobs of 1..40 pixels
// of random values: every kind of region the filter keeps or clears.
cv::Mat scene(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  cv::Mat d(h, w, CV_16S);
  std::uniform_int_distribution<int> plane(0, 5), jitter(-20, 20), coin(0, 99), level(0, 2000);
  const int a = plane(rng) + 1, b = plane(rng) + 1;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int region = (x * a / w + y * b / h) % 3;
      d.at<std::int16_t>(y, x) = static_cast<std::int16_t>(200 + region * 300 + x / 7 + jitter(rng) / 4);
    }
  }
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), side(1, 7);
  for (int k = 0; k < w * h / 60; ++k) {  // blobs: a random value, or a hole
    const int x0 = px(rng), y0 = py(rng), sw = side(rng), sh = side(rng);
    const std::int16_t v = coin(rng) < 30 ? kNone : static_cast<std::int16_t>(level(rng));
    for (int y = y0; y < std::min(h, y0 + sh); ++y)
      for (int x = x0; x < std::min(w, x0 + sw); ++x) d.at<std::int16_t>(y, x) = v;
  }
  return d;
}

cv::Mat opencv(const cv::Mat& in, int max_size, int max_diff) {
  cv::Mat out = in.clone();
  cv::filterSpeckles(out, kNone, max_size, max_diff);
  return out;
}

long long ours(cv::Mat& img, int max_size, int max_diff) {
  SpeckleFilter f;
  f.init(img.cols, img.rows);
  return f.apply(img.ptr<std::int16_t>(0), img.step[0] / sizeof(std::int16_t), kNone, max_size, max_diff);
}

long long differing(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff);
}

TEST(SpeckleFilter, GivesOpenCvsImageOnSyntheticDisparities) {
  long long kept_blobs_cleared = 0, all = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const cv::Mat in = scene(seed % 2 ? 331 : 160, seed % 3 ? 123 : 97, seed);
    for (int max_size : {1, 4, 20, 100, 5000}) {
      for (int max_diff : {0, 5, 16, 32, 600}) {
        const cv::Mat want = opencv(in, max_size, max_diff);
        cv::Mat got = in.clone();
        const long long cleared = ours(got, max_size, max_diff);
        ASSERT_EQ(differing(got, want), 0) << "seed " << seed << " size " << max_size << " diff " << max_diff;
        ASSERT_EQ(cleared, differing(in, want)) << "seed " << seed;
        all += cleared;
        if (max_size == 100 && max_diff == 16) kept_blobs_cleared += cleared;
      }
    }
  }
  EXPECT_GT(kept_blobs_cleared, 0);  // the scenes do hold speckles to clear
  EXPECT_GT(all, kept_blobs_cleared);
}

TEST(SpeckleFilter, ClearsExactlyTheBlobsUpToTheSize) {
  cv::Mat d(5, 8, CV_16S, cv::Scalar(kNone));
  d(cv::Rect(0, 0, 3, 2)).setTo(100);  // 6 pixels
  d(cv::Rect(5, 0, 3, 5)).setTo(400);  // 15 pixels, one step of 16 inside: still one blob
  d(cv::Rect(5, 3, 3, 2)).setTo(416);
  d.at<std::int16_t>(4, 0) = 900;      // a single pixel
  cv::Mat six = d.clone();
  EXPECT_EQ(ours(six, 6, 16), 7);      // the 6-pixel blob and the single one
  EXPECT_EQ(six.at<std::int16_t>(0, 0), kNone);
  EXPECT_EQ(six.at<std::int16_t>(4, 0), kNone);
  EXPECT_EQ(six.at<std::int16_t>(0, 5), 400);
  cv::Mat split = d.clone();           // a step of 16 over max_diff 15 splits the 15 into 9 + 6
  EXPECT_EQ(ours(split, 6, 15), 13);
  EXPECT_EQ(split.at<std::int16_t>(0, 5), 400);
  EXPECT_EQ(split.at<std::int16_t>(4, 5), kNone);
}

TEST(SpeckleFilter, GivesOpenCvsImageOnARealMatcherOutputWithAWideStride) {
  const std::string dir = stereonav::test::shared_data("middlebury/cones/");
  STEREONAV_REQUIRE_SHARED_DATA(dir + "im2.png");
  const cv::Mat left = cv::imread(dir + "im2.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(dir + "im6.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty());
  MatcherConfig c;
  c.kind = MatcherKind::kSgm;
  c.speckle_window = 0;  // the raw output, speckles and all
  DisparityMatcher m;
  m.init(c, left.cols, left.rows);
  m.compute(left, right);
  cv::Mat wide(left.rows, left.cols + 13, CV_16S, cv::Scalar(7777));
  m.disparity().copyTo(wide(cv::Rect(0, 0, left.cols, left.rows)));
  for (int max_diff : {16, 32}) {
    const cv::Mat want = opencv(m.disparity(), 100, max_diff);
    cv::Mat got = wide.clone();
    SpeckleFilter f;
    f.init(left.cols, left.rows);
    const long long cleared = f.apply(got.ptr<std::int16_t>(0), got.step[0] / sizeof(std::int16_t), kNone, 100, max_diff);
    EXPECT_GT(cleared, 0);
    EXPECT_EQ(differing(got(cv::Rect(0, 0, left.cols, left.rows)), want), 0) << max_diff;
    EXPECT_EQ(cv::countNonZero(got.colRange(left.cols, got.cols) != 7777), 0) << "wrote past the width";
  }
}

TEST(SpeckleFilter, NeverAllocatesPerFrame) {
  const cv::Mat in = scene(331, 123, 9);
  SpeckleFilter f;
  f.init(in.cols, in.rows);
  cv::Mat img = in.clone();
  hal::alloc_guard::ProcessScope guard;
  for (int frame = 0; frame < 3; ++frame) {
    in.copyTo(img);
    f.apply(img.ptr<std::int16_t>(0), img.step[0] / sizeof(std::int16_t), kNone, 100, 32);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(SpeckleFilter, RefusesSizesItCannotIndex) {
  SpeckleFilter f;
  EXPECT_THROW(f.init(0, 10), std::invalid_argument);
  EXPECT_THROW(f.init(40000, 10), std::invalid_argument);
}

}  // namespace
}  // namespace stereonav::stereo
