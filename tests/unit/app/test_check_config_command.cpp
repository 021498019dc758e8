// `stereonav check-config`: every problem of a board + config + calibration + map listed with
// file, line and key, exit 78 (EX_CONFIG) when there is one, 0 when valid; no device opened.
#include <gtest/gtest.h>

#include <string>

#include "cli_harness.h"
#include "stereonav/io/ros_map.h"

namespace stereonav::test {
namespace {

constexpr const char* kCalibration =
    "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
    "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 320., 0., 319.5, 0., 320., 239.5, 0., 0., 1. ]\n"
    "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
    "K2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 320., 0., 319.5, 0., 320., 239.5, 0., 0., 1. ]\n"
    "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
    "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
    "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.12, 0., 0. ]\n";

// A real board (a GigE camera by name, CAN, no e-stop line written down) as an installer writes it.
std::string board_yaml(const std::string& calibration_line) {
  return "name: robot\ncamera:\n  uri: gige:Cam-1\n" + calibration_line + "  height_m: 0.4\ncan:\n  interface: can0\n"
         "gpio:\n  estop: none\n";
}

class CheckConfig : public StereonavRun {};

TEST_F(CheckConfig, TheSimulatorBoardIsValid) {
  const RunResult r = stereonav({"check-config", "--board", "sim"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "valid");
}

TEST_F(CheckConfig, AShippedJetsonBoardNamesTheMissingCalibrationAndHowToMakeIt) {
  const RunResult r = stereonav({"check-config", "--board", "jetson-orin-nano"});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.out, "board/jetson-orin-nano/board.yaml:");
  EXPECT_CONTAINS(r.out, "'camera.calibration': is required for a real camera");
  EXPECT_CONTAINS(r.out, "stereonav calibrate");
  EXPECT_CONTAINS(r.out, "1 problem");
}

TEST_F(CheckConfig, EveryProblemIsListedWithFileLineAndKey) {
  write_file(path("board.yaml"), board_yaml(""));
  write_file(path("run.yaml"), "control:\n  rate_hz: fast\n  rate_hzz: 1\nmap:\n  hit: 900\n  load: nowhere.yaml\nplanner: 3\n");
  const RunResult r = stereonav({"check-config", "--board", path("board.yaml"), "--config", path("run.yaml")});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.out, path("run.yaml") + ":2: 'control.rate_hz': must be a number");
  EXPECT_CONTAINS(r.out, path("run.yaml") + ":3: 'control.rate_hzz': unknown key");
  EXPECT_CONTAINS(r.out, path("run.yaml") + ":5: 'map.hit': must be in [1, 127]");
  EXPECT_CONTAINS(r.out, path("run.yaml") + ":6: 'map.load': file not found");
  EXPECT_CONTAINS(r.out, path("run.yaml") + ":7: 'planner': must be a mapping");
  EXPECT_CONTAINS(r.out, path("board.yaml") + ":3: 'camera.calibration': is required");  // the camera section's line
  EXPECT_CONTAINS(r.out, "6 problems");
}

TEST_F(CheckConfig, ACompleteRealBoardWithCalibrationAndMapIsValidWithoutItsDevices) {
  write_file(path("stereo.yaml"), kCalibration);
  write_file(path("board.yaml"), board_yaml("  calibration: stereo.yaml\n"));
  map::StateGrid grid(map::GridGeometry{40, 30, 0.05f, -1.f, -1.f});
  grid.fill(map::CellState::kFree);
  io::save_ros_map(path("map.yaml"), grid);
  write_file(path("run.yaml"), "map:\n  load: map.yaml\n");
  const RunResult r = stereonav({"check-config", "--board", path("board.yaml"), "--config", path("run.yaml")});
  EXPECT_EQ(r.exit_code, 0) << r;  // no camera named Cam-1 and no can0 here: not opened
  EXPECT_CONTAINS(r.out, "valid (calibration " + path("stereo.yaml") + ", map " + path("map.yaml") + ")");
}

TEST_F(CheckConfig, ABrokenCalibrationAndABadCameraUriAreNamed) {
  write_file(path("stereo.yaml"), std::string(kCalibration).replace(std::string(kCalibration).find("-0.12"), 5, "0.0"));
  std::string board = board_yaml("  calibration: stereo.yaml\n");
  board.replace(board.find("gige:Cam-1"), 10, "usb:1234");
  write_file(path("board.yaml"), board);
  const RunResult r = stereonav({"check-config", "--board", path("board.yaml")});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.out, path("board.yaml") + ":3: 'camera.uri': camera URI 'usb:1234': unknown scheme");
  EXPECT_CONTAINS(r.out, path("board.yaml") + ":4: 'camera.calibration': ");
  EXPECT_CONTAINS(r.out, "stereo.yaml: T: baseline is zero");
  EXPECT_CONTAINS(r.out, "2 problems");
}

TEST_F(CheckConfig, RunExitsWithTheSameStatusOnTheSameProblem) {
  write_file(path("run.yaml"), "control:\n  rate_hz: fast\n");
  const RunResult c = stereonav({"check-config", "--board", "sim", "--config", path("run.yaml")});
  const RunResult r = stereonav({"run", "--board", "sim", "--config", path("run.yaml")});
  EXPECT_EQ(c.exit_code, 78) << c;
  EXPECT_EQ(r.exit_code, 78) << r;
}

}  // namespace
}  // namespace stereonav::test
