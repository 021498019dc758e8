// The stereo renderer: exact plane depth, disparity = f B / Z, left/right intensity consistency,
// texture contrast and its per-surface strength, the sensor model (noise sigma, the eyes' gain and
// offset, reproducible per seed and frame), range limit, and no allocation per frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/sim_camera.h"  // module_sensor()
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

// Mean and standard deviation of a Mono8 view.
void mean_std(const hal::ImageBuffer& im, double* mean, double* sd) {
  const std::uint8_t* p = im.view().data;
  const std::size_t n = static_cast<std::size_t>(im.view().width) * im.view().height;
  double s = 0, s2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    s += p[i];
    s2 += static_cast<double>(p[i]) * p[i];
  }
  *mean = s / n;
  *sd = std::sqrt(std::max(0.0, s2 / n - *mean * *mean));
}

struct Pair {
  explicit Pair(const PinholeCamera& c)
      : left(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8),
        right(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8) {}
  bool operator==(const Pair& o) const {
    const std::size_t n = static_cast<std::size_t>(left.view().stride) * left.view().height;
    return std::equal(left.view().data, left.view().data + n, o.left.view().data) &&
           std::equal(right.view().data, right.view().data + n, o.right.view().data);
  }
  hal::ImageBuffer left, right;
};

TEST(StereoRenderer, SensorNoiseHasTheModelsSigmaAndTheRightEyeItsGainAndOffset) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  const SensorModel m = module_sensor();
  r.set_sensor(m);
  Scene s = wall_at(2.f);
  s.boxes[0].texture_strength = 0.f;  // uniform mid grey: what remains is the sensor
  Pair p(c);
  r.render_pair(s, looking_forward(1.f), p.left.view(), p.right.view(), 3);
  double mean = 0, sd = 0;
  mean_std(p.left, &mean, &sd);
  EXPECT_NEAR(mean, 127.5, 0.3);
  const double sigma_left = std::sqrt(m.read_noise_dn * m.read_noise_dn + 127.5 / m.electrons_per_dn);  // 2.33
  EXPECT_NEAR(sd, sigma_left, 0.1 * sigma_left);
  mean_std(p.right, &mean, &sd);
  const double right_level = 127.5 * m.right_gain + m.right_offset_dn;  // 135.6
  EXPECT_NEAR(mean, right_level, 0.3);
  const double sigma_right = std::sqrt(m.read_noise_dn * m.read_noise_dn + right_level / m.electrons_per_dn);
  EXPECT_NEAR(sd, sigma_right, 0.1 * sigma_right);
}

TEST(StereoRenderer, NoiseIsTheSameForTheSameSeedAndFrameAndDiffersOtherwise) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  r.set_sensor(module_sensor());
  const Scene s = wall_at(2.f);
  Pair a(c), b(c), other_frame(c), other_seed(c);
  r.render_pair(s, looking_forward(1.f), a.left.view(), a.right.view(), 5);
  r.render_pair(s, looking_forward(1.f), b.left.view(), b.right.view(), 5);
  r.render_pair(s, looking_forward(1.f), other_frame.left.view(), other_frame.right.view(), 6);
  SensorModel m = module_sensor();
  m.seed = 2;
  r.set_sensor(m);
  r.render_pair(s, looking_forward(1.f), other_seed.left.view(), other_seed.right.view(), 5);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == other_frame);
  EXPECT_FALSE(a == other_seed);
  // The ideal sensor (the default) adds nothing: frames do not differ.
  r.set_sensor(SensorModel{});
  r.render_pair(s, looking_forward(1.f), a.left.view(), a.right.view(), 5);
  r.render_pair(s, looking_forward(1.f), b.left.view(), b.right.view(), 6);
  EXPECT_TRUE(a == b);
}

// Mean absolute difference of horizontal neighbours 3 px apart inside rows [v0, v1).
double local_contrast(const hal::ImageBuffer& im, std::uint32_t v0, std::uint32_t v1) {
  const hal::ImageView& w = im.view();
  double sum = 0;
  int n = 0;
  for (std::uint32_t v = v0; v < v1; ++v)
    for (int u = 3; u < w.width; ++u, ++n) sum += std::abs(w.data[v * w.stride + u] - w.data[v * w.stride + u - 3]);
  return sum / n;
}

TEST(StereoRenderer, TextureStrengthScalesTheContrastOfBoxesAndFloorPatches) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  Pair p(c);
  Scene s = wall_at(2.f);
  r.render_pair(s, looking_forward(1.f), p.left.view(), p.right.view());
  const double strong = local_contrast(p.left, 0, c.height);
  s.boxes[0].texture_strength = 0.03f;
  r.render_pair(s, looking_forward(1.f), p.left.view(), p.right.view());
  const double weak = local_contrast(p.left, 0, c.height);
  EXPECT_GT(strong, 10.0);
  EXPECT_LT(weak, 0.1 * strong);
  EXPECT_GT(weak, 0.0);  // weak, not flat
  // A floor patch under the lowest rows (the floor from 2.5 m to 5 m ahead) is as weak; the rows
  // above it (beyond 5 m) keep the floor's texture.
  Scene f;
  f.max_range_m = 1000.f;
  f.floor_patches[0] = FloorPatch{2.f, -50.f, 5.f, 50.f, 0.03f};
  f.floor_patch_count = 1;
  r.render_pair(f, looking_forward(1.f), p.left.view(), p.right.view());
  const auto row_at = [&c](float x_m) {  // the row whose ray drops 1 m at x_m ahead (inside the image)
    const auto v = static_cast<std::uint32_t>(c.cy + c.fy / x_m);
    EXPECT_LT(v, c.height);
    return std::min(v, c.height - 1);
  };
  const double in_patch = local_contrast(p.left, row_at(4.8f), row_at(2.6f));
  const double beyond = local_contrast(p.left, row_at(12.f), row_at(5.5f));
  EXPECT_LT(in_patch, 0.2 * beyond);
  std::vector<float> strength(c.width * c.height);
  r.render_texture_strength(f, looking_forward(1.f), strength.data());
  EXPECT_FLOAT_EQ(strength[row_at(3.f) * c.width + c.width / 2], 0.03f);
  EXPECT_FLOAT_EQ(strength[row_at(8.f) * c.width + c.width / 2], 1.f);
  EXPECT_TRUE(std::isnan(strength[0]));  // above the horizon: nothing
}

TEST(StereoRenderer, TheWorkerThreadRendersTheSamePairWithoutAllocating) {
  StereoRenderer one, two;
  const PinholeCamera c = small_camera();
  one.init(c);
  two.init(c);
  one.set_sensor(module_sensor());
  two.set_sensor(module_sensor());
  two.start_worker();
  two.start_worker();  // idempotent
  const Scene s = wall_at(2.f);
  Pair a(c), b(c);
  one.render_pair(s, looking_forward(1.f), a.left.view(), a.right.view(), 4);
  two.render_pair(s, looking_forward(1.f), b.left.view(), b.right.view(), 3);  // the worker's first job
  hal::alloc_guard::ProcessScope guard;  // all threads
  two.render_pair(s, looking_forward(1.f), b.left.view(), b.right.view(), 4);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_TRUE(a == b);
}

TEST(StereoRenderer, RenderingNeverAllocates) {
  StereoRenderer r;
  const PinholeCamera c = small_camera();
  r.init(c);
  r.set_sensor(module_sensor());  // the pair camera's realistic model
  hal::ImageBuffer left(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  hal::ImageBuffer right(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kMono8);
  hal::ImageBuffer disp(static_cast<int>(c.width), static_cast<int>(c.height), hal::PixelFormat::kDisparity16);
  std::vector<float> depth(c.width * c.height), strength(c.width * c.height);
  Scene s = wall_at(3.f);
  s.floor_z_m = 0.f;
  s.floor_patches[0] = FloorPatch{0.f, -1.f, 2.f, 1.f, 0.05f};
  s.floor_patch_count = 1;
  hal::alloc_guard::Scope guard;
  for (std::uint64_t frame = 0; frame < 3; ++frame) r.render_pair(s, looking_forward(1.f), left.view(), right.view(), frame);
  r.render_depth(s, looking_forward(1.f), depth.data());
  r.render_disparity(s, looking_forward(1.f), disp.view());
  r.render_texture_strength(s, looking_forward(1.f), strength.data());
  r.set_sensor(SensorModel{});
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::sim
