// The stereo renderer: exact plane depth, disparity = f B / Z, left/right intensity consistency,
// texture contrast, range limit, and no allocation per frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/stereo_renderer.h"

namespace stereonav::sim {
namespace {

// Optical frame looking along world +x from `height_m` above the floor: optical z -> world x,
// optical x -> world -y, optical y -> world -z.
Eigen::Isometry3f looking_forward(float height_m) {
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  Eigen::Matrix3f r;
  r << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  t.linear() = r;
  t.translation() = Eigen::Vector3f(0, 0, height_m);
  return t;
}

PinholeCamera small_camera() {
  PinholeCamera c;
  c.width = 161;  // awkward sizes
  c.height = 97;
  c.fx = c.fy = 120.f;
  c.cx = 80.f;
  c.cy = 48.f;
  c.baseline_m = 0.1f;
  return c;
}

// A wall (thin box) facing the camera at world x = wall_x, filling the view.
Scene wall_at(float wall_x) {
  Scene s;
  s.floor_z_m = -100.f;  // out of range
  s.max_range_m = 1000.f;
  s.boxes[0].box.min_m = Eigen::Vector3f(wall_x, -50, -50);
  s.boxes[0].box.max_m = Eigen::Vector3f(wall_x + 0.1f, 50, 50);
  s.boxes[0].texture_seed = 7;
  s.box_count = 1;
  return s;
}

TEST(StereoRenderer, DepthOfAFrontoParallelWallIsExact) {
  StereoRenderer r;
  r.init(small_camera());
  const PinholeCamera& c = r.camera();
  std::vector<float> depth(c.width * c.height);
  r.render_depth(wall_at(3.f), looking_forward(1.f), depth.data());
  for (float z : depth) ASSERT_NEAR(z, 3.f, 1e-5f);
}

TEST(StereoRenderer, FloorDepthMatchesTheRayGeometry) {
  StereoRenderer r;
  r.init(small_camera());
  const PinholeCamera& c = r.camera();
  Scene s;
  s.floor_z_m = 0.f;
  s.max_range_m = 1000.f;
  std::vector<float> depth(c.width * c.height);
  r.render_depth(s, looking_forward(1.f), depth.data());
  for (std::uint32_t v = 0; v < c.height; ++v) {
    const float b = (static_cast<float>(v) - c.cy) / c.fy;  // optical y of the ray (a, b, 1)
    for (std::uint32_t u = 0; u < c.width; ++u) {
      const float z = depth[v * c.width + u];
      if (b <= 0.f) {
        EXPECT_TRUE(std::isnan(z)) << v;  // at or above the horizon
      } else {
        EXPECT_NEAR(z, 1.f / b, 1e-4f * (1.f / b)) << v;  // the ray drops 1 m after Z = 1 / b
      }
    }
  }
}

TEST(StereoRenderer, DisparityIsFocalTimesBaselineOverDepth) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  std::vector<std::uint16_t> disp(c.width * c.height, 0xFFFF);
  hal::ImageView view{reinterpret_cast<std::uint8_t*>(disp.data()), static_cast<int>(c.width),
                      static_cast<int>(c.height), c.width * 2, hal::PixelFormat::kDisparity16};
  r.render_disparity(wall_at(2.5f), looking_forward(1.f), view, 16.f);
  const float expected = c.fx * c.baseline_m / 2.5f * 16.f;  // 76.8
  for (std::uint16_t d : disp) ASSERT_EQ(d, static_cast<std::uint16_t>(std::lround(expected)));
  Scene empty;
  empty.floor_z_m = -100.f;
  empty.max_range_m = 20.f;
  r.render_disparity(empty, looking_forward(1.f), view, 16.f);
  for (std::uint16_t d : disp) ASSERT_EQ(d, 0u);  // nothing within range: no depth
}

TEST(StereoRenderer, ASurfacePointHasTheSameIntensityInBothViews) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  // f B / Z = 12 px exactly at Z = 1 m: left pixel u sees the point right pixel u - 12 sees.
  const int d = 12;
  hal::ImageBuffer left(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  hal::ImageBuffer right(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  r.render_pair(wall_at(1.f), looking_forward(1.f), left.view(), right.view());
  int compared = 0, differing = 0;
  for (std::uint32_t v = 0; v < c.height; ++v) {
    for (std::uint32_t u = d; u < c.width; ++u) {
      const int a = left.view().data[v * c.width + u], b = right.view().data[v * c.width + u - d];
      ASSERT_LE(std::abs(a - b), 1) << u << "," << v;  // rounding of nearly equal hit points
      differing += a != b;
      ++compared;
    }
  }
  EXPECT_LT(differing, compared / 100);
}

TEST(StereoRenderer, TextureHasStrongLocalContrast) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  hal::ImageBuffer left(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  hal::ImageBuffer right(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  r.render_pair(wall_at(2.f), looking_forward(1.f), left.view(), right.view());
  // Mean absolute difference between horizontal neighbours 3 px apart: what block matching sees.
  double sum = 0, mean = 0, var = 0;
  const std::uint8_t* p = left.view().data;
  const std::size_t n = c.width * c.height;
  for (std::size_t i = 0; i < n; ++i) mean += p[i];
  mean /= n;
  for (std::size_t i = 0; i < n; ++i) var += (p[i] - mean) * (p[i] - mean);
  for (std::uint32_t v = 0; v < c.height; ++v)
    for (std::uint32_t u = 3; u < c.width; ++u) sum += std::abs(p[v * c.width + u] - p[v * c.width + u - 3]);
  EXPECT_GT(std::sqrt(var / n), 30.0);
  EXPECT_GT(sum / (c.height * (c.width - 3)), 10.0);
}

TEST(StereoRenderer, BoxesOccludeTheFloorAndBeyondRangeIsEmpty) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  Scene s;
  s.max_range_m = 4.f;
  s.boxes[0].box.min_m = Eigen::Vector3f(2.f, -0.2f, 0.f);
  s.boxes[0].box.max_m = Eigen::Vector3f(2.5f, 0.2f, 2.f);
  s.box_count = 1;
  std::vector<float> depth(c.width * c.height);
  r.render_depth(s, looking_forward(1.f), depth.data());
  EXPECT_NEAR(depth[static_cast<std::size_t>(c.cy) * c.width + static_cast<std::size_t>(c.cx)], 2.f, 1e-5f);
  // The top-left corner looks over the box into empty space.
  EXPECT_TRUE(std::isnan(depth[0]));
  // A floor pixel just below the horizon lies beyond 4 m: no depth.
  EXPECT_TRUE(std::isnan(depth[(static_cast<std::size_t>(c.cy) + 2) * c.width]));
}

TEST(StereoRenderer, RenderingNeverAllocates) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  hal::ImageBuffer left(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  hal::ImageBuffer right(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  hal::ImageBuffer disp(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kDisparity16);
  std::vector<float> depth(c.width * c.height);
  const Scene s = wall_at(3.f);
  hal::alloc_guard::Scope guard;
  r.render_pair(s, looking_forward(1.f), left.view(), right.view());
  r.render_depth(s, looking_forward(1.f), depth.data());
  r.render_disparity(s, looking_forward(1.f), disp.view());
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::sim
