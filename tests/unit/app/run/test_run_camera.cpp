// The sim camera in a run: the camera section's keys and each mode's defaults (pair: the 640x480
// module, 1280x720 selectable; disparity: the 320x240 ideal depth), the composed camera and the
// matcher's search range, the scenario's texture keys, and summary.json's `camera`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "run/config.h"
#include "run/perception.h"
#include "run_rig.h"
#include "stereonav/io/yaml_subset.h"
#include "thrown.h"

namespace stereonav::app::test {
namespace {

namespace fs = std::filesystem;

RunConfig run_config(const std::string& text) { return parse_run_config(io::yaml::parse(text, "run.yaml"), ""); }

TEST(RunCamera, EachModeHasItsDefaultsAndAnySizeCanBeSet) {
  EXPECT_EQ(run_config("").camera_mode, "pair");  // the matcher in the loop by default
  CameraGeometry g = camera_defaults(run_config(""));
  EXPECT_EQ(g.width, 640);
  EXPECT_EQ(g.height, 480);
  EXPECT_DOUBLE_EQ(g.hfov_deg, 90.0);
  g = camera_defaults(run_config("camera:\n  mode: pair\n  width: 1280\n  height: 720\n"));
  EXPECT_EQ(g.width, 1280);
  EXPECT_EQ(g.height, 720);
  EXPECT_DOUBLE_EQ(g.hfov_deg, 90.0);  // the same lens
  g = camera_defaults(run_config("camera:\n  mode: disparity\n"));  // "ideal depth": as before
  EXPECT_EQ(g.width, 320);
  EXPECT_EQ(g.height, 240);
  EXPECT_DOUBLE_EQ(g.hfov_deg, 90.0);
  const RunConfig c = run_config("camera:\n  mode: pair\n  sensor: ideal\n  seed: 7\n  hfov_deg: 85\n");
  EXPECT_EQ(c.camera_sensor, "ideal");
  EXPECT_EQ(c.camera_seed, 7);
  EXPECT_DOUBLE_EQ(camera_defaults(c).hfov_deg, 85.0);
  EXPECT_NE(stereonav::test::thrown_message<ConfigFileError>([] { run_config("camera:\n  sensor: noisy\n"); })
                .find("camera.sensor"),
            std::string::npos);
}

// sgm's penalties in the loop: P1 30 by default (the matcher's own default is 10), both keys
// reach the front end for sgm only (the other matchers' p1/p2 are grey-level units), and a P2 not
// above P1 is refused by name.
TEST(RunCamera, TheLoopsSgmPenaltiesReachTheFrontEnd) {
  stereo::StereoPipelineConfig composed;
  composed.matcher.kind = stereo::MatcherKind::kSgm;
  RunConfig c = run_config("");
  EXPECT_EQ(c.stereo_sgm_p1, 30);
  EXPECT_EQ(c.stereo_sgm_p2, 120);
  stereo::StereoPipelineConfig sc = stereo_front_config(composed, c);
  EXPECT_EQ(sc.matcher.p1, 30);
  EXPECT_EQ(sc.matcher.sgm_config().p1, 30);
  EXPECT_EQ(sc.matcher.sgm_config().p2, 120);
  c = run_config("stereo:\n  sgm_p1: 12\n  sgm_p2: 150\n  sgm_paths: 5\n");
  sc = stereo_front_config(composed, c);
  EXPECT_EQ(sc.matcher.sgm_config().p1, 12);
  EXPECT_EQ(sc.matcher.sgm_config().p2, 150);
  EXPECT_EQ(sc.matcher.sgm_config().paths, 5);
  composed.matcher.kind = stereo::MatcherKind::kFixedBm;
  EXPECT_EQ(stereo_front_config(composed, c).matcher.p1, 0);  // fixed-bm keeps its own
  EXPECT_NE(stereonav::test::thrown_message<ConfigFileError>([] { run_config("stereo:\n  sgm_p1: 50\n  sgm_p2: 40\n"); })
                .find("stereo.sgm_p2"),
            std::string::npos);
}

// The composed camera model and the matcher's search: surfaces down to 0.5 m from the camera.
TEST(RunCamera, PairModeComposesTheModuleCameraAndASearchThatReachesNearSurfaces) {
  struct Case {
    const char* mode;
    int width, height;
    float fx;
    int disparities;
  };
  for (const Case& k : {Case{"pair", 0, 0, 320.f, 128}, Case{"pair", 1280, 720, 640.f, 256},
                        Case{"disparity", 0, 0, 160.f, 64}}) {
    RunRig r;
    r.config.camera_mode = k.mode;
    r.config.camera_width = k.width;
    r.config.camera_height = k.height;
    RunPorts ports;
    const auto sim = compose_sim_board(r.board, r.config, r.scenario, &ports);
    EXPECT_EQ(ports.calibration.image_width, k.width > 0 ? k.width : (k.mode[0] == 'p' ? 640 : 320)) << k.mode;
    EXPECT_NEAR(ports.reproject.f_px, k.fx, 0.1f) << k.mode << " " << k.width;
    EXPECT_FLOAT_EQ(ports.reproject.baseline_m, 0.12f);
    EXPECT_EQ(ports.stereo.matcher.num_disparities, k.disparities) << k.mode << " " << k.width;
  }
}

TEST(RunCamera, ScenarioTextureKeysReachTheWorld) {
  const sim::Scenario s = parse_scenario(
      "name: t\nworld:\n  room: [0, -2, 6, 2]\n  walls:\n    - [3, -2, 3, -0.5]\n  boxes:\n    - [2, 0.5, 2.5, 1, 0.5]\n"
      "  wall_texture: 0.05\n  box_texture: 0.5\n  floor_texture: 0.8\n  ceiling_texture: 0.1\n"
      "  floor_patches:\n    - [1, -1, 2, 1, 0.02]\n  moving:\n    - path_m:\n        - [4, 0]\n      texture: 0.3\n"
      "robot:\n  start: [1, 0, 0]\nevents:\n  - at_s: 2\n    add_box: [4, 1, 4.5, 1.5]\n",
      "t.yaml");
  ASSERT_EQ(s.boxes.size(), 7u);  // 4 room walls, 1 wall, 1 box, the event's box
  for (int k = 0; k < 5; ++k) EXPECT_FLOAT_EQ(s.boxes[k].texture_strength, 0.05f) << k;
  EXPECT_FLOAT_EQ(s.boxes[5].texture_strength, 0.5f);
  EXPECT_FLOAT_EQ(s.boxes[6].texture_strength, 0.5f);
  EXPECT_FLOAT_EQ(s.movers[0].texture_strength, 0.3f);
  EXPECT_FLOAT_EQ(s.floor_texture_strength, 0.8f);
  EXPECT_FLOAT_EQ(s.ceiling_texture_strength, 0.1f);
  ASSERT_EQ(s.floor_patches.size(), 1u);
  EXPECT_FLOAT_EQ(s.floor_patches[0].texture_strength, 0.02f);
  EXPECT_FLOAT_EQ(s.floor_patches[0].max_x_m, 2.f);
  // Without the keys: strongly textured everywhere (the renderer's default).
  const sim::Scenario plain = parse_scenario(kLongRoom, "plain.yaml");
  for (const sim::WorldBox& b : plain.boxes) EXPECT_FLOAT_EQ(b.texture_strength, 1.f);
  EXPECT_NE(stereonav::test::thrown_message<ConfigFileError>([] {
              parse_scenario("name: t\nworld:\n  floor_patches:\n    - [1, -1, 2, 1, 2]\nrobot:\n  start: [0, 0, 0]\n", "t.yaml");
            }).find("floor patch"),
            std::string::npos);
}

// A few cycles, then the run's end writes summary.json into a fresh directory; its text without
// white space.
std::string summary_after_a_few_cycles(RunRig& r, const std::string& dir) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  r.out_dir = dir;
  r.config.map_save = false;
  r.start();
  for (int i = 0; i < 5; ++i) r.step();
  r.loop->end();
  std::string text;
  {
    std::ifstream f(dir + "/summary.json");
    text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  fs::remove_all(dir);
  text.erase(std::remove_if(text.begin(), text.end(), [](char c) { return c == ' ' || c == '\n'; }), text.end());
  return text;
}

TEST(RunCamera, SummaryJsonNamesTheCameraItsSizeAndTheMatcher) {
  {
    RunRig r;
    EXPECT_NE(summary_after_a_few_cycles(r, "camera_summary_disparity")
                  .find(R"("camera":{"mode":"disparity","width":320,"height":240,"matcher":"none","fps":)"),
              std::string::npos);
  }
  {
    RunRig r;
    r.config.camera_mode = "pair";
    r.config.stereo_matcher = "sgm";
    EXPECT_NE(summary_after_a_few_cycles(r, "camera_summary_sgm")
                  .find(R"("camera":{"mode":"pair","width":640,"height":480,"matcher":"sgm","fps":)"),
              std::string::npos);
  }
  {
    RunRig r;  // the composition's matcher when the config names none
    r.config.camera_mode = "pair";
    r.config.camera_width = 320;
    r.config.camera_height = 240;
    EXPECT_NE(summary_after_a_few_cycles(r, "camera_summary_default")
                  .find(R"("camera":{"mode":"pair","width":320,"height":240,"matcher":"sgm","fps":)"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace stereonav::app::test
