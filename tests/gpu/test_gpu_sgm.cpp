// GpuSgm against the CPU SgmMatcher (the scalar reference), bit for bit: the rendered room at odd
// sizes and disparity counts that are not multiples of 32, both census windows, 4, 5 and 8 paths, the
// selection's switches, padded strides, 1280x720x128, and the Middlebury cones pair when present;
// no allocation per frame (the first included). Every test skips when no CUDA device answers.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "sgm_test_cases.h"
#include "shared_data.h"
#include "stereo_test_scene.h"
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_sgm.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav {
namespace {

using stereo::SgmCensus;
using stereo::SgmConfig;

class GpuSgm : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (!cuda::available(&why)) GTEST_SKIP() << "no CUDA device: " << why;
  }
};

cuda::GpuSgmConfig to_gpu(const SgmConfig& c) {
  namespace px = stereo::sgm_pixel;
  const px::CensusWindow window = c.census == SgmCensus::k5x5 ? px::CensusWindow::k5x5 : px::CensusWindow::kCs9x7;
  return cuda::GpuSgmConfig{c.num_disparities, c.paths, window, c.p1, c.p2, c.p2_gradient_k, c.uniqueness_ratio,
                            c.disp12_max_diff, c.median, std::size_t{1} << 30};
}

// Both matchers on views with rows `stride` bytes apart; out strides differ from the width too.
void expect_same(const SgmConfig& c, int w, int h, const std::uint8_t* left, const std::uint8_t* right,
                 std::size_t stride, const std::string& what) {
  stereo::SgmMatcher cpu;
  cpu.init(c, w, h);
  const std::size_t os = static_cast<std::size_t>(w) + 3;
  std::vector<std::int16_t> want(os * static_cast<std::size_t>(h), 1234), got(want);
  cpu.compute(left, stride, right, stride, want.data(), os);
  cuda::GpuSgm gpu;
  ASSERT_TRUE(gpu.init(to_gpu(c), w, h)) << gpu.error();
  {
    hal::alloc_guard::Scope guard;  // the first frame after init included
    ASSERT_EQ(gpu.compute(left, stride, right, stride, got.data(), os), Status::kOk) << gpu.error();
    EXPECT_EQ(guard.allocations(), 0u) << what;
  }
  std::size_t differ = 0, valid = 0, first = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * os + static_cast<std::size_t>(x);
      valid += want[i] != stereo::SgmMatcher::kNoMatch ? 1 : 0;
      if (want[i] != got[i] && differ++ == 0) first = i;
    }
  }
  EXPECT_EQ(differ, 0u) << what << ": first at x " << first % os << " y " << first / os << " cpu " << want[first]
                        << " gpu " << got[first];
  EXPECT_GT(valid, static_cast<std::size_t>(w) * static_cast<std::size_t>(h) / 2) << what;
  EXPECT_EQ(got[os - 1], 1234) << "the padding of a row is not written";
  // A second frame gives the same (nothing carried over from the first).
  std::vector<std::int16_t> again(want.size(), 1234);
  ASSERT_EQ(gpu.compute(left, stride, right, stride, again.data(), os), Status::kOk);
  EXPECT_EQ(again, got) << what;
}

TEST_F(GpuSgm, MatchesTheCpuMatcherOnTheRenderedRoom) {
  std::vector<test::SgmRoomCase> cases = test::sgm_room_cases();  // as on the host (test_sgm_pixel.cpp)
  cases.push_back({641, test::sgm_case(97, 8, SgmCensus::k5x5)});
  cases.push_back({1280, test::sgm_case(128, 4, SgmCensus::k5x5)});
  cases.push_back({1280, test::sgm_case(128, 8, SgmCensus::kCs9x7)});
  for (const auto& [w, c] : cases) {
    const test::RenderedPair p = test::render_test_pair(test::scaled_camera(w));
    const hal::ImageView l = p.left.view(), r = p.right.view();
    expect_same(c, l.width, l.height, l.data, r.data, l.stride,
                std::to_string(l.width) + "x" + std::to_string(l.height) + " nd " + std::to_string(c.num_disparities) +
                    " paths " + std::to_string(c.paths));
  }
}

TEST_F(GpuSgm, ReadsPaddedStrides) {
  const test::RenderedPair p = test::render_test_pair(test::scaled_camera(333));
  const hal::ImageView l = p.left.view(), r = p.right.view();
  const std::size_t stride = static_cast<std::size_t>(l.width) + 13;
  std::vector<std::uint8_t> left(stride * static_cast<std::size_t>(l.height), 255), right(left);
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      left[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)] = l.data[static_cast<std::size_t>(y) * l.stride + static_cast<std::size_t>(x)];
      right[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)] = r.data[static_cast<std::size_t>(y) * r.stride + static_cast<std::size_t>(x)];
    }
  }
  expect_same(test::sgm_case(61, 8, SgmCensus::kCs9x7), l.width, l.height, left.data(), right.data(), stride, "padded");
}

TEST_F(GpuSgm, MatchesTheCpuMatcherOnMiddleburyCones) {
  const std::string dir = test::shared_data("middlebury/cones/");
  STEREONAV_REQUIRE_SHARED_DATA(dir + "im2.png");
  const cv::Mat l = cv::imread(dir + "im2.png", cv::IMREAD_GRAYSCALE), r = cv::imread(dir + "im6.png", cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(l.empty());
  ASSERT_EQ(l.step, r.step);
  for (const SgmConfig& c : {test::sgm_case(64, 4, SgmCensus::k5x5), test::sgm_case(64, 8, SgmCensus::kCs9x7)}) {
    expect_same(c, l.cols, l.rows, l.data, r.data, l.step, "cones, paths " + std::to_string(c.paths));
  }
}

TEST_F(GpuSgm, RefusesWhatDoesNotFitAndRefusesFramesUntilReady) {
  cuda::GpuSgm m;
  cuda::GpuSgmConfig c;
  c.max_device_bytes = 1 << 20;
  EXPECT_FALSE(m.init(c, 640, 480));
  EXPECT_NE(m.error().find("max_device_bytes"), std::string::npos) << m.error();
  std::vector<std::uint8_t> img(640 * 480, 0);
  std::vector<std::int16_t> out(640 * 480, 0);
  EXPECT_EQ(m.compute(img.data(), 640, img.data(), 640, out.data(), 640), Status::kInvalidArgument);
  ASSERT_TRUE(m.init(cuda::GpuSgmConfig{}, 640, 480)) << m.error();  // a refused init leaves it usable
  EXPECT_EQ(m.compute(img.data(), 639, img.data(), 640, out.data(), 640), Status::kInvalidArgument);  // short stride
  EXPECT_EQ(m.compute(img.data(), 640, img.data(), 640, out.data(), 640), Status::kOk);
  EXPECT_GE(m.last_device_ms(), 0.0f);
}

}  // namespace
}  // namespace stereonav
