// RANSAC floor: finds the floor under clutter, never a wall, says "no floor" when there is none.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cloud_builders.h"
#include "stereonav/algo/segment/ransac_plane.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::segment {
namespace {

float angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return rad_to_deg(std::acos(std::min(1.0f, std::fabs(a.normalized().dot(b.normalized())))));
}

TEST(RansacPlane, FindsNoisyFloorAmongObstacles) {
  test::TestRng rng(1);
  std::vector<Eigen::Vector3f> pts;
  test::add_plane(pts, rng, 3000, 0, 6, -3, 3, 0.0f, 0, 0, 0.01f);
  test::add_wall(pts, rng, 1500, 4.0f, -3, 3, 0, 1.2f);
  for (int i = 0; i < 800; ++i) pts.emplace_back(rng.uniform(1, 2), rng.uniform(-0.5f, 0.5f), rng.uniform(0.05f, 0.6f));
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  ASSERT_EQ(r.fit(c.view(), fit), Status::kOk);
  EXPECT_TRUE(fit.found);
  EXPECT_LT(angle_deg(fit.plane.n, Eigen::Vector3f::UnitZ()), 0.5f);
  EXPECT_GT(fit.plane.n.z(), 0.0f);  // points up
  EXPECT_NEAR(fit.plane.d, 0.0f, 0.005f);
  EXPECT_NEAR(static_cast<float>(fit.inliers), 3000.0f, 60.0f);
  std::uint32_t masked = 0;
  for (std::size_t i = 0; i < c.size(); ++i) masked += r.inlier_mask()[i];
  EXPECT_EQ(masked, fit.inliers);
}

TEST(RansacPlane, WallFillingMostOfTheViewIsNeverTheFloor) {
  test::TestRng rng(2);
  std::vector<Eigen::Vector3f> pts;
  test::add_wall(pts, rng, 9000, 2.0f, -3, 3, 0, 2.5f);
  test::add_plane(pts, rng, 600, 0, 2, -1, 1, 0.0f, 0, 0, 0.005f);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  ASSERT_EQ(r.fit(c.view(), fit), Status::kOk);
  EXPECT_LT(angle_deg(fit.plane.n, Eigen::Vector3f::UnitZ()), 1.0f);
  // The floor plus the wall's foot within the threshold band (maximum consensus may lift the
  // plane by up to the threshold to take in more of the foot).
  EXPECT_GE(fit.inliers, 600u);
  EXPECT_LE(fit.inliers, 750u);
  EXPECT_LT(std::fabs(fit.plane.d), 0.02f);
}

TEST(RansacPlane, NoFloorInViewIsSaidExplicitly) {
  test::TestRng rng(3);
  std::vector<Eigen::Vector3f> pts;
  test::add_wall(pts, rng, 5000, 2.0f, -3, 3, 0, 2.5f);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kNoFloor);
  EXPECT_FALSE(fit.found);
}

TEST(RansacPlane, TooFewPointsIsNoFloor) {
  const cloud::PointCloud c = test::cloud_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  RansacPlane r(10, RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kNoFloor);
  cloud::PointCloud empty(1);
  EXPECT_EQ(r.fit(empty.view(), fit), Status::kNoFloor);
}

TEST(RansacPlane, CollinearPointsAreDegenerateNotAPlane) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 500; ++i) pts.emplace_back(i * 0.01f, 0, 0);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kNoFloor);
  EXPECT_EQ(fit.hypotheses, 0u);
}

TEST(RansacPlane, FloorTiltedJustInsideTheLimitIsFoundJustOutsideIsNot) {
  for (const float tilt_deg : {14.0f, 16.0f}) {
    test::TestRng rng(4);
    std::vector<Eigen::Vector3f> pts;
    const float s = std::tan(deg_to_rad(tilt_deg));
    test::add_plane(pts, rng, 4000, 0, 5, -2, 2, 0.0f, s, 0, 0.003f);
    const cloud::PointCloud c = test::cloud_of(pts);
    RansacPlane r(c.size(), RansacConfig{});  // limit 15°
    FloorFit fit;
    const Status st = r.fit(c.view(), fit);
    if (tilt_deg < 15.0f) {
      ASSERT_EQ(st, Status::kOk);
      EXPECT_NEAR(angle_deg(fit.plane.n, Eigen::Vector3f::UnitZ()), tilt_deg, 0.2f);
    } else {
      EXPECT_EQ(st, Status::kNoFloor) << "a 16° slope must not pass a 15° limit";
    }
  }
}

TEST(RansacPlane, SameSeedSameResultDifferentSeedStillFindsFloor) {
  test::TestRng rng(5);
  std::vector<Eigen::Vector3f> pts;
  test::add_plane(pts, rng, 2000, 0, 4, -2, 2, 0.0f, 0, 0, 0.01f);
  test::add_wall(pts, rng, 2000, 3.0f, -2, 2, 0, 2);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacConfig cfg;
  RansacPlane a(c.size(), cfg), b(c.size(), cfg);
  FloorFit fa, fb;
  EXPECT_EQ(a.fit(c.view(), fa), Status::kOk);
  EXPECT_EQ(b.fit(c.view(), fb), Status::kOk);
  EXPECT_EQ(fa.plane.n, fb.plane.n);
  EXPECT_EQ(fa.plane.d, fb.plane.d);
  EXPECT_EQ(fa.samples, fb.samples);
  cfg.seed = 99;
  RansacPlane d(c.size(), cfg);
  FloorFit fd;
  ASSERT_EQ(d.fit(c.view(), fd), Status::kOk);
  EXPECT_LT(angle_deg(fd.plane.n, fa.plane.n), 0.2f);
}

TEST(RansacPlane, AdaptiveCountStopsEarlyOnACleanFloor) {
  test::TestRng rng(6);
  std::vector<Eigen::Vector3f> pts;
  test::add_plane(pts, rng, 5000, 0, 4, -2, 2, 0.0f, 0, 0, 0.002f);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  ASSERT_EQ(r.fit(c.view(), fit), Status::kOk);
  EXPECT_LT(fit.hypotheses, 20u);  // all inliers: a handful of draws suffice
}

TEST(RansacPlane, OversizedCloudIsRefusedNotTruncated) {
  std::vector<Eigen::Vector3f> pts(100, Eigen::Vector3f::Zero());
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(50, RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kCapacityExceeded);
}

TEST(RansacPlane, FittingAllocatesNothing) {
  test::TestRng rng(8);
  std::vector<Eigen::Vector3f> pts;
  test::add_plane(pts, rng, 3000, 0, 4, -2, 2, 0.0f, 0, 0, 0.01f);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kOk);
  hal::alloc_guard::Scope guard;
  for (int i = 0; i < 20; ++i) EXPECT_NE(r.fit(c.view(), fit), Status::kInvalidArgument);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(RansacPlane, PureNoiseIsNoFloor) {
  // 20k points uniform in a room-sized box: the best plane holds ~2 % of them. Not a floor.
  test::TestRng rng(9);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20000; ++i) {
    pts.emplace_back(rng.uniform(0, 6), rng.uniform(-3, 3), rng.uniform(-0.3f, 2.0f));
  }
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kNoFloor);
  EXPECT_FALSE(fit.found);
  EXPECT_EQ(fit.rejected, FloorRejection::kInlierFraction);
  EXPECT_EQ(fit.inliers, 0u);
  EXPECT_GT(fit.candidate_inliers, 0u);  // the best plane's count is still reported, for the record
  EXPECT_LT(fit.candidate_inliers, c.size() / 20);
  std::uint32_t masked = 0;
  for (std::size_t i = 0; i < c.size(); ++i) masked += r.inlier_mask()[i];
  EXPECT_EQ(masked, 0u) << "no floor: no point may be marked as floor";
}

TEST(RansacPlane, FloorJustAboveTheMinimumFractionIsFoundJustBelowIsNot) {
  for (const std::size_t floor_points : {600u, 400u}) {  // of 10000: 6 % and 4 %, limit 5 %
    test::TestRng rng(10);
    std::vector<Eigen::Vector3f> pts;
    test::add_plane(pts, rng, floor_points, 0, 4, -2, 2, 0.0f, 0, 0, 0.003f);
    test::add_wall(pts, rng, 10000 - floor_points, 3.0f, -2, 2, 0.1f, 2.5f);
    const cloud::PointCloud c = test::cloud_of(pts);
    RansacPlane r(c.size(), RansacConfig{});
    FloorFit fit;
    const Status st = r.fit(c.view(), fit);
    if (floor_points == 600u) {
      EXPECT_EQ(st, Status::kOk);
      EXPECT_EQ(fit.rejected, FloorRejection::kNone);
    } else {
      EXPECT_EQ(st, Status::kNoFloor);
      EXPECT_EQ(fit.rejected, FloorRejection::kInlierFraction);
    }
  }
}

TEST(RansacPlane, FloorAtAnImplausibleHeightIsNoFloor) {
  // The cloud is in the robot frame: the extrinsics put the floor at z = 0. A plane 0.5 m off is
  // a table top, or wrong extrinsics; either way it is not the floor to drive on.
  test::TestRng rng(11);
  std::vector<Eigen::Vector3f> pts;
  test::add_plane(pts, rng, 4000, 0, 4, -2, 2, 0.5f, 0, 0, 0.003f);
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  EXPECT_EQ(r.fit(c.view(), fit), Status::kNoFloor);
  EXPECT_FALSE(fit.found);
  EXPECT_EQ(fit.rejected, FloorRejection::kHeight);
  // With the height unknown (no extrinsics), the same plane is a floor.
  RansacConfig unknown;
  unknown.max_floor_offset_m = std::numeric_limits<float>::infinity();
  RansacPlane u(c.size(), unknown);
  ASSERT_EQ(u.fit(c.view(), fit), Status::kOk);
  EXPECT_NEAR(fit.plane.d, -0.5f, 0.005f);
}

TEST(RansacPlane, LargerTableAboveTheFloorIsNotTakenForIt) {
  test::TestRng rng(12);
  std::vector<Eigen::Vector3f> pts;
  test::add_plane(pts, rng, 5000, 1, 3, -1, 1, 0.7f, 0, 0, 0.003f);  // table top, most of the view
  test::add_plane(pts, rng, 2000, 0, 5, -2, 2, 0.0f, 0, 0, 0.005f);  // the floor around it
  const cloud::PointCloud c = test::cloud_of(pts);
  RansacPlane r(c.size(), RansacConfig{});
  FloorFit fit;
  ASSERT_EQ(r.fit(c.view(), fit), Status::kOk);
  EXPECT_NEAR(fit.plane.d, 0.0f, 0.01f);
  EXPECT_NEAR(static_cast<float>(fit.inliers), 2000.0f, 60.0f);
}

TEST(RansacPlane, RejectsUnusableConfig) {
  {
    RansacConfig c;
    c.min_inlier_fraction = -0.1f;
    EXPECT_STREQ(validate(c).field, "min_inlier_fraction");
    c.min_inlier_fraction = 1.0f;
    EXPECT_STREQ(validate(c).field, "min_inlier_fraction");
    c = RansacConfig{};
    c.max_floor_offset_m = 0.0f;
    EXPECT_STREQ(validate(c).field, "max_floor_offset_m");
    c.max_floor_offset_m = std::numeric_limits<float>::quiet_NaN();
    EXPECT_STREQ(validate(c).field, "max_floor_offset_m");
  }
  RansacConfig c;
  c.distance_threshold_m = 0;
  EXPECT_STREQ(validate(c).field, "distance_threshold_m");
  c = RansacConfig{};
  c.max_tilt_rad = deg_to_rad(95.0f);
  EXPECT_STREQ(validate(c).field, "max_tilt_rad");
  EXPECT_FALSE(validate(RansacConfig{}));
}

}  // namespace
}  // namespace stereonav::segment
