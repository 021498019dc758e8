// Reprojection (eq. 1-2) against the analytic disparity of known planes, invalid pixels, limits,
// fixed-point inputs, capacity, and no allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::cloud {
namespace {

constexpr std::uint32_t kW = 97, kH = 61;  // awkward sizes
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

ReprojectParams camera() {
  ReprojectParams p;
  p.f_px = 500.f;
  p.cx_px = 48.25f;
  p.cy_px = 30.75f;
  p.baseline_m = 0.1f;
  return p;
}

// Disparity of the plane n.P = c (left optical frame) at pixel (u, v): with P = Z * r(u, v),
// r = ((u - cx)/f, (v - cy)/f, 1), Z = c / (n.r) and d = f B / Z = f B (n.r) / c.
float plane_disparity(const ReprojectParams& p, float nx, float ny, float nz, float c, float u, float v) {
  const float rx = (u - p.cx_px) / p.f_px, ry = (v - p.cy_px) / p.f_px;
  return p.f_px * p.baseline_m * (nx * rx + ny * ry + nz) / c;
}

TEST(Reproject, FrontoParallelPlaneGivesConstantDepthAndLinearXY) {
  const ReprojectParams p = camera();
  const float d = 20.f;  // Z = f B / d = 2.5 m
  std::vector<float> disp(kW * kH, d);
  PointCloud cloud(kW * kH);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(cloud.width(), kW);
  EXPECT_EQ(cloud.height(), kH);
  EXPECT_EQ(stats.valid_points, kW * kH);
  for (std::uint32_t v = 0; v < kH; ++v) {
    for (std::uint32_t u = 0; u < kW; ++u) {
      const std::size_t i = v * kW + u;
      EXPECT_NEAR(cloud.z()[i], 2.5f, 1e-6f);
      EXPECT_NEAR(cloud.x()[i], (u - p.cx_px) * 2.5f / p.f_px, 1e-6f);
      EXPECT_NEAR(cloud.y()[i], (v - p.cy_px) * 2.5f / p.f_px, 1e-6f);
    }
  }
}

TEST(Reproject, TiltedPlanePointsLieOnThePlane) {
  const ReprojectParams p = camera();
  // A floor-like plane 0.8 m below the camera, seen 20 degrees from above: n = (0, cos, -sin)
  // is not needed as a unit normal; n.P = c with n = (0.1, 0.9, 0.3), c = 0.8.
  const float nx = 0.1f, ny = 0.9f, nz = 0.3f, c = 0.8f;
  std::vector<float> disp(kW * kH);
  for (std::uint32_t v = 0; v < kH; ++v)
    for (std::uint32_t u = 0; u < kW; ++u) disp[v * kW + u] = plane_disparity(p, nx, ny, nz, c, u, v);
  PointCloud cloud(kW * kH);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!(disp[i] > 0.f)) {
      EXPECT_TRUE(std::isnan(cloud.z()[i]));  // pixels looking above the horizon: no depth
      continue;
    }
    const float on_plane = nx * cloud.x()[i] + ny * cloud.y()[i] + nz * cloud.z()[i];
    EXPECT_NEAR(on_plane, c, 1e-5f * c / std::fmin(1.f, disp[i]) + 1e-5f) << i;
    ++checked;
  }
  EXPECT_EQ(stats.valid_points, checked);
  EXPECT_GT(checked, kW * kH / 2);
}

TEST(Reproject, FixedPointMatchesFloatAndRejectsNoMatch) {
  const ReprojectParams p = camera();
  std::vector<std::int16_t> s16(kW * kH);
  std::vector<std::uint16_t> u16(kW * kH);
  std::vector<float> f(kW * kH);
  for (std::size_t i = 0; i < s16.size(); ++i) {
    s16[i] = static_cast<std::int16_t>(16 * 8 + static_cast<int>(i % 50));  // 8 .. 11.06 px
    u16[i] = static_cast<std::uint16_t>(s16[i]);
    f[i] = s16[i] / 16.f;
  }
  s16[3] = -16;  // OpenCV's "no match" with min disparity 0
  u16[3] = 0;    // a camera's "no match"
  f[3] = 0.f;
  PointCloud a(kW * kH), b(kW * kH), c(kW * kH);
  ASSERT_EQ(reproject_disparity(f.data(), kW, kW, kH, p, a), Status::kOk);
  ASSERT_EQ(reproject_disparity(s16.data(), kW, kW, kH, 16.f, p, b), Status::kOk);
  ASSERT_EQ(reproject_disparity(u16.data(), kW, kW, kH, 16.f, p, c), Status::kOk);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (i == 3) {
      EXPECT_TRUE(std::isnan(a.x()[i]) && std::isnan(a.y()[i]) && std::isnan(a.z()[i]));
      EXPECT_TRUE(std::isnan(b.z()[i]) && std::isnan(c.z()[i]));
      continue;
    }
    EXPECT_FLOAT_EQ(a.z()[i], b.z()[i]);
    EXPECT_FLOAT_EQ(a.z()[i], c.z()[i]);
    EXPECT_FLOAT_EQ(a.x()[i], b.x()[i]);
    EXPECT_FLOAT_EQ(a.y()[i], c.y()[i]);
  }
}

TEST(Reproject, StrideSkipsPaddingColumns) {
  const ReprojectParams p = camera();
  const std::size_t stride = kW + 7;
  std::vector<float> disp(stride * kH, -1.f);  // padding: would be invalid if read
  for (std::uint32_t v = 0; v < kH; ++v)
    for (std::uint32_t u = 0; u < kW; ++u) disp[v * stride + u] = 10.f;
  PointCloud cloud(kW * kH);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(disp.data(), stride, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, kW * kH);
}

TEST(Reproject, InvalidDisparitiesAndDepthLimitsGiveNaN) {
  ReprojectParams p = camera();  // f B = 50 pixel-metres
  p.min_disparity_px = 1.f;
  p.min_depth_m = 1.f;
  p.max_depth_m = 10.f;
  const float d[8] = {0.f, -3.f, kNaN, 0.5f /* below min disparity */, 1.f /* == min: invalid */,
                      4.f /* 12.5 m > max */, 100.f /* 0.5 m < min */, 25.f /* 2 m: valid */};
  PointCloud cloud(8);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(d, 8, 8, 1, p, cloud, &stats), Status::kOk);
  for (int i = 0; i < 7; ++i) {
    EXPECT_TRUE(std::isnan(cloud.x()[i]) && std::isnan(cloud.y()[i]) && std::isnan(cloud.z()[i])) << i;
  }
  EXPECT_FLOAT_EQ(cloud.z()[7], 2.f);
  EXPECT_EQ(stats.valid_points, 1u);
}

TEST(Reproject, RefusesBadParametersAndSmallClouds) {
  std::vector<float> disp(kW * kH, 10.f);
  PointCloud small(kW * kH - 1);
  EXPECT_EQ(reproject_disparity(disp.data(), kW, kW, kH, camera(), small), Status::kCapacityExceeded);
  EXPECT_EQ(small.overflow(), 1u);
  EXPECT_EQ(small.size(), 0u);
  PointCloud cloud(kW * kH);
  ReprojectParams p = camera();
  p.baseline_m = 0.f;
  EXPECT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud), Status::kInvalidArgument);
  p = camera();
  p.f_px = kNaN;
  EXPECT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud), Status::kInvalidArgument);
  p = camera();
  p.max_depth_m = 0.5f;
  p.min_depth_m = 1.f;
  EXPECT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud), Status::kInvalidArgument);
  EXPECT_EQ(reproject_disparity(disp.data(), kW - 1, kW, kH, camera(), cloud), Status::kInvalidArgument);
  std::vector<std::int16_t> s(kW * kH, 16);
  EXPECT_EQ(reproject_disparity(s.data(), kW, kW, kH, 0.f, camera(), cloud), Status::kInvalidArgument);
}

// The depth model: f B = 50 px m; sigma_d 0.5 px, bound 0.2 m -> Z^2 <= 0.2 * 50 / 0.5 = 20,
// Z <= 4.47 m. d = 12 px (Z 4.17 m, sigma 0.17 m) stays; d = 10 px (Z 5 m, sigma 0.25 m) goes.
TEST(Reproject, TheDepthUncertaintyBoundSetsTheUsableRange) {
  ReprojectParams p = camera();
  p.filter.sigma_d_px = 0.5f;
  p.filter.max_sigma_z_m = 0.2f;
  EXPECT_NEAR(usable_max_depth_m(p), std::sqrt(20.f), 1e-5f);
  std::vector<float> disp(kW * kH, 12.f);
  for (std::uint32_t i = 0; i < kW; ++i) disp[i] = 10.f;  // row 0: too far
  PointCloud cloud(kW * kH);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, static_cast<std::size_t>(kW) * (kH - 1));
  EXPECT_TRUE(std::isnan(cloud.z()[0]));
  EXPECT_NEAR(cloud.z()[kW], 50.f / 12.f, 1e-5f);
  p.max_depth_m = 3.f;  // the tighter of the two limits
  EXPECT_FLOAT_EQ(usable_max_depth_m(p), 3.f);
  p.filter.sigma_d_px = 0.f;  // no model: everything in the depth limits stays
  p.max_depth_m = std::numeric_limits<float>::infinity();
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, static_cast<std::size_t>(kW) * kH);
}

// A box edge: disparity 20 (the box) on columns < 40, 10 (the wall behind) from 40 on, and a
// smeared column 40..41 between them (15, 12) as a matcher leaves it. With the test (jump 1 px,
// radius 2), columns 38..43 touch the step and go; the smooth floor-like ramp (0.2 px per row
// and column) everywhere else stays.
TEST(Reproject, DepthDiscontinuitiesAreRejectedAndSmoothSurfacesKept) {
  ReprojectParams p = camera();
  std::vector<float> disp(kW * kH);
  for (std::uint32_t r = 0; r < kH; ++r) {
    for (std::uint32_t i = 0; i < kW; ++i) {
      float d = i < 40 ? 20.f : 10.f;
      if (i == 40) d = 15.f;
      if (i == 41) d = 12.f;
      disp[r * kW + i] = d + 0.2f * static_cast<float>(r % 3) + (i < 40 ? 0.1f * static_cast<float>(i % 4) : 0.f);
    }
  }
  PointCloud cloud(kW * kH);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, static_cast<std::size_t>(kW) * kH);  // off by default: all kept
  p.filter.max_jump_px = 1.f;
  p.filter.jump_radius_px = 2;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, static_cast<std::size_t>(kW - 6) * kH);
  for (std::uint32_t r = 0; r < kH; ++r) {
    for (std::uint32_t i = 0; i < kW; ++i) {
      const bool edge = i >= 38 && i <= 43;
      EXPECT_EQ(std::isnan(cloud.z()[r * kW + i]), edge) << i << "," << r;
    }
  }
  // A neighbour without a match is an edge too (the border of a matched region), in both types.
  std::vector<std::uint16_t> fixed(kW * kH, 160);
  fixed[10 * kW + 10] = 0;
  ASSERT_EQ(reproject_disparity(fixed.data(), kW, kW, kH, 16.f, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, static_cast<std::size_t>(kW) * kH - 5);  // the hole and its 4 neighbours at 2 px
  EXPECT_TRUE(std::isnan(cloud.z()[10 * kW + 12]));
  EXPECT_FALSE(std::isnan(cloud.z()[10 * kW + 11]));
}

// A wall seen at a slant close by: disparity 40 + 0.8 px per column (1.6 px over the 2 px radius,
// over the 1 px jump) stays with a 10 % ratio (4 px at d = 40), which still rejects a 20 -> 10 step.
TEST(Reproject, TheJumpRatioKeepsSurfacesSeenAtASlant) {
  ReprojectParams p = camera();
  p.filter.max_jump_px = 1.f;
  p.filter.jump_radius_px = 2;
  std::vector<float> disp(kW * kH);
  for (std::uint32_t r = 0; r < kH; ++r) {
    for (std::uint32_t i = 0; i < kW; ++i) disp[r * kW + i] = i < 60 ? 40.f + 0.8f * static_cast<float>(i) : 10.f;
  }
  PointCloud cloud(kW * kH);
  ReprojectStats stats;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_LT(stats.valid_points, static_cast<std::size_t>(kW - 60) * kH);  // the slant goes without the ratio
  p.filter.max_jump_ratio = 0.1f;
  ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud, &stats), Status::kOk);
  EXPECT_EQ(stats.valid_points, static_cast<std::size_t>(kW - 4) * kH);  // only columns 58..61 at the step
}

TEST(Reproject, RefusesBadFilterSettings) {
  std::vector<float> disp(kW * kH, 10.f);
  PointCloud cloud(kW * kH);
  for (int k = 0; k < 5; ++k) {
    ReprojectParams p = camera();
    if (k == 0) p.filter.sigma_d_px = -0.1f;
    if (k == 1) p.filter.max_sigma_z_m = 0.f;
    if (k == 2) p.filter.max_jump_px = -1.f;
    if (k == 3) p.filter.jump_radius_px = 0;
    if (k == 4) p.filter.max_jump_ratio = -0.1f;
    EXPECT_TRUE(validate(p)) << k;
    EXPECT_EQ(reproject_disparity(disp.data(), kW, kW, kH, p, cloud), Status::kInvalidArgument) << k;
  }
}

TEST(Reproject, NeverAllocates) {
  std::vector<std::int16_t> disp(kW * kH, 160);
  PointCloud cloud(kW * kH);
  hal::alloc_guard::Scope guard;
  ReprojectParams filtered = camera();
  filtered.filter.sigma_d_px = 0.5f;
  filtered.filter.max_jump_px = 1.f;
  for (int i = 0; i < 5; ++i) ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, 16.f, camera(), cloud), Status::kOk);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(reproject_disparity(disp.data(), kW, kW, kH, 16.f, filtered, cloud), Status::kOk);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::cloud
