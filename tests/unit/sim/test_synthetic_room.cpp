// Tests for the synthetic stereo room cloud: determinism, coverage, geometry truth, noise, holes,
// limits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav::sim {
namespace {

struct Rendered {
  cloud::PointCloud cloud;
  std::vector<std::uint8_t> labels;
  SyntheticCloudTruth truth;
};

Rendered render(const SyntheticCloudConfig& cfg) {
  Rendered r;
  const std::size_t n = static_cast<std::size_t>(cfg.camera.width) * cfg.camera.height;
  r.cloud.reserve_at_init(n);
  r.labels.assign(n, 0xFF);
  r.truth = render_room_cloud(cfg, r.cloud, r.labels.data(), r.labels.size());
  return r;
}

SyntheticCloudConfig exact_geometry() {
  SyntheticCloudConfig cfg;
  cfg.disparity_noise_px = 0.f;
  cfg.hole_fraction = 0.f;
  return cfg;
}

// The default camera binned down to w x h: same field of view, same metric depth noise.
SyntheticCloudConfig scaled(std::uint32_t w, std::uint32_t h, SyntheticCloudConfig cfg = {}) {
  cfg.camera.width = w;
  cfg.camera.height = h;
  cfg.camera.fx = cfg.camera.fy = 700.f * static_cast<float>(w) / 1280.f;
  cfg.camera.cx = (static_cast<float>(w) - 1.f) / 2.f;
  cfg.camera.cy = (static_cast<float>(h) - 1.f) / 2.f;
  // Disparity noise in pixels shrinks with the focal length; left at 0.1 px, a 17 px focal length
  // would push some far-wall depths past max_depth.
  cfg.disparity_noise_px *= static_cast<float>(w) / 1280.f;
  return cfg;
}

// Most properties don't need 720p; a quarter of the pixels keeps the sanitizer build quick.
SyntheticCloudConfig half(SyntheticCloudConfig cfg = {}) { return scaled(640, 360, cfg); }

std::size_t count_valid(const cloud::PointCloud& c) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.size(); ++i) n += std::isnan(c.z()[i]) ? 0 : 1;
  return n;
}

bool same_bits(const cloud::PointCloud& a, const cloud::PointCloud& b) {
  const std::size_t bytes = a.size() * sizeof(float);
  return a.size() == b.size() && std::memcmp(a.x(), b.x(), bytes) == 0 &&
         std::memcmp(a.y(), b.y(), bytes) == 0 && std::memcmp(a.z(), b.z(), bytes) == 0;
}

Eigen::Vector3f point(const cloud::PointCloud& c, std::size_t i) { return {c.x()[i], c.y()[i], c.z()[i]}; }

// FNV-1a over the raw bytes of the three coordinate arrays.
[[maybe_unused]] std::uint64_t cloud_hash(const cloud::PointCloud& c) {
  std::uint64_t h = 1469598103934665603ull;
  for (const float* arr : {c.x(), c.y(), c.z()}) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(arr);
    for (std::size_t k = 0; k < c.size() * sizeof(float); ++k)
      h = (h ^ bytes[k]) * 1099511628211ull;
  }
  return h;
}

TEST(SyntheticRoom, SameSeedGivesBitIdenticalClouds) {
  const SyntheticCloudConfig cfg = half();
  const Rendered a = render(cfg);
  const Rendered b = render(cfg);
  ASSERT_TRUE(a.truth.ok);
  EXPECT_TRUE(same_bits(a.cloud, b.cloud));
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.truth.valid_points, b.truth.valid_points);
}

TEST(SyntheticRoom, DifferentSeedChangesNoiseAndHoles) {
  SyntheticCloudConfig cfg = half();
  const Rendered a = render(cfg);
  cfg.seed = 2;
  const Rendered b = render(cfg);
  std::size_t differing = 0, mask_differs = 0;
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    const bool na = std::isnan(a.cloud.z()[i]), nb = std::isnan(b.cloud.z()[i]);
    mask_differs += na != nb ? 1 : 0;
    differing += (!na && !nb && a.cloud.z()[i] != b.cloud.z()[i]) ? 1 : 0;
  }
  EXPECT_GT(differing, a.cloud.size() / 2);  // noise is per pixel, so nearly every depth moves
  EXPECT_GT(mask_differs, 1000u);            // holes land elsewhere
  EXPECT_EQ(a.truth.hole_points, b.truth.hole_points);  // but their number is set by the config
}

// Pins the exact output of the default config, so a change to the generator (or a platform whose
// arithmetic differs) is noticed. FMA contraction can legitimately change the bits, so only plain
// x86-64 (no FMA) checks the value; elsewhere determinism within the build is what is promised.
TEST(SyntheticRoom, DefaultCloudMatchesPinnedHashOnPlainX86_64) {
#if defined(__x86_64__) && !defined(__FMA__)
  const Rendered r = render(SyntheticCloudConfig{});
  EXPECT_EQ(cloud_hash(r.cloud), 0x93b07f5933bdaacaull) << std::hex << cloud_hash(r.cloud);
#else
  GTEST_SKIP() << "pinned hash only holds for x86-64 code without FMA";
#endif
}

TEST(SyntheticRoom, DefaultRoomAt720pIsAbout92PercentValid) {
  const Rendered r = render(SyntheticCloudConfig{});
  ASSERT_TRUE(r.truth.ok);
  EXPECT_EQ(r.cloud.size(), 1280u * 720u);
  EXPECT_EQ(r.cloud.width(), 1280u);
  EXPECT_EQ(r.cloud.height(), 720u);
  EXPECT_TRUE(r.cloud.view().organized());
  EXPECT_EQ(count_valid(r.cloud), r.truth.valid_points);
  EXPECT_GE(r.truth.valid_points, 840000u);
  EXPECT_LE(r.truth.valid_points, 860000u);
  // A closed room within 20 m: every ray has depth, so the holes are the only missing pixels.
  EXPECT_EQ(r.truth.out_of_range_points, 0u);
  EXPECT_EQ(r.truth.hole_points, static_cast<std::size_t>(std::lround(0.08 * 1280 * 720)));
  EXPECT_EQ(r.truth.valid_points + r.truth.hole_points, r.cloud.size());
}

TEST(SyntheticRoom, FloorWallsCeilingAndEveryBoxAreVisible) {
  const SyntheticCloudConfig cfg = half();
  const Rendered r = render(cfg);
  std::size_t per_label[256] = {};
  for (std::size_t i = 0; i < r.cloud.size(); ++i)
    if (!std::isnan(r.cloud.z()[i])) ++per_label[r.labels[i]];
  EXPECT_GT(per_label[label::kFloor], r.cloud.size() / 4);
  EXPECT_GT(per_label[label::kCeiling], 100u);
  EXPECT_GT(per_label[label::kFrontWall], 250u);
  EXPECT_GT(per_label[label::kLeftWall], 250u);
  EXPECT_GT(per_label[label::kRightWall], 250u);
  EXPECT_EQ(per_label[label::kBackWall], 0u);  // behind the camera
  ASSERT_GE(cfg.scene.box_count, 4u);
  for (std::size_t b = 0; b < cfg.scene.box_count; ++b)
    EXPECT_GT(per_label[label::kBoxBase + b], 125u) << "box " << b;
  EXPECT_GT(r.truth.obstacle_points, 2500u);
  EXPECT_GT(r.truth.ceiling_points, 100u);
}

TEST(SyntheticRoom, TruthCountsMatchTheLabelledCloud) {
  const SyntheticCloudConfig cfg = [] {
    SyntheticCloudConfig c = half();
    c.disparity_noise_px = 0.f;  // so the robot-frame height of each point is the true one
    return c;
  }();
  const Rendered r = render(cfg);
  const cloud::RigidTransform T = cloud::optical_to_robot(cfg.extrinsics);
  std::size_t floor = 0, ceiling = 0, walls = 0, boxes = 0, obstacles = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (std::isnan(r.cloud.z()[i])) continue;
    const std::uint8_t l = r.labels[i];
    floor += l == label::kFloor ? 1 : 0;
    ceiling += l == label::kCeiling ? 1 : 0;
    walls += label::is_wall(l) ? 1 : 0;
    boxes += label::is_box(l) ? 1 : 0;
    const float z = T.apply(point(r.cloud, i)).z();
    obstacles += (label::is_wall(l) || label::is_box(l)) && z < cfg.obstacle_top_m ? 1 : 0;
  }
  EXPECT_EQ(r.truth.floor_points, floor);
  EXPECT_EQ(r.truth.ceiling_points, ceiling);
  EXPECT_EQ(r.truth.wall_points, walls);
  EXPECT_EQ(r.truth.box_points, boxes);
  EXPECT_NEAR(static_cast<double>(r.truth.obstacle_points), static_cast<double>(obstacles), 20.0);
  EXPECT_EQ(floor + ceiling + walls + boxes, r.truth.valid_points);
}

TEST(SyntheticRoom, TruthFloorPlaneHasUnitUpNormalAndCameraHeightOffset) {
  SyntheticCloudConfig cfg = half();
  cfg.extrinsics.pitch_rad = deg_to_rad(20.f);
  const Rendered r = render(cfg);
  const cloud::Plane& p = r.truth.floor_optical;
  EXPECT_NEAR(p.n.norm(), 1.f, 1e-6f);
  EXPECT_NEAR(p.signed_distance(Eigen::Vector3f::Zero()), 0.8f, 1e-6f);  // camera 0.8 m above
  // Looking down 20 deg: "up" points against image-down (-y) and slightly back toward the camera (-z).
  EXPECT_NEAR(p.n.x(), 0.f, 1e-6f);
  EXPECT_NEAR(p.n.y(), -std::cos(deg_to_rad(20.f)), 1e-6f);
  EXPECT_NEAR(p.n.z(), -std::sin(deg_to_rad(20.f)), 1e-6f);
}

TEST(SyntheticRoom, ExactFloorPointsLieOnTheTruthPlane) {
  const Rendered r = render(half(exact_geometry()));
  std::size_t checked = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (r.labels[i] != label::kFloor) continue;
    ASSERT_NEAR(r.truth.floor_optical.signed_distance(point(r.cloud, i)), 0.f, 1e-4f) << i;
    ++checked;
  }
  EXPECT_EQ(checked, r.truth.floor_points);
}

TEST(SyntheticRoom, NoisyFloorPointsStayWithinStereoNoiseOfThePlane) {
  const SyntheticCloudConfig cfg = half();
  const Rendered r = render(cfg);
  const double fb = static_cast<double>(cfg.camera.fx) * cfg.camera.baseline_m;
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    if (r.labels[i] != label::kFloor || std::isnan(r.cloud.z()[i])) continue;
    const Eigen::Vector3f p = point(r.cloud, i);
    // Noise moves the point along its ray: plane distance = depth error * |n · ray/z|.
    const double sigma_z = static_cast<double>(p.z()) * p.z() / fb * cfg.disparity_noise_px;
    const double along = std::abs(r.truth.floor_optical.n.dot(p / p.z()));
    const double normalised = r.truth.floor_optical.signed_distance(p) / (sigma_z * along);
    ASSERT_LT(std::abs(normalised), 7.0) << "pixel " << i;
    sum_sq += normalised * normalised;
    ++n;
  }
  ASSERT_GT(n, 50000u);
  EXPECT_NEAR(std::sqrt(sum_sq / static_cast<double>(n)), 1.0,
              0.1);  // noise is there, and sized right
}

TEST(SyntheticRoom, DepthNoiseGrowsWithTheSquareOfDepth) {
  SyntheticCloudConfig noisy = half();
  noisy.hole_fraction = 0.f;
  const Rendered clean = render(half(exact_geometry()));
  const Rendered r = render(noisy);
  const double fb = static_cast<double>(noisy.camera.fx) * noisy.camera.baseline_m;
  // Two depth bands: RMS error / predicted sigma should be ~1 in both, though sigma differs ~9x.
  struct Band {
    double lo, hi, err_sq = 0, pred_sq = 0;
  };
  Band bands[2] = {{1.5, 2.5}, {5.0, 7.0}};
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const double z0 = clean.cloud.z()[i];
    for (Band& b : bands) {
      if (z0 < b.lo || z0 >= b.hi) continue;
      const double err = r.cloud.z()[i] - z0;
      const double pred = z0 * z0 / fb * noisy.disparity_noise_px;
      b.err_sq += err * err;
      b.pred_sq += pred * pred;
    }
  }
  for (const Band& b : bands) {
    ASSERT_GT(b.pred_sq, 0.0);
    EXPECT_NEAR(std::sqrt(b.err_sq / b.pred_sq), 1.0, 0.05) << b.lo << "-" << b.hi << " m";
  }
}

TEST(SyntheticRoom, PixelOnAKnownBoxFaceMapsBackIntoThatBox) {
  for (float noise : {0.f, 0.1f}) {
    SyntheticCloudConfig base = exact_geometry();
    base.disparity_noise_px = noise;
    const SyntheticCloudConfig cfg = half(base);
    const Rendered r = render(cfg);
    const Box& box = cfg.scene.boxes[0];
    // Centre of the face looking at the camera (the box's near x face).
    const Eigen::Vector3f face(box.min_m.x(), 0.5f * (box.min_m.y() + box.max_m.y()),
                               0.5f * (box.min_m.z() + box.max_m.z()));
    const cloud::RigidTransform T = cloud::optical_to_robot(cfg.extrinsics);
    const Eigen::Vector3f opt = T.inverse().apply(face);
    const auto u =
        static_cast<std::uint32_t>(std::lround(cfg.camera.fx * opt.x() / opt.z() + cfg.camera.cx));
    const auto v =
        static_cast<std::uint32_t>(std::lround(cfg.camera.fy * opt.y() / opt.z() + cfg.camera.cy));
    const std::size_t i = static_cast<std::size_t>(v) * cfg.camera.width + u;
    EXPECT_EQ(r.labels[i], label::kBoxBase + 0);
    const Eigen::Vector3f back = T.apply(point(r.cloud, i));
    // Along-ray noise at ~2 m is ~5 mm (1 sigma); allow 5 sigma, and a hair for float rounding.
    const float tol = noise > 0.f ? 0.025f : 1e-4f;
    EXPECT_NEAR(back.x(), box.min_m.x(), tol);
    EXPECT_NEAR(back.y(), face.y(), 0.01f + tol);  // within half a pixel's footprint of the centre
    EXPECT_NEAR(back.z(), face.z(), 0.01f + tol);
    EXPECT_GT(back.y(), box.min_m.y());
    EXPECT_LT(back.y(), box.max_m.y());
    EXPECT_GT(back.z(), box.min_m.z());
    EXPECT_LT(back.z(), box.max_m.z());
  }
}

TEST(SyntheticRoom, LookingDownShowsMoreFloorAndLevelCameraSeesNoFloorAboveHorizon) {
  SyntheticCloudConfig level = half(exact_geometry());
  level.extrinsics.pitch_rad = 0.f;
  SyntheticCloudConfig down = half(exact_geometry());
  down.extrinsics.pitch_rad = deg_to_rad(20.f);
  const Rendered a = render(level);
  const Rendered b = render(down);
  const double n = static_cast<double>(a.cloud.size());
  const double floor_level = static_cast<double>(a.truth.floor_points) / n;
  const double floor_down = static_cast<double>(b.truth.floor_points) / n;
  EXPECT_LT(floor_level, 0.5);
  EXPECT_GT(floor_down, floor_level + 0.1);
  // A level camera's rays above the centre row point upward and can never reach the floor.
  for (std::uint32_t v = 0; v < level.camera.height / 2; ++v)
    for (std::uint32_t u = 0; u < level.camera.width; ++u)
      ASSERT_NE(a.labels[static_cast<std::size_t>(v) * level.camera.width + u], label::kFloor)
          << u << "," << v;
  // A level camera's floor normal is exactly image-up.
  EXPECT_NEAR(a.truth.floor_optical.n.y(), -1.f, 1e-6f);
  EXPECT_NEAR(a.truth.floor_optical.n.z(), 0.f, 1e-6f);
}

TEST(SyntheticRoom, HolesComeInClustersNotIsolatedPixels) {
  const SyntheticCloudConfig cfg = half();
  const Rendered r = render(cfg);
  const std::uint32_t w = cfg.camera.width, h = cfg.camera.height;
  auto hole = [&](std::uint32_t u, std::uint32_t v) {
    return std::isnan(r.cloud.z()[static_cast<std::size_t>(v) * w + u]);
  };
  std::size_t holes = 0, with_hole_neighbour = 0;
  for (std::uint32_t v = 1; v + 1 < h; ++v)
    for (std::uint32_t u = 1; u + 1 < w; ++u) {
      if (!hole(u, v)) continue;
      ++holes;
      with_hole_neighbour +=
          (hole(u - 1, v) || hole(u + 1, v) || hole(u, v - 1) || hole(u, v + 1)) ? 1 : 0;
    }
  // i.i.d. holes at 8% would have a hole neighbour ~28% of the time.
  ASSERT_GT(holes, r.cloud.size() / 20);
  EXPECT_GT(static_cast<double>(with_hole_neighbour) / static_cast<double>(holes), 0.8);
}

TEST(SyntheticRoom, HoleCountFollowsHoleFractionExactly) {
  for (float f : {0.f, 0.02f, 0.3f}) {
    SyntheticCloudConfig cfg = half();
    cfg.hole_fraction = f;
    const Rendered r = render(cfg);
    const auto expected = static_cast<std::size_t>(
        std::lround(static_cast<double>(f) * static_cast<double>(r.cloud.size())));
    EXPECT_EQ(r.truth.hole_points, expected) << f;
    EXPECT_EQ(count_valid(r.cloud), r.cloud.size() - expected) << f;
  }
}

TEST(SyntheticRoom, HolesDoNotChangeTheNoiseOfTheRemainingPoints) {
  SyntheticCloudConfig no_holes = half();
  no_holes.hole_fraction = 0.f;
  const Rendered a = render(no_holes);
  const Rendered b = render(half());
  for (std::size_t i = 0; i < a.cloud.size(); ++i) {
    if (std::isnan(b.cloud.z()[i])) continue;
    ASSERT_EQ(std::memcmp(&a.cloud.z()[i], &b.cloud.z()[i], sizeof(float)), 0) << i;
  }
}

TEST(SyntheticRoom, DepthBeyondMaxDepthIsNaN) {
  SyntheticCloudConfig cfg = half();
  cfg.max_depth_m = 3.f;
  const Rendered r = render(cfg);
  ASSERT_TRUE(r.truth.ok);
  EXPECT_GT(r.truth.out_of_range_points, r.cloud.size() / 10);
  for (std::size_t i = 0; i < r.cloud.size(); ++i)
    if (!std::isnan(r.cloud.z()[i])) {
      ASSERT_LE(r.cloud.z()[i], 3.f);
    }
  EXPECT_EQ(r.truth.valid_points + r.truth.hole_points + r.truth.out_of_range_points,
            r.cloud.size());
  EXPECT_EQ(count_valid(r.cloud), r.truth.valid_points);
}

TEST(SyntheticRoom, TooSmallCapacityIsReportedAndLeavesTheCloudEmpty) {
  const SyntheticCloudConfig cfg = scaled(31, 17);
  cloud::PointCloud small(31 * 17 - 1);
  EXPECT_FALSE(render_room_cloud(cfg, small).ok);
  EXPECT_EQ(small.size(), 0u);

  cloud::PointCloud exact(31 * 17);
  std::vector<std::uint8_t> labels(31 * 17 - 1);
  EXPECT_FALSE(render_room_cloud(cfg, exact, labels.data(), labels.size()).ok);
  EXPECT_TRUE(render_room_cloud(cfg, exact).ok);  // exact capacity, no labels: fine
  EXPECT_EQ(exact.size(), 31u * 17u);
}

TEST(SyntheticRoom, InvalidConfigIsRejected) {
  cloud::PointCloud cloud(1280 * 720);
  SyntheticCloudConfig zero_size;
  zero_size.camera.width = 0;
  EXPECT_FALSE(render_room_cloud(zero_size, cloud).ok);
  SyntheticCloudConfig no_focal;
  no_focal.camera.fx = 0.f;
  EXPECT_FALSE(render_room_cloud(no_focal, cloud).ok);
  SyntheticCloudConfig no_baseline;
  no_baseline.camera.baseline_m = 0.f;
  EXPECT_FALSE(render_room_cloud(no_baseline, cloud).ok);
  no_baseline.disparity_noise_px = 0.f;  // exact geometry needs no baseline
  EXPECT_TRUE(render_room_cloud(no_baseline, cloud).ok);
  SyntheticCloudConfig bad_holes;
  bad_holes.hole_fraction = 1.5f;
  EXPECT_FALSE(render_room_cloud(bad_holes, cloud).ok);
}

TEST(SyntheticRoom, TinyAndOddImageSizesRenderOrganizedClouds) {
  for (auto [w, h] :
       {std::pair<std::uint32_t, std::uint32_t>{31, 17}, {1, 1}, {7, 1}, {1, 9}, {64, 3}}) {
    const SyntheticCloudConfig cfg = scaled(w, h);
    const Rendered r = render(cfg);
    ASSERT_TRUE(r.truth.ok) << w << "x" << h;
    EXPECT_EQ(r.cloud.size(), std::size_t{w} * h);
    EXPECT_EQ(r.cloud.width(), w);
    EXPECT_EQ(r.cloud.height(), h);
    const auto holes = static_cast<std::size_t>(std::lround(0.08 * w * h));
    EXPECT_EQ(r.truth.hole_points, holes) << w << "x" << h;
    EXPECT_EQ(r.truth.valid_points, std::size_t{w} * h - holes) << w << "x" << h;
    EXPECT_EQ(r.truth.out_of_range_points, 0u) << w << "x" << h;
    EXPECT_EQ(count_valid(r.cloud), r.truth.valid_points);
    for (std::uint8_t l : r.labels) EXPECT_NE(l, label::kNone);
  }
}

TEST(SyntheticRoom, RenderingDoesNotAllocate) {
  if (!hal::alloc_guard::active()) GTEST_SKIP() << "allocation guard not linked";
  const SyntheticCloudConfig cfg;
  cloud::PointCloud cloud(1280 * 720);
  std::vector<std::uint8_t> labels(1280 * 720);
  const hal::alloc_guard::Scope scope;
  const SyntheticCloudTruth t = render_room_cloud(cfg, cloud, labels.data(), labels.size());
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(t.ok);
}

}  // namespace
}  // namespace stereonav::sim
