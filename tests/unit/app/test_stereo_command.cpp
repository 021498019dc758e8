// `stereonav stereo` end to end: a rendered 1280x720 pair as PNGs + a calibration YAML in, the
// JSON fields, the PCD cloud (geometry checked against the renderer's depth), and usage errors.
#include <cmath>
#include <string>

#include "../stereo/stereo_test_scene.h"
#include "cli_harness.h"
#include "stereonav/io/png.h"

namespace stereonav::test {
namespace {

// The single-file calibration format (OpenCV FileStorage YAML) for the renderer's camera.
std::string calibration_yaml(const sim::PinholeCamera& c) {
  auto mat3 = [](double a, double b, double cc, double d, double e, double f) {
    return "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " + std::to_string(a) + ", 0., " +
           std::to_string(b) + ", 0., " + std::to_string(cc) + ", " + std::to_string(d) + ", " + std::to_string(e) +
           ", " + std::to_string(f) + ", 1. ]\n";
  };
  const std::string k = mat3(c.fx, c.cx, c.fy, c.cy, 0, 0);
  const std::string d = "!!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  return "%YAML:1.0\n---\nimage_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) +
         "\nK1: " + k + "D1: " + d + "K2: " + k + "D2: " + d +
         "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
         "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ " +
         std::to_string(-c.baseline_m) + ", 0., 0. ]\n";
}

class StereoCommand : public StereonavRun {
 protected:
  void SetUp() override {
    StereonavRun::SetUp();
    pair_ = render_test_pair(camera_);
    io::write_png(path("left.png"), static_cast<int>(camera_.width), static_cast<int>(camera_.height), 1,
                  pair_.left.view().data);
    io::write_png(path("right.png"), static_cast<int>(camera_.width), static_cast<int>(camera_.height), 1,
                  pair_.right.view().data);
    write_file(path("calib.yaml"), calibration_yaml(camera_));
  }
  std::vector<std::string> base() {
    return {"stereo", "--left", path("left.png"), "--right", path("right.png"), "--calib", path("calib.yaml")};
  }

  sim::PinholeCamera camera_;
  RenderedPair pair_;
};

TEST_F(StereoCommand, PrintsPointsAndStageTimings) {
  auto args = base();
  args.insert(args.end(), {"--repeat", "3", "--json", "--stereobm-alone"});
  const Json j = stereonav_json(args);
  EXPECT_EQ(u64(j, "width"), 1280u);
  EXPECT_EQ(u64(j, "height"), 720u);
  EXPECT_EQ(at(j, "matcher").text, "bm");
  EXPECT_EQ(u64(j, "repeat"), 3u);
  const double points = static_cast<double>(u64(j, "points"));
  EXPECT_GE(points, 0.6 * 1280 * 720);
  EXPECT_NEAR(num(j, "valid_fraction"), points / (1280.0 * 720.0), 1e-6);
  for (const char* stage : {"rectify", "disparity", "reproject", "total"}) {
    EXPECT_GT(num(j, std::string("timings_ms.") + stage), 0.0) << stage;
  }
  EXPECT_GE(num(j, "timings_ms.total"), num(j, "timings_ms.disparity"));
  // The same stages' spread over the repeats: p50 <= p99 <= max, the p50 a measured frame's time.
  for (const char* stage : {"rectify", "disparity", "reproject", "total"}) {
    const std::string k = std::string("stages_ms.") + stage;
    EXPECT_GT(num(j, k + ".p50"), 0.0) << stage;
    EXPECT_LE(num(j, k + ".p50"), num(j, k + ".p99")) << stage;
    EXPECT_LE(num(j, k + ".p99"), num(j, k + ".max")) << stage;
  }
  EXPECT_GT(num(j, "stereobm_alone_ms"), 0.0);
  EXPECT_NEAR(num(j, "total_over_stereobm"), num(j, "timings_ms.total") / num(j, "stereobm_alone_ms"), 1e-6);
  EXPECT_NEAR(num(j, "rectified.f_px"), 700.0, 1e-6);
  EXPECT_NEAR(num(j, "rectified.baseline_m"), 0.12, 1e-6);
  // OpenCV's StereoBM allocates inside compute() on every frame (docs/stereo.md): the count says so.
  EXPECT_GT(num(j, "heap_allocations_per_frame"), 0.0);
}

TEST_F(StereoCommand, OpenCvMatchersAllocateEveryFrameAndTheFixedMatcherDoesNot) {
  // Measured over frames 2..N (the first may warm up): OpenCV's bm and sgbm allocate per frame
  // (~11-19 and ~36 here), our fixed-bm never.
  for (const char* matcher : {"bm", "sgbm"}) {
    const Json j = stereonav_json({"stereo", "--synthetic", "--matcher", matcher, "--repeat", "2", "--json"});
    EXPECT_GE(num(j, "heap_allocations_per_frame"), 1.0) << matcher;
  }
  const Json fixed = stereonav_json({"stereo", "--synthetic", "--matcher", "fixed-bm", "--repeat", "2", "--json"});
  EXPECT_EQ(num(fixed, "heap_allocations_per_frame"), 0.0);
}

TEST_F(StereoCommand, TheSemiGlobalMatcherReportsItsSettingsAndNeverAllocates) {
  const Json j = stereonav_json({"stereo", "--synthetic", "--matcher", "sgm", "--sgm-paths", "8", "--threads", "2",
                                 "--repeat", "2", "--json"});
  EXPECT_EQ(at(j, "matcher").text, "sgm");
  EXPECT_EQ(num(j, "sgm.paths"), 8.0);
  EXPECT_EQ(num(j, "sgm.threads"), 2.0);
  EXPECT_EQ(at(j, "sgm.census").text, "5x5");
  EXPECT_GT(num(j, "sgm.memory_bytes"), 1280.0 * 720 * 64 * 2);  // the int16 volume at least
  EXPECT_GT(num(j, "timings_ms.disparity"), 0.0);
  EXPECT_EQ(num(j, "heap_allocations_per_frame"), 0.0);
  EXPECT_GT(num(j, "valid_fraction"), 0.6);
  EXPECT_GT(num(j, "within_3pct"), 0.95);
  const RunResult bad = stereonav({"stereo", "--synthetic", "--matcher", "sgm", "--sgm-paths", "6"});
  EXPECT_NE(bad.exit_code, 0) << bad;
  EXPECT_CONTAINS(bad.err, "sgm_paths must be 4, 5 or 8");
}

TEST_F(StereoCommand, OneFrameReportsAllocationsAsNotMeasured) {
  // Only frames after the first are counted: one frame measures nothing, which is not "0".
  const Json j = stereonav_json({"stereo", "--synthetic", "--matcher", "bm", "--json"});
  EXPECT_EQ(at(j, "heap_allocations_per_frame").type, Json::Type::kNull);
  const RunResult r = stereonav({"stereo", "--synthetic", "--matcher", "bm"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "heap allocations per frame after the first: not measured (--repeat 1)");
  const RunResult two = stereonav({"stereo", "--synthetic", "--matcher", "fixed-bm", "--repeat", "2"});
  EXPECT_CONTAINS(two.out, "heap allocations per frame after the first: 0\n");
}

TEST_F(StereoCommand, WritesTheCloudInMetresInTheLeftRectifiedFrame) {
  auto args = base();
  args.insert(args.end(), {"--matcher", "sgbm", "--json", "--pcd", path("cloud.pcd")});
  const Json j = stereonav_json(args);
  EXPECT_EQ(at(j, "matcher").text, "sgbm");
  PointCloud cloud;
  const io::PcdInfo info = io::read_pcd(path("cloud.pcd"), cloud);
  ASSERT_EQ(info.width, 1280u);
  ASSERT_EQ(info.height, 720u);
  std::size_t valid = 0, good = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!std::isfinite(cloud.z()[i])) continue;
    ++valid;
    good += std::fabs(cloud.z()[i] - pair_.depth[i]) <= 0.03f * pair_.depth[i];
  }
  EXPECT_EQ(valid, u64(j, "points"));
  EXPECT_GE(static_cast<double>(good), 0.95 * static_cast<double>(valid));
}

TEST_F(StereoCommand, RejectsBadOptionsWithAMessage) {
  auto args = base();
  args.insert(args.end(), {"--matcher", "census"});
  RunResult r = stereonav(args);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "--matcher");
  expect_no_json(r);

  args = base();
  args.insert(args.end(), {"--num-disparities", "60"});
  r = stereonav(args);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "multiple of 16");

  r = stereonav({"stereo", "--left", path("left.png"), "--right", path("right.png")});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "--calib");

  r = stereonav({"stereo", "--left", path("missing.png"), "--right", path("right.png"), "--calib", path("calib.yaml")});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "missing.png");
  expect_no_json(r);
}

TEST_F(StereoCommand, TheSyntheticRoomMeetsTheAcceptanceNumbersWithoutAllocating) {
  const Json j = stereonav_json({"stereo", "--synthetic", "--matcher", "fixed-bm", "--repeat", "3", "--json"});
  EXPECT_GE(num(j, "valid_fraction"), 0.60);
  EXPECT_GE(num(j, "within_3pct"), 0.95);
  EXPECT_EQ(num(j, "heap_allocations_per_frame"), 0.0);
  const RunResult r = stereonav({"stereo", "--synthetic", "--left", path("left.png")});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "--synthetic");
}

TEST_F(StereoCommand, RejectsImagesOfAnotherSizeThanTheCalibration) {
  sim::PinholeCamera small = camera_;
  small.width = 640;
  small.height = 480;
  small.cx = 319.5f;
  small.cy = 239.5f;
  write_file(path("small.yaml"), calibration_yaml(small));
  const RunResult r = stereonav(
      {"stereo", "--left", path("left.png"), "--right", path("right.png"), "--calib", path("small.yaml"), "--json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "1280x720");
  expect_no_json(r);
}

}  // namespace
}  // namespace stereonav::test
