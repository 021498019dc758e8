// Point filter: NaN/Inf/huge values, range limits and the passthrough band.
#include <gtest/gtest.h>

#include <limits>

#include "cloud_builders.h"
#include "stereonav/algo/filter/point_filter.h"

namespace stereonav::filter {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(PointFilter, DropsNaNInfAndHugeCoordinates) {
  cloud::PointCloud in = test::cloud_of({{kNaN, 0, 1}, {0, kInf, 1}, {0, 0, -kInf}, {1e30f, 0, 1}, {0, 0, 1e30f},
                                  {0.5f, 0.2f, 1.0f}});
  cloud::PointCloud out(16);
  FilterStats st;
  FilterConfig c;
  c.passthrough = false;
  EXPECT_EQ(filter_points(in.view(), cloud::RigidTransform{}, c, out, st), Status::kOk);
  EXPECT_EQ(st.points_in, 6u);
  EXPECT_EQ(st.points_valid, 1u);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FLOAT_EQ(out.x()[0], 0.5f);
}

TEST(PointFilter, AllNaNGivesEmptyOutput) {
  cloud::PointCloud in(100);
  in.resize(100, 10, 10);
  for (std::size_t i = 0; i < 100; ++i) in.x()[i] = in.y()[i] = in.z()[i] = kNaN;
  cloud::PointCloud out(100);
  FilterStats st;
  EXPECT_EQ(filter_points(in.view(), cloud::RigidTransform{}, FilterConfig{}, out, st), Status::kOk);
  EXPECT_EQ(st.points_valid, 0u);
  EXPECT_TRUE(out.empty());
}

TEST(PointFilter, RangeLimitsAreInclusiveOfTheBand) {
  cloud::PointCloud in = test::cloud_of({{0, 0, 0.05f}, {0, 0, 0.1f}, {0, 0, 19.9f}, {0, 0, 20.5f}});
  cloud::PointCloud out(4);
  FilterStats st;
  FilterConfig c;
  c.passthrough = false;
  EXPECT_EQ(filter_points(in.view(), cloud::RigidTransform{}, c, out, st), Status::kOk);
  EXPECT_EQ(st.points_valid, 2u);
}

TEST(PointFilter, PassthroughDropsCeilingAndBelowFloorInRobotFrame) {
  // Level camera 1 m up: optical y is down, so optical y = 1 - robot z.
  const cloud::RigidTransform T = cloud::optical_to_robot(cloud::Extrinsics{1.0f});
  cloud::PointCloud in = test::cloud_of({{0, 1.0f, 2}, {0, -0.1f, 2}, {0, -0.3f, 2}, {0, 1.3f, 2}, {0, 1.1f, 2}});
  cloud::PointCloud out(8);
  FilterStats st;
  FilterConfig c;  // ceiling 1.2 m, floor tolerance 0.15 m
  EXPECT_EQ(filter_points(in.view(), T, c, out, st), Status::kOk);
  EXPECT_EQ(st.points_valid, 5u);
  EXPECT_EQ(st.points_kept, 3u);  // z = 0, 1.1, -0.1 kept; z = 1.3 and -0.3 dropped
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_LE(out.z()[i], 1.2f);
    EXPECT_GE(out.z()[i], -0.15f);
    EXPECT_NEAR(out.x()[i], 2.0f, 1e-6f);
  }
}

TEST(PointFilter, OutputOverflowIsReportedNotSilent) {
  cloud::PointCloud in = test::cloud_of({{0, 0, 1}, {0, 0, 2}, {0, 0, 3}});
  cloud::PointCloud out(2);
  FilterStats st;
  FilterConfig c;
  c.passthrough = false;
  EXPECT_EQ(filter_points(in.view(), cloud::RigidTransform{}, c, out, st), Status::kCapacityExceeded);
  EXPECT_EQ(st.points_kept, 3u);
  EXPECT_EQ(out.size(), 2u);
}

TEST(PointFilter, InvalidConfigIsRejectedByName) {
  FilterConfig c;
  c.max_range_m = 0.05f;
  EXPECT_STREQ(validate(c).field, "max_range_m");
  c = FilterConfig{};
  c.ceiling_m = -1.0f;
  EXPECT_STREQ(validate(c).field, "ceiling_m");
  cloud::PointCloud in(1), out(1);
  FilterStats st;
  EXPECT_EQ(filter_points(in.view(), cloud::RigidTransform{}, c, out, st), Status::kInvalidArgument);
}

}  // namespace
}  // namespace stereonav::filter
