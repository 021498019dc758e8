// `stereonav check-config`: validates what `run` would read — the board file, the run config, the
// camera calibration, the recorded map, the camera URI's syntax and the stage settings — without
// opening any device, and lists every problem with file, line and key (exit 0 valid, 78 invalid).
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "run/compose_hw.h"
#include "run/config.h"
#include "run/drive_config.h"
#include "run/exit_status.h"
#include "run/schema.h"
#include "run/setup.h"
#include "stereonav/hal/camera.h"
#include "stereonav/io/ros_map.h"
#include "stereonav/stereo/calibration.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav check-config --board NAME|FILE [--config FILE]\n"
    "  Validates the board file, the run config, the camera calibration (camera.calibration), the\n"
    "  recorded map (map.load), the camera URI's syntax and the settings of every stage, as `run`\n"
    "  would, without opening the camera, the CAN bus or GPIO. Lists every problem as\n"
    "  FILE:LINE: 'KEY': what (a key's line when the key is there, its section's otherwise).\n"
    "Exit status: 0 valid; 78 (EX_CONFIG) invalid, as `stereonav run` exits on the same problems; 2 usage.\n";

// "file:line: 'a.b'" for the deepest part of `dotted` that exists in `root` (the file when none).
std::string where(const io::yaml::Node& root, const std::string& dotted) {
  const io::yaml::Node* n = &root;
  std::size_t at = 0;
  while (at <= dotted.size()) {
    const std::size_t dot = dotted.find('.', at);
    const std::string key = dotted.substr(at, dot == std::string::npos ? std::string::npos : dot - at);
    const io::yaml::Node* c = n->find(key);
    if (c == nullptr) break;
    n = c;
    if (dot == std::string::npos) break;
    at = dot + 1;
  }
  return n->source() + (n == &root ? "" : ":" + std::to_string(n->line())) + ": '" + dotted + "'";
}

// Runs `f`, turning what it throws into problems (a collector is active, so most are recorded and
// do not throw; what still throws is one problem that ends that part of the check).
template <typename F>
bool checked(ProblemCollector& problems, const std::string& prefix, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    problems.add(prefix + e.what());
    return false;
  }
}

}  // namespace

int cmd_check_config(int argc, char** argv) {
  const CliArgs args(argc, argv, 2, {{"help", false}, {"board", true}, {"config", true}});
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto board_name = args.str("board");
  if (!board_name) throw UsageError("--board NAME|FILE is required (e.g. --board /etc/stereonav/board.yaml)");
  const auto config_path = args.str("config");

  ProblemCollector problems;
  std::optional<io::yaml::Node> board_root, config_root;
  BoardConfig board;
  RunConfig config;
  bool board_ok = checked(problems, "", [&] {
    const BoardSource src = board_source(*board_name);
    board_root = io::yaml::parse(src.text, src.name);
    board = load_board(*board_name);
  });
  bool config_ok = true;
  if (config_path) {
    config_ok = checked(problems, "", [&] {
      if (!std::filesystem::exists(*config_path)) throw ConfigFileError("--config: file not found: " + *config_path);
      config_root = io::yaml::read_file(*config_path);
      config = load_run_config(*config_path);
    });
  }
  const std::size_t file_problems = problems.problems().size();

  std::string calibration = "none (the simulator)";
  if (board_ok && board.camera_uri != "sim:") {
    // The camera URI's syntax and parameters (make_camera parses; open() would touch the device).
    std::string error;
    if (!hal::make_camera(board.camera_uri, hal::CameraOptions{}, &error)) {
      problems.add(where(*board_root, "camera.uri") + ": " + error);
    }
    if (board.camera_calibration.empty()) {
      problems.add(where(*board_root, "camera.calibration") + ": " + missing_calibration_text());
      calibration = "missing";
    } else {
      calibration = board.camera_calibration;
      checked(problems, where(*board_root, "camera.calibration") + ": ",
              [&] { (void)stereo::load_calibration(board.camera_calibration); });
    }
  }
  std::string map = "none";
  if (config_ok && !config.map_load.empty() && std::filesystem::exists(config.map_load)) {
    map = config.map_load;
    checked(problems, where(*config_root, "map.load") + ": ", [&] {
      map::StateGrid grid;
      io::load_ros_map(config.map_load, &grid);
    });
  }
  // The stages' settings from both files together, as the run's init builds them.
  if (board_ok && config_ok && problems.problems().size() == file_problems) {
    checked(problems, "", [&] {
      check_drive_safety(board, config);
      (void)core_config(board, 640 * 480);
      (void)occupancy_config(config, MapExtent{}, nullptr);
      const MotionLimits lim = motion_limits(board, config);
      const double period_s = 1.0 / config.rate_hz;
      (void)navigator_config(board, config, lim, period_s, 800 * 800);
      (void)kinematics_config(board);
      (void)gate_config(config, lim, period_s);
    });
  }

  const std::string what = "board " + *board_name + (config_path ? ", config " + *config_path : std::string());
  if (problems.problems().empty()) {
    std::printf("check-config: %s: valid (calibration %s, map %s)\n", what.c_str(), calibration.c_str(), map.c_str());
    return kExitOk;
  }
  std::printf("check-config: %s: %zu problem%s\n", what.c_str(), problems.problems().size(),
              problems.problems().size() == 1 ? "" : "s");
  for (const std::string& p : problems.problems()) std::printf("  %s\n", p.c_str());
  return kExitConfig;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("check-config",
                  "validate a board, run config, calibration and map without opening devices (exit 78 if invalid)",
                  stereonav::app::cmd_check_config)
