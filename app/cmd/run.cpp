// `stereonav run`: the main job on a board — camera in, velocity setpoints out — with the simulator
// as the embedded default board. Validates the board file, the config and the scenario before
// anything is driven; docs/app.md and docs/config.md describe it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/live_server.h"
#include "run/compose_hw.h"
#include "run/compose_sim.h"
#include "run/config.h"
#include "run/exit_status.h"
#include "run/loop.h"
#include "run/scenario_file.h"
#include "stereonav/hal/sd_notify.h"
#include "stereonav/io/ros_map.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav run --board NAME [--config FILE] [--scenario NAME|FILE] [--goal X,Y] [--out DIR]\n"
    "                     [--clear-errors] [--record FILE.mcap] [--record-images N] [--live [ADDR:]PORT]\n"
    "  --board NAME       a board (board/<name>/board.yaml, compiled in) or a board file; `sim` is the simulator\n"
    "  --config FILE      run config (docs/config.md); validated before anything moves\n"
    "  --scenario S       sim board: a bundled scenario (default, corridor, ...) or a scenario file\n"
    "  --goal X,Y         goal in map coordinates (metres), overrides the config's and the scenario's\n"
    "  --out DIR          where summary.json, map.yaml/.pgm and run.png go (default: no files)\n"
    "  --record FILE      record the run as MCAP (camera, disparity, clouds, map, plans, tf, odom, cmd_vel,\n"
    "                     state; docs/recording.md): opens in Foxglove / Lichtblick\n"
    "  --record-images N  record (and serve) every N-th camera frame's images (default 1: every frame)\n"
    "  --live [ADDR:]PORT serve the same topics live to Foxglove / Lichtblick (WebSocket, foxglove.websocket.v1;\n"
    "                     bound to 127.0.0.1 unless ADDR is given); the sim board then runs in real time\n"
    "  --live-unpaced     with --live on the sim board: do not pace simulated time to real time\n"
    "  --list-scenarios   print the bundled scenarios and exit\n"
    "  --clear-errors     clear the motor controllers' errors at start (ODrive Clear_Errors, CiA 402 fault\n"
    "                     reset): an operator's decision after looking at the cause; without it a controller\n"
    "                     that reports an error at start is a FAULT (logged when used)\n"
    "Exit status: 0 the run ended normally (goal reached, closest reachable point reached, or SIGINT/SIGTERM/\n"
    "SIGHUP/SIGQUIT: zero velocity, controllers idle, outputs written);\n"
    "2 usage error; 3 the run ended without reaching (time limit, FAULT); 69 a device (camera, CAN, GPIO) not\n"
    "there at start, after waiting control.wait_camera_s (nothing driven; systemd retries);\n"
    "78 bad board / config / calibration / map / scenario (nothing driven; `stereonav check-config` lists every\n"
    "problem; systemd does not retry); 1 any other failure before driving.\n";

// A CAN interface or GPIO chip not there yet at boot (a driver still loading, a USB-CAN adapter
// enumerating) is waited for, as the camera is: the board is composed again every second for
// the longer of control.wait_camera_s / wait_controllers_s, each try logged and told to systemd,
// then DeviceError (exit 69). Without the wait systemd's restarts hit its start limit in seconds.
std::shared_ptr<HardwareBoard> compose_waiting_for_devices(const BoardConfig& board, const RunConfig& config,
                                                           RunPorts* ports) {
  const double wait_s = std::max(config.wait_camera_s, config.wait_controllers_s);
  const hal::SystemdNotifier systemd = hal::SystemdNotifier::from_environment();
  const auto t0 = std::chrono::steady_clock::now();
  for (int tries = 1;; ++tries) {
    try {
      *ports = RunPorts{};
      return compose_hardware_board(board, config, ports);
    } catch (const DeviceError& e) {
      const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (waited >= wait_s) {
        char why[64];
        std::snprintf(why, sizeof why, " (waited %.1f s, %d tries)", waited, tries);
        throw DeviceError(e.what() + std::string(why));
      }
      const std::string line = std::string("waiting for the board's devices: ") + e.what() + "; retrying every 1 s for up to " +
                               std::to_string(static_cast<int>(std::ceil(wait_s))) + " s (try " + std::to_string(tries) + ")";
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
      systemd.notify("STATUS=WAIT_DEVICES: " + line + "\nEXTEND_TIMEOUT_USEC=3000000");
      std::this_thread::sleep_for(std::chrono::seconds(1));
    }
  }
}

}  // namespace

int cmd_run(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {{"help", false},     {"board", true}, {"config", true},
                                         {"scenario", true},  {"goal", true},  {"out", true},
                                         {"list-scenarios", false}, {"clear-errors", false},
                                         {"record", true},    {"record-images", true},
                                         {"live", true},      {"live-unpaced", false}};
  CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.has("list-scenarios")) {
    for (const std::string& n : embedded_scenarios()) std::printf("%s\n", n.c_str());
    return 0;
  }
  const auto board_name = args.str("board");
  if (!board_name) throw UsageError("--board NAME is required (e.g. --board sim)");
  try {
    const BoardConfig board = load_board(*board_name);
    RunConfig config = args.has("config") ? load_run_config(*args.str("config")) : RunConfig{};
    config.clear_errors = args.has("clear-errors");
    config.record_path = args.str_or("record", "");
    config.live_endpoint = args.str_or("live", "");
    config.live_paced = !args.has("live-unpaced");
    if (args.has("live-unpaced") && config.live_endpoint.empty()) throw UsageError("--live-unpaced needs --live [ADDR:]PORT");
    if (args.has("live")) {
      std::string address, error;
      int port = 0;
      if (!parse_live_endpoint(config.live_endpoint, &address, &port, &error)) throw UsageError(error);
    }
    if (const auto every = args.str("record-images")) {
      char* end = nullptr;
      const long n = std::strtol(every->c_str(), &end, 10);
      if (end == every->c_str() || *end != '\0' || n < 1 || n > 1000000) {
        throw UsageError("--record-images wants a whole number of frames >= 1, got '" + *every + "'");
      }
      if (config.record_path.empty() && !args.has("live")) throw UsageError("--record-images needs --record FILE.mcap or --live");
      config.record_images_every = static_cast<int>(n);
    }
    if (const auto goal = args.str("goal")) {
      const std::size_t comma = goal->find(',');
      char* end1 = nullptr;
      char* end2 = nullptr;
      const std::string a = goal->substr(0, comma), b = comma == std::string::npos ? "" : goal->substr(comma + 1);
      const double x = std::strtod(a.c_str(), &end1), y = std::strtod(b.c_str(), &end2);
      if (comma == std::string::npos || a.empty() || b.empty() || *end1 != '\0' || *end2 != '\0' || !std::isfinite(x) ||
          !std::isfinite(y)) {
        throw UsageError("--goal wants X,Y in metres, got '" + *goal + "'");
      }
      config.has_goal = true;
      config.goal_x_m = x;
      config.goal_y_m = y;
    }
    // systemd's StateDirectory= (the unit's) when the config names no state directory.
    if (config.state_dir.empty()) {
      if (const char* sd = std::getenv("STATE_DIRECTORY")) config.state_dir = sd;
    }
    const std::string out_dir = args.str_or("out", "");
    const bool is_sim = board.camera_uri == "sim:";
    if (!is_sim && args.has("scenario")) throw UsageError("--scenario is for the simulator board only");

    // What replay needs to rebuild this run (the files as read now, the overrides).
    if (!config.record_path.empty()) {
      const BoardSource bs = board_source(*board_name);
      auto& s = config.record_setup;
      s.emplace_back("board", *board_name);
      s.emplace_back("board_yaml", bs.text);
      s.emplace_back("board_dir", bs.base_dir);
      if (const auto c = args.str("config")) {
        s.emplace_back("config", *c);
        s.emplace_back("config_yaml", read_text_file(*c, "--config"));
        s.emplace_back("config_dir", std::filesystem::path(*c).parent_path().string());
      }
      if (is_sim) s.emplace_back("scenario_yaml", scenario_text(args.str_or("scenario", "default")));
      if (!board.camera_calibration.empty() && std::filesystem::exists(board.camera_calibration)) {
        s.emplace_back("calibration_yaml", read_text_file(board.camera_calibration, "camera.calibration"));
      }
      if (config.has_goal) {
        char g[80];
        std::snprintf(g, sizeof g, "%.17g,%.17g", config.goal_x_m, config.goal_y_m);
        s.emplace_back("goal", g);
      }
      s.emplace_back("clear_errors", config.clear_errors ? "1" : "0");
      std::string line = "stereonav";
      for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
      s.emplace_back("command_line", line);
    }
    RunPorts ports;
    std::shared_ptr<SimBoard> sim_board;
    std::shared_ptr<HardwareBoard> hw_board;
    if (is_sim) {
      const sim::Scenario scenario = load_scenario(args.str_or("scenario", "default"));
      sim_board = compose_sim_board(board, config, scenario, &ports);
    } else {
      hw_board = compose_waiting_for_devices(board, config, &ports);
    }
    RunLoop loop(board, config, ports, out_dir);
    const RunResult r = loop.run();
    std::printf("\nstereonav run: %s on board %s%s%s: %s\n", r.reached ? "goal reached" : "goal not reached",
                board.name.c_str(), ports.scenario_name.empty() ? "" : ", scenario ", ports.scenario_name.c_str(),
                r.reason.c_str());
    if (!out_dir.empty()) {
      const std::filesystem::path d(out_dir);
      std::printf("  summary: %s\n", (d / "summary.json").string().c_str());
      std::printf("  picture: %s\n", (d / "run.png").string().c_str());
      if (config.map_save) std::printf("  map:     %s (+ map.pgm)\n", (d / "map.yaml").string().c_str());
    }
    return r.exit_code;
  } catch (const ConfigFileError& e) {
    std::fprintf(stderr, "stereonav run: %s\nnothing was driven.\n", e.what());
    return kExitConfig;
  } catch (const io::yaml::YamlError& e) {
    std::fprintf(stderr, "stereonav run: %s\nnothing was driven.\n", e.what());
    return kExitConfig;
  } catch (const io::RosMapError& e) {
    std::fprintf(stderr, "stereonav run: map.load: %s\nnothing was driven.\n", e.what());
    return kExitConfig;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "stereonav run: %s\nnothing was driven.\n", e.what());
    return kExitUnavailable;
  } catch (const StartError& e) {
    std::fprintf(stderr, "stereonav run: %s\nnothing was driven.\n", e.what());
    return kExitFailure;
  }
}

}  // namespace stereonav::app

STEREONAV_COMMAND("run", "run the robot on a board (camera in, setpoints out); the simulator is --board sim",
                  stereonav::app::cmd_run)
