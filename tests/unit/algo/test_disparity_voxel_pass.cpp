// The fused disparity -> voxel pass gives bit for bit what the two-step path gives (reprojection
// into a cloud, then the fused cloud pass): every disparity type, the depth model and the
// discontinuity test, awkward sizes and strides, overflow; bad input refused; no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "stereonav/algo/filter/disparity_voxel_pass.h"
#include "stereonav/algo/filter/filter_voxel_pass.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav::filter {
namespace {

constexpr float kBaseline = 0.12f;

// The default room rendered at w x h, as the disparity a matcher reports: f B / z in `scale`
// units (0 where there is no depth), every `stride` elements.
struct Scene {
  sim::SyntheticCloudConfig cfg;
  cloud::ReprojectParams rp;
  std::vector<std::uint16_t> u16;
  std::vector<std::int16_t> s16;
  std::vector<float> f32;
  std::size_t stride = 0;
};

Scene render(std::uint32_t w, std::uint32_t h, std::size_t pad = 0, std::uint64_t seed = 1) {
  Scene s;
  s.cfg.camera.width = w;
  s.cfg.camera.height = h;
  s.cfg.camera.fx = s.cfg.camera.fy = 700.0f * static_cast<float>(w) / 1280.0f;
  s.cfg.camera.cx = (static_cast<float>(w) - 1.0f) / 2.0f;
  s.cfg.camera.cy = (static_cast<float>(h) - 1.0f) / 2.0f;
  s.cfg.camera.baseline_m = kBaseline;
  s.cfg.seed = seed;
  cloud::PointCloud c(static_cast<std::size_t>(w) * h);
  EXPECT_TRUE(sim::render_room_cloud(s.cfg, c).ok);
  s.rp.f_px = s.cfg.camera.fx;
  s.rp.cx_px = s.cfg.camera.cx;
  s.rp.cy_px = s.cfg.camera.cy;
  s.rp.baseline_m = kBaseline;
  s.rp.max_depth_m = 20.f;
  s.stride = w + pad;
  const std::size_t n = s.stride * h;
  s.u16.assign(n, 0);
  s.s16.assign(n, -16);
  s.f32.assign(n, std::numeric_limits<float>::quiet_NaN());
  for (std::uint32_t v = 0; v < h; ++v) {
    for (std::uint32_t u = 0; u < w; ++u) {
      const float z = c.z()[static_cast<std::size_t>(v) * w + u];
      if (!std::isfinite(z)) continue;
      const float d = s.rp.f_px * kBaseline / z;
      const std::size_t i = v * s.stride + u;
      s.u16[i] = static_cast<std::uint16_t>(std::lround(d * 16.f));
      s.s16[i] = static_cast<std::int16_t>(std::lround(d * 16.f));
      s.f32[i] = d;
    }
  }
  return s;
}

DisparityImage image(const Scene& s, DisparityType t) {
  DisparityImage d;
  d.type = t;
  d.data = t == DisparityType::kUint16 ? static_cast<const void*>(s.u16.data())
           : t == DisparityType::kInt16 ? static_cast<const void*>(s.s16.data())
                                        : static_cast<const void*>(s.f32.data());
  d.stride = s.stride;
  d.width = s.cfg.camera.width;
  d.height = s.cfg.camera.height;
  d.scale = t == DisparityType::kFloat32 ? 1.f : 16.f;
  return d;
}

// The two-step path: reproject_disparity into an organized cloud, then filter_and_voxelize.
Status two_step(const DisparityImage& d, const cloud::ReprojectParams& rp, const cloud::RigidTransform& T,
                const FilterConfig& fc, VoxelGrid& grid, cloud::PointCloud& out, FilterStats& fs, VoxelStats& vs,
                cloud::ReprojectStats& rs) {
  cloud::PointCloud c(static_cast<std::size_t>(d.width) * d.height);
  Status st = Status::kOk;
  switch (d.type) {
    case DisparityType::kUint16:
      st = cloud::reproject_disparity(static_cast<const std::uint16_t*>(d.data), d.stride, d.width, d.height, d.scale,
                                      rp, c, &rs);
      break;
    case DisparityType::kInt16:
      st = cloud::reproject_disparity(static_cast<const std::int16_t*>(d.data), d.stride, d.width, d.height, d.scale,
                                      rp, c, &rs);
      break;
    case DisparityType::kFloat32:
      st = cloud::reproject_disparity(static_cast<const float*>(d.data), d.stride, d.width, d.height, rp, c, &rs);
      break;
  }
  EXPECT_EQ(st, Status::kOk);
  return filter_and_voxelize(c.view(), T, fc, grid, out, fs, vs);
}

// Both paths on the same image and settings: same status, stats, and voxels bit for bit, in order.
void expect_identical(const DisparityImage& d, const cloud::ReprojectParams& rp, const cloud::RigidTransform& T,
                      const FilterConfig& fc, std::uint32_t max_voxels, std::uint32_t min_voxels) {
  VoxelGrid ga(VoxelGridConfig{0.05f, max_voxels}), gb(VoxelGridConfig{0.05f, max_voxels});
  cloud::PointCloud fused(max_voxels), ref(max_voxels);
  FilterStats fa, fb;
  VoxelStats va, vb;
  cloud::ReprojectStats ra, rb;
  const Status sa = disparity_to_voxels(d, rp, T, fc, ga, fused, fa, va, &ra);
  const Status sb = two_step(d, rp, T, fc, gb, ref, fb, vb, rb);
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(ra.pixels, rb.pixels);
  EXPECT_EQ(ra.valid_points, rb.valid_points);
  EXPECT_EQ(fa.points_in, fb.points_in);
  EXPECT_EQ(fa.points_valid, fb.points_valid);
  EXPECT_EQ(fa.points_kept, fb.points_kept);
  EXPECT_EQ(va.overflow_points, vb.overflow_points);
  EXPECT_EQ(va.out_of_range_points, vb.out_of_range_points);
  ASSERT_EQ(va.voxels, vb.voxels);
  ASSERT_EQ(fused.size(), ref.size());
  EXPECT_GE(va.voxels, min_voxels);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < fused.size(); ++i) {
    differ += (fused.x()[i] != ref.x()[i] || fused.y()[i] != ref.y()[i] || fused.z()[i] != ref.z()[i]) ? 1u : 0u;
  }
  EXPECT_EQ(differ, 0u) << "of " << fused.size() << " voxels";
}

cloud::RigidTransform mount() { return cloud::optical_to_robot(cloud::Extrinsics{0.8f, deg_to_rad(12.f), 0.f}); }

TEST(DisparityVoxelPass, EqualsTheTwoStepPathForEveryDisparityType) {
  const Scene s = render(331, 197);  // rows not a multiple of the 256-point block
  for (const DisparityType t : {DisparityType::kUint16, DisparityType::kInt16, DisparityType::kFloat32}) {
    SCOPED_TRACE(static_cast<int>(t));
    expect_identical(image(s, t), s.rp, mount(), FilterConfig{}, 65536, 2000);
  }
}

TEST(DisparityVoxelPass, EqualsTheTwoStepPathWithTheDepthModelAndDiscontinuityTest) {
  const Scene s = render(320, 180, /*pad=*/13);
  cloud::ReprojectParams rp = s.rp;
  rp.min_disparity_px = 0.5f;
  rp.min_depth_m = 0.3f;
  rp.max_depth_m = 12.f;
  rp.filter.sigma_d_px = 0.25f;
  rp.filter.max_sigma_z_m = 0.3f;
  rp.filter.max_jump_px = 1.0f;
  rp.filter.max_jump_ratio = 0.08f;
  for (const std::uint32_t radius : {1u, 3u}) {
    rp.filter.jump_radius_px = radius;
    for (const DisparityType t : {DisparityType::kUint16, DisparityType::kInt16, DisparityType::kFloat32}) {
      SCOPED_TRACE(static_cast<int>(t));
      expect_identical(image(s, t), rp, mount(), FilterConfig{}, 65536, 1000);
    }
  }
}

TEST(DisparityVoxelPass, EqualsTheTwoStepPathAtOddShapesAndWithoutPassthrough) {
  FilterConfig no_band;
  no_band.passthrough = false;
  for (const auto& [w, h] : {std::pair<std::uint32_t, std::uint32_t>{1, 300}, {257, 1}, {256, 3}, {1000, 7}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const Scene s = render(w, h, 5);
    expect_identical(image(s, DisparityType::kUint16), s.rp, mount(), no_band, 65536, 1);
  }
}

TEST(DisparityVoxelPass, OverflowIsCountedAsTheTwoStepPathCountsIt) {
  const Scene s = render(320, 180);
  expect_identical(image(s, DisparityType::kUint16), s.rp, mount(), FilterConfig{}, 300, 300);
  VoxelGrid g(VoxelGridConfig{0.05f, 300});
  cloud::PointCloud out(300);
  FilterStats fs;
  VoxelStats vs;
  EXPECT_EQ(disparity_to_voxels(image(s, DisparityType::kUint16), s.rp, mount(), FilterConfig{}, g, out, fs, vs),
            Status::kCapacityExceeded);
  EXPECT_TRUE(vs.degraded());
  EXPECT_GT(vs.overflow_points, 0u);
}

TEST(DisparityVoxelPass, BadInputIsRefusedAndLeavesNothingBehind) {
  const Scene s = render(64, 48);
  VoxelGrid g(VoxelGridConfig{0.05f, 4096});
  cloud::PointCloud out(4096);
  FilterStats fs;
  VoxelStats vs;
  cloud::ReprojectStats rs;
  const DisparityImage good = image(s, DisparityType::kUint16);
  ASSERT_EQ(disparity_to_voxels(good, s.rp, mount(), FilterConfig{}, g, out, fs, vs, &rs), Status::kOk);
  ASSERT_GT(out.size(), 0u);
  auto refused = [&](DisparityImage d, cloud::ReprojectParams rp, FilterConfig fc) {
    const Status st = disparity_to_voxels(d, rp, mount(), fc, g, out, fs, vs, &rs);
    EXPECT_EQ(st, Status::kInvalidArgument);
    EXPECT_EQ(out.size(), 0u);
    EXPECT_EQ(fs.points_in, 0u);
    EXPECT_EQ(vs.voxels, 0u);
    EXPECT_EQ(rs.valid_points, 0u);
  };
  DisparityImage d = good;
  d.data = nullptr;
  refused(d, s.rp, FilterConfig{});
  d = good;
  d.stride = d.width - 1;
  refused(d, s.rp, FilterConfig{});
  d = good;
  d.width = 0;
  refused(d, s.rp, FilterConfig{});
  d = good;
  d.scale = 0.f;
  refused(d, s.rp, FilterConfig{});
  d.scale = std::numeric_limits<float>::quiet_NaN();
  refused(d, s.rp, FilterConfig{});
  d = good;
  d.width = 1u << 13;
  d.height = 1u << 12;  // 2^25 pixels: over VoxelGrid::kMaxFramePoints
  d.stride = d.width;
  refused(d, s.rp, FilterConfig{});
  cloud::ReprojectParams bad_rp = s.rp;
  bad_rp.baseline_m = 0.f;
  refused(good, bad_rp, FilterConfig{});
  FilterConfig bad_fc;
  bad_fc.max_range_m = -1.f;
  refused(good, s.rp, bad_fc);
}

TEST(DisparityVoxelPass, CorePipelineFromDisparityEqualsReprojectThenProcess) {
  const Scene s = render(640, 360);
  pipeline::CoreConfig cc;
  pipeline::CorePipeline a(cc), b(cc);
  const DisparityImage d = image(s, DisparityType::kUint16);
  cloud::PointCloud c(640 * 360);
  ASSERT_EQ(cloud::reproject_disparity(s.u16.data(), s.stride, 640, 360, 16.f, s.rp, c), Status::kOk);
  cloud::ReprojectStats rs;
  const Status sa = a.process_disparity(d, s.rp, mount(), nullptr, &rs);
  ASSERT_EQ(sa, b.process(c.view(), mount()));
  ASSERT_EQ(sa, Status::kOk);
  EXPECT_EQ(rs.pixels, 640u * 360u);
  EXPECT_EQ(a.frame().voxel.voxels, b.frame().voxel.voxels);
  EXPECT_EQ(a.frame().floor.inliers, b.frame().floor.inliers);
  EXPECT_EQ(a.frame().floor.plane.d, b.frame().floor.plane.d);
  EXPECT_EQ(a.frame().split.obstacle_points, b.frame().split.obstacle_points);
  EXPECT_EQ(a.frame().split.floor_points, b.frame().split.floor_points);
  EXPECT_TRUE(a.frame().floor.found);
  EXPECT_GT(a.frame().split.obstacle_points, 100u);
}

TEST(DisparityVoxelPass, SteadyStateFramesAllocateNothing) {
  ASSERT_TRUE(hal::alloc_guard::active());
  const Scene frames[2] = {render(320, 180, 0, 1), render(320, 180, 0, 2)};
  pipeline::CorePipeline p(pipeline::CoreConfig{});
  ASSERT_NE(p.process_disparity(image(frames[0], DisparityType::kUint16), frames[0].rp, mount()),
            Status::kInvalidArgument);
  const DisparityImage d[2] = {image(frames[0], DisparityType::kUint16), image(frames[1], DisparityType::kInt16)};
  hal::alloc_guard::Scope guard;
  std::uint32_t floors = 0;
  for (int i = 0; i < 200; ++i) {
    EXPECT_EQ(p.process_disparity(d[i % 2], frames[i % 2].rp, mount()), Status::kOk);
    floors += p.frame().floor.found ? 1u : 0u;
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(floors, 200u);
}

}  // namespace
}  // namespace stereonav::filter
