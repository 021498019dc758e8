// A replay folder through the command line: `stereonav grab --camera replay:DIR --save OUT` saves
// its pairs, and `stereonav stereo` on the first saved pair with the folder's calibration.yaml (the
// file grab reports as calibration_file) gives the rendered scene's geometry.
#include <cmath>
#include <string>

#include "../stereo/stereo_test_scene.h"
#include "cli_harness.h"
#include "stereonav/io/pcd.h"
#include "stereonav/io/png.h"

namespace stereonav::test {
namespace {

// 640x360 with a 0.24 m baseline: the room's disparities stay at ~12..60 px, as at 1280x720.
constexpr sim::PinholeCamera kCamera{640, 360, 350.f, 350.f, 319.5f, 179.5f, 0.24f};

// OpenCV FileStorage YAML (docs/calibration.md) for an ideal rectified rig.
std::string calibration_yaml(const sim::PinholeCamera& c) {
  const std::string k = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ " + std::to_string(c.fx) +
                        ", 0., " + std::to_string(c.cx) + ", 0., " + std::to_string(c.fy) + ", " +
                        std::to_string(c.cy) + ", 0., 0., 1. ]\n";
  const std::string d = "!!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n";
  return "%YAML:1.0\n---\nimage_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) +
         "\nK1: " + k + "D1: " + d + "K2: " + k + "D2: " + d +
         "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
         "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ " +
         std::to_string(-c.baseline_m) + ", 0., 0. ]\n";
}

class StereoOnReplay : public StereonavRun {};

TEST_F(StereoOnReplay, FirstSavedPairWithTheRecordingsCalibrationGivesTheScenesDepth) {
  const RenderedPair pair = render_test_pair(kCamera);
  const int w = static_cast<int>(kCamera.width), h = static_cast<int>(kCamera.height);
  const std::string rec = path("rec"), saved = path("saved");
  fs::create_directory(rec);
  fs::create_directory(saved);
  for (const char* key : {"000000", "000001"}) {
    io::write_png(rec + "/left_" + key + ".png", w, h, 1, pair.left.view().data);
    io::write_png(rec + "/right_" + key + ".png", w, h, 1, pair.right.view().data);
  }
  write_file(rec + "/calibration.yaml", calibration_yaml(kCamera));

  const Json g = stereonav_json({"grab", "--camera", "replay:" + rec, "--frames", "2", "--save", saved, "--json"});
  ASSERT_EQ(u64(g, "frames_ok"), 2u);
  const std::string calib = at(g, "calibration_file").text;
  ASSERT_EQ(calib, rec + "/calibration.yaml");

  const Json s = stereonav_json({"stereo", "--left", saved + "/left_000000.png", "--right", saved + "/right_000000.png",
                                 "--calib", calib, "--matcher", "fixed-bm", "--repeat", "2", "--json", "--pcd",
                                 path("cloud.pcd")});
  EXPECT_EQ(u64(s, "width"), kCamera.width);
  EXPECT_EQ(u64(s, "height"), kCamera.height);
  EXPECT_NEAR(num(s, "rectified.baseline_m"), 0.24, 1e-6);
  EXPECT_EQ(num(s, "heap_allocations_per_frame"), 0.0);
  PointCloud cloud;
  const io::PcdInfo info = io::read_pcd(path("cloud.pcd"), cloud);
  ASSERT_EQ(info.width, kCamera.width);
  ASSERT_EQ(info.height, kCamera.height);
  std::size_t valid = 0, good = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!std::isfinite(cloud.z()[i])) continue;
    ++valid;
    good += std::isfinite(pair.depth[i]) && std::fabs(cloud.z()[i] - pair.depth[i]) <= 0.03f * pair.depth[i];
  }
  EXPECT_EQ(valid, u64(s, "points"));
  EXPECT_GE(static_cast<double>(valid), 0.6 * w * h);
  EXPECT_GE(static_cast<double>(good), 0.95 * static_cast<double>(valid));
}

}  // namespace
}  // namespace stereonav::test
