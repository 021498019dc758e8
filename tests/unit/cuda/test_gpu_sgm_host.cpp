// GpuSgm's host side in every build (stub or CUDA, device or not): the refusals name the rule and
// the numbers, the memory sizing is the sum of the buffers, and without a device (or without CUDA)
// init() says why and compute() refuses frames.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_sgm.h"

namespace stereonav {
namespace {

using cuda::GpuSgm;
using cuda::GpuSgmConfig;

void expect_refused(const GpuSgmConfig& c, int w, int h, const std::vector<std::string>& words) {
  const std::string why = GpuSgm::refusal(c, w, h);
  ASSERT_FALSE(why.empty()) << w << "x" << h;
  for (const std::string& word : words) EXPECT_NE(why.find(word), std::string::npos) << "'" << word << "' not in: " << why;
  GpuSgm m;
  EXPECT_FALSE(m.init(c, w, h));
  EXPECT_EQ(m.error(), why);  // the refusal comes before any device is asked for
  EXPECT_FALSE(m.ready());
}

TEST(GpuSgmHost, RefusesUnusableSettingsNamingTheNumbers) {
  GpuSgmConfig c;
  EXPECT_EQ(GpuSgm::refusal(c, 1280, 720), "");
  c.num_disparities = 1;
  expect_refused(c, 640, 480, {"num_disparities", "[2, 512]", "got 1"});
  c.num_disparities = 513;
  expect_refused(c, 640, 480, {"got 513"});
  c = GpuSgmConfig{};
  expect_refused(c, 40, 30, {"40x30", "(64)", "width"});
  expect_refused(c, 640, 7, {"640x7", "height"});
  expect_refused(c, 40000, 100, {"40000x100"});
  c.paths = 6;
  expect_refused(c, 640, 480, {"paths", "got 6"});
  c = GpuSgmConfig{};
  c.p2 = 224;
  expect_refused(c, 640, 480, {"p1 10", "p2 224", "223"});
  c.p2 = 10;
  expect_refused(c, 640, 480, {"p2 10"});
  c = GpuSgmConfig{};
  c.p2_gradient_k = 256;
  expect_refused(c, 640, 480, {"p2_gradient_k", "256"});
  c = GpuSgmConfig{};
  c.uniqueness_ratio = 100;
  expect_refused(c, 640, 480, {"uniqueness_ratio", "100"});
}

TEST(GpuSgmHost, SizesEveryBufferAndRefusesWhatExceedsTheLimit) {
  GpuSgmConfig c;
  c.num_disparities = 128;
  const std::size_t n = 1280u * 720u;
  // Views 2n, census 8n, costs n*nd, sums 2n*nd, right disparities + raw + median 6n, P2 table 512.
  EXPECT_EQ(GpuSgm::device_bytes(c, 1280, 720), n * (2 + 8 + 128 + 256 + 6) + 512);
  EXPECT_EQ(GpuSgm::device_bytes(c, 1280, 720), 368640512u);  // 352 MiB at 1280x720x128
  EXPECT_EQ(GpuSgm::host_bytes(1280, 720), 4 * n);
  c.max_device_bytes = GpuSgm::device_bytes(c, 1280, 720);
  EXPECT_EQ(GpuSgm::refusal(c, 1280, 720), "");
  c.max_device_bytes -= 1;
  expect_refused(c, 1280, 720, {"1280x720", "128 disparities", "352 MiB", "cost volume 113 MiB", "max_device_bytes 352 MiB"});
}

TEST(GpuSgmHost, WithoutADeviceInitSaysWhyAndFramesAreRefused) {
  std::string why;
  if (cuda::available(&why)) GTEST_SKIP() << "a CUDA device is present (tests/gpu/test_gpu_sgm.cpp covers it)";
  GpuSgm m;
  EXPECT_FALSE(m.ready());
  EXPECT_FALSE(m.init(GpuSgmConfig{}, 320, 240));
  EXPECT_FALSE(m.ready());
  EXPECT_FALSE(m.error().empty());
  if (!cuda::built_with_cuda()) {
    EXPECT_NE(m.error().find("built without CUDA"), std::string::npos) << m.error();
  }
  std::vector<std::uint8_t> img(320 * 240, 0);
  std::vector<std::int16_t> out(320 * 240, 7);
  EXPECT_EQ(m.compute(img.data(), 320, img.data(), 320, out.data(), 320), Status::kInvalidArgument);
  EXPECT_EQ(out[0], 7);
}

}  // namespace
}  // namespace stereonav
