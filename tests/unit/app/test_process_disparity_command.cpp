// `stereonav process --disparity D.png --calib C.yaml`: the core from a 16-bit disparity image
// through the fused disparity -> voxel pass, with the JSON of --pcd; --two-step (reprojection into
// a cloud, then the cloud core) gives the same result; bad input is refused naming it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cli_harness.h"
#include "stereonav/io/png.h"

namespace {

using namespace stereonav::test;

double angle_deg(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return std::acos(std::min(1.0, std::fabs(d) / (norm(a) * norm(b)))) * 180.0 / M_PI;
}

class ProcessDisparity : public StereonavRun {
 protected:
  void SetUp() override {
    StereonavRun::SetUp();
    if (HasFatalFailure()) return;
    png_ = path("room_disparity.png");
    calib_ = path("room_calib.yaml");
    truth_ = stereonav_json({"synth", "--out-disparity", png_, "--out-calib", calib_, "--width", "320", "--height",
                             "180", "--json"});
  }
  std::vector<std::string> process(std::vector<std::string> extra) {
    std::vector<std::string> a = {"process", "--disparity", png_, "--calib", calib_, "--camera-height", "0.8",
                                  "--camera-pitch", "12", "--json"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  std::string png_, calib_;
  Json truth_;
};

TEST_F(ProcessDisparity, FindsTheTrueFloorWithTheJsonOfPcd) {
  EXPECT_EQ(at(truth_, "out_disparity").text, png_);
  EXPECT_EQ(num(truth_, "disparity_scale"), 16.0);
  const Json j = stereonav_json(process({"--repeat", "3"}));
  for (const char* field : {"points_in", "points_valid", "points_kept", "voxels", "floor.inliers", "obstacle_points",
                            "heap_allocations", "valid_disparities"}) {
    EXPECT_NO_THROW(u64(j, field)) << field;
  }
  EXPECT_EQ(at(j, "input").text, "disparity");
  EXPECT_EQ(u64(j, "points_in"), 320u * 180u);
  EXPECT_EQ(u64(j, "valid_disparities"), u64(truth_, "valid_points"));
  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
  EXPECT_GT(u64(j, "voxels"), 100u);
  EXPECT_GT(u64(j, "obstacle_points"), 0u);
  ASSERT_TRUE(boolean(j, "floor.found"));
  // The floor in the optical frame, as synth rendered it (depth quantised to 1/16 pixel).
  EXPECT_LT(angle_deg(vec3(j, "floor.normal"), vec3(truth_, "floor_optical.normal")), 1.0);
  EXPECT_NEAR(num(j, "floor.d"), num(truth_, "floor_optical.d"), 0.02);
  EXPECT_GT(num(j, "timings_ms.voxel"), 0.0);
  EXPECT_GE(num(j, "stages_ms.voxel.p99"), num(j, "stages_ms.voxel.p50"));
  EXPECT_GE(num(j, "stages_ms.total.max"), num(j, "stages_ms.total.p50"));
  EXPECT_NEAR(num(j, "rectified.baseline_m"), 0.12, 1e-6);
}

TEST_F(ProcessDisparity, TwoStepGivesTheSameResult) {
  const Json fused = stereonav_json(process({}));
  const Json two = stereonav_json(process({"--two-step"}));
  EXPECT_FALSE(boolean(fused, "two_step"));
  EXPECT_TRUE(boolean(two, "two_step"));
  for (const char* f : {"points_in", "points_valid", "points_kept", "voxels", "floor.inliers", "obstacle_points",
                        "floor_points", "valid_disparities"}) {
    EXPECT_EQ(u64(fused, f), u64(two, f)) << f;
  }
  EXPECT_EQ(num(fused, "floor.d"), num(two, "floor.d"));
  EXPECT_GE(num(two, "timings_ms.cloud"), 0.0);  // the reprojection, timed on its own
  EXPECT_THROW(num(fused, "timings_ms.cloud"), std::runtime_error);
}

TEST_F(ProcessDisparity, OutPcdWritesTheLabelledVoxels) {
  const Json j = stereonav_json(process({"--out-pcd", path("labelled.pcd")}));
  PointCloud c;
  stereonav::io::read_pcd(path("labelled.pcd"), c);
  EXPECT_EQ(c.size(), u64(j, "voxels"));
}

TEST_F(ProcessDisparity, BadInputIsRefusedNamingIt) {
  auto refused = [&](const std::vector<std::string>& args, int code, const std::string& named) {
    const RunResult r = stereonav(args);
    EXPECT_EQ(r.exit_code, code) << r;
    EXPECT_CONTAINS(r.err, named);
    EXPECT_TRUE(r.out.empty()) << r;
  };
  refused({"process", "--disparity", png_, "--json"}, 2, "--calib");
  refused({"process", "--disparity", png_, "--calib", calib_, "--pcd", path("x.pcd")}, 2, "--pcd");
  refused({"process", "--disparity", png_, "--calib", calib_, "--frame", "robot"}, 2, "--frame");
  refused({"process", "--disparity", png_, "--calib", calib_, "--unfused"}, 2, "--unfused");
  refused({"process", "--pcd", path("x.pcd"), "--calib", calib_}, 2, "--calib");
  refused({"process", "--disparity", png_, "--calib", calib_, "--disparity-scale", "0"}, 2, "--disparity-scale");
  // A disparity of another size than the calibration's images.
  const std::string small_png = path("small.png"), small_calib = path("small.yaml");
  ASSERT_EQ(stereonav({"synth", "--out-disparity", small_png, "--out-calib", small_calib, "--width", "64", "--height",
                       "36"})
                .exit_code,
            0);
  refused({"process", "--disparity", small_png, "--calib", calib_}, 1, "64x36");
  // A colour image is not a disparity image.
  const std::vector<std::uint8_t> rgb(8 * 8 * 3, 100);
  stereonav::io::write_png(path("rgb.png"), 8, 8, 3, rgb.data());
  refused({"process", "--disparity", path("rgb.png"), "--calib", calib_}, 1, "gray");
  refused({"process", "--disparity", path("missing.png"), "--calib", calib_}, 1, "missing.png");
  refused({"process", "--disparity", png_, "--calib", path("missing.yaml")}, 1, "missing.yaml");
  refused({"synth", "--out-disparity", path("d.png")}, 2, "--out-calib");
}

}  // namespace
