// Board files and the run config: strict parsing against the schema of docs/config.md.
#include "run/config.h"

#include <unistd.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "stereonav/board/board_files.h"
#include "stereonav/sim/embedded_files.h"

namespace stereonav::app {

namespace fs = std::filesystem;

const char* embedded_file(const std::string& repo_path) {
  std::size_t n = 0;
  const sim::EmbeddedFile* files = sim::embedded_files(&n);
  for (std::size_t k = 0; k < n; ++k) {
    if (repo_path == files[k].path) return files[k].text;
  }
  return nullptr;
}

std::vector<std::string> embedded_scenarios() {
  std::vector<std::string> out;
  std::size_t n = 0;
  const sim::EmbeddedFile* files = sim::embedded_files(&n);
  const std::string prefix = "board/sim/scenarios/", suffix = ".yaml";
  for (std::size_t k = 0; k < n; ++k) {
    const std::string p = files[k].path;
    if (p.rfind(prefix, 0) == 0 && p.size() > prefix.size() + suffix.size()) {
      out.push_back(p.substr(prefix.size(), p.size() - prefix.size() - suffix.size()));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string exe_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "";
  buf[n] = '\0';
  return fs::path(buf).parent_path().string();
}

BoardConfig parse_board(const io::yaml::Node& root, const std::string& base_dir) {
  BoardConfig b;
  Section top(&root, "");
  b.name = top.text("name", "");
  if (b.name.empty()) top.fail("name", "is required");
  b.description = top.text("description", "");
  {
    Section c = top.sub("camera");
    b.camera_uri = c.text("uri", b.camera_uri);
    b.camera_calibration = c.text("calibration", "");
    if (!b.camera_calibration.empty() && !fs::path(b.camera_calibration).is_absolute() && !base_dir.empty()) {
      b.camera_calibration = (fs::path(base_dir) / b.camera_calibration).string();
    }
    b.camera_height_m = static_cast<float>(c.number("height_m", b.camera_height_m, 0.05, 5.0));
    b.camera_pitch_deg = static_cast<float>(c.number("pitch_deg", b.camera_pitch_deg, -30.0, 60.0));
    b.camera_roll_deg = static_cast<float>(c.number("roll_deg", b.camera_roll_deg, -30.0, 30.0));
    b.camera_yaw_deg = static_cast<float>(c.number("yaw_deg", b.camera_yaw_deg, -180.0, 180.0));
    b.camera_x_m = static_cast<float>(c.number("x_m", b.camera_x_m, -2.0, 2.0));
    b.camera_y_m = static_cast<float>(c.number("y_m", b.camera_y_m, -2.0, 2.0));
    c.finish();
  }
  {
    Section c = top.sub("can");
    b.can_interface = c.text("interface", b.can_interface);
    b.can_protocol = c.choice("protocol", b.can_protocol, {"odrive", "canopen"});
    const std::vector<double> ids = c.numbers("node_ids", 2, 0, b.can_protocol == "odrive" ? 63 : 127);
    if (!ids.empty()) {
      b.node_id_left = static_cast<int>(ids[0]);
      b.node_id_right = static_cast<int>(ids[1]);
      if (b.node_id_left == b.node_id_right) c.fail("node_ids", "the two axes need different node ids");
    }
    b.watchdog = c.choice("watchdog", b.watchdog ? "on" : "off", {"on", "off"}) == "on";
    b.watchdog_timeout_ms = c.integer("watchdog_timeout_ms", b.watchdog_timeout_ms, 20, 5000);
    b.odrive_watchdog_timeout_endpoint =
        c.integer("odrive_watchdog_timeout_endpoint", b.odrive_watchdog_timeout_endpoint, 1, 65535);
    b.odrive_enable_watchdog_endpoint =
        c.integer("odrive_enable_watchdog_endpoint", b.odrive_enable_watchdog_endpoint, 1, 65535);
    if (b.odrive_watchdog_timeout_endpoint == b.odrive_enable_watchdog_endpoint) {
      c.fail("odrive_enable_watchdog_endpoint", "must differ from odrive_watchdog_timeout_endpoint");
    }
    b.canopen_abort_connection_option =
        c.integer("canopen_abort_connection_option", b.canopen_abort_connection_option, 1, 3);
    c.finish();
  }
  {
    Section c = top.sub("gpio");
    b.estop_none = c.has("estop") && c.choice("estop", "none", {"none"}) == "none";
    b.estop_chip = c.text("estop_chip", b.estop_chip);
    b.estop_line = c.integer("estop_line", b.estop_line, -1, 1023);
    const bool has_line = !b.estop_chip.empty() && b.estop_line >= 0;
    if (b.estop_none && (has_line || c.has("estop_chip") || c.has("estop_line"))) {
      c.fail("estop", "'none' and an e-stop line (estop_chip / estop_line) contradict each other");
    }
    // A real robot needs a way to stop it by hand; running without one must be written down.
    if (b.camera_uri != "sim:" && !has_line && !b.estop_none) {
      report_problem(root.source() + ": 'gpio.estop': board " + b.name +
                     ": a real board needs an e-stop: set gpio.estop_chip and gpio.estop_line, or write "
                     "'estop: none' in the gpio section to run without one (logged at every start)");
    }
    b.estop_active_low = c.flag("estop_active_low", b.estop_active_low);
    b.led_chip = c.text("led_chip", b.led_chip);
    b.led_line = c.integer("led_line", b.led_line, -1, 1023);
    b.led_active_low = c.flag("led_active_low", b.led_active_low);
    if (b.led_chip.empty() != (b.led_line < 0)) c.fail(b.led_chip.empty() ? "led_line" : "led_chip", "the status LED needs both led_chip and led_line");
    c.finish();
  }
  {
    Section c = top.sub("robot");
    b.robot_radius_m = static_cast<float>(c.number("radius_m", b.robot_radius_m, 0.05, 2.0));
    b.robot_height_m = static_cast<float>(c.number("height_m", b.robot_height_m, 0.05, 3.0));
    b.track_m = static_cast<float>(c.number("track_m", b.track_m, 0.05, 3.0));
    b.wheel_radius_m = static_cast<float>(c.number("wheel_radius_m", b.wheel_radius_m, 0.01, 1.0));
    b.gear_ratio = static_cast<float>(c.number("gear_ratio", b.gear_ratio, 0.01, 1000.0));
    const std::vector<double> dir = c.numbers("wheel_direction", 2, -1, 1);
    if (!dir.empty()) {
      if ((dir[0] != 1 && dir[0] != -1) || (dir[1] != 1 && dir[1] != -1)) c.fail("wheel_direction", "must be [±1, ±1]");
      b.direction_left = static_cast<int>(dir[0]);
      b.direction_right = static_cast<int>(dir[1]);
    }
    c.finish();
  }
  {
    Section c = top.sub("limits");
    b.v_max_mps = static_cast<float>(c.number("v_max_mps", b.v_max_mps, 0.01, 5.0));
    b.omega_max_radps = static_cast<float>(c.number("omega_max_radps", b.omega_max_radps, 0.01, 10.0));
    b.acc_lin_mps2 = static_cast<float>(c.number("acc_lin_mps2", b.acc_lin_mps2, 0.01, 10.0));
    b.acc_ang_radps2 = static_cast<float>(c.number("acc_ang_radps2", b.acc_ang_radps2, 0.01, 20.0));
    c.finish();
  }
  top.finish();
  return b;
}

BoardConfig load_board(const std::string& name_or_path) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  if (!looks_like_path) {
    if (const char* text = board::board_file(name_or_path)) {
      // Relative files of a compiled-in board resolve against the installed share dir.
      return parse_board(io::yaml::parse(text, "board/" + name_or_path + "/board.yaml"),
                         exe_dir() + "/../share/stereonav/board/" + name_or_path);
    }
    const std::string installed = exe_dir() + "/../share/stereonav/board/" + name_or_path + "/board.yaml";
    if (fs::exists(installed)) return parse_board(io::yaml::read_file(installed), fs::path(installed).parent_path().string());
    std::string known;
    for (const std::string& n : board::board_names()) known += (known.empty() ? "" : ", ") + n;
    throw ConfigFileError("--board: no board named '" + name_or_path + "' (known: " + known + ")");
  }
  if (!fs::exists(name_or_path)) throw ConfigFileError("--board: file not found: " + name_or_path);
  return parse_board(io::yaml::read_file(name_or_path), fs::path(name_or_path).parent_path().string());
}

BoardSource board_source(const std::string& name_or_path) {
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  std::string path = name_or_path;
  if (!looks_like_path) {
    if (const char* text = board::board_file(name_or_path)) {
      return {text, exe_dir() + "/../share/stereonav/board/" + name_or_path, "board/" + name_or_path + "/board.yaml"};
    }
    path = exe_dir() + "/../share/stereonav/board/" + name_or_path + "/board.yaml";
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigFileError("--board: cannot read " + path);
  std::ostringstream t;
  t << in.rdbuf();
  return {t.str(), fs::path(path).parent_path().string(), path};
}

std::string read_text_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigFileError(what + ": cannot read " + path);
  std::ostringstream t;
  t << in.rdbuf();
  return t.str();
}

CameraGeometry camera_defaults(const RunConfig& config) {
  const bool pair = config.camera_mode == "pair";
  CameraGeometry g;
  g.width = config.camera_width > 0 ? config.camera_width : (pair ? 640 : 320);
  g.height = config.camera_height > 0 ? config.camera_height : (pair ? 480 : 240);
  // 90 degrees in both modes (pair: f = 320 px at 640 wide, a RealSense-D435-class lens): with 64
  // degrees (f = 512 px) the robot turned past box sides it had never seen and touched them.
  g.hfov_deg = config.camera_hfov_deg > 0.0 ? config.camera_hfov_deg : 90.0;
  return g;
}

RunConfig parse_run_config(const io::yaml::Node& root, const std::string& base_dir) {
  RunConfig r;
  Section top(&root, "");
  auto resolve = [&](const std::string& p) {
    if (p.empty() || fs::path(p).is_absolute() || base_dir.empty()) return p;
    return (fs::path(base_dir) / p).string();
  };
  {
    Section c = top.sub("camera");
    r.camera_mode = c.choice("mode", r.camera_mode, {"disparity", "pair"});
    r.camera_width = c.integer("width", r.camera_width, 32, 4096);
    r.camera_height = c.integer("height", r.camera_height, 32, 4096);
    r.camera_fps = c.number("fps", r.camera_fps, 1.0, 120.0);
    r.camera_hfov_deg = c.number("hfov_deg", r.camera_hfov_deg, 20.0, 150.0);
    r.camera_sensor = c.choice("sensor", r.camera_sensor, {"module", "ideal"});
    r.camera_seed = c.integer("seed", r.camera_seed, 0, 2147483647);
    r.max_frame_age_ms = c.integer("max_frame_age_ms", r.max_frame_age_ms, 10, 10000);
    r.resume_frames = c.integer("resume_frames", r.resume_frames, 1, 100);
    c.finish();
  }
  {
    Section c = top.sub("stereo");
    if (c.has("matcher")) r.stereo_matcher = c.choice("matcher", "", {"bm", "sgbm", "fixed-bm", "sgm"});
    r.stereo_threads = c.integer("threads", r.stereo_threads, 0, 64);
    r.stereo_sgm_paths = std::stoi(c.choice("sgm_paths", "4", {"4", "5", "8"}));
    r.stereo_sgm_p1 = c.integer("sgm_p1", r.stereo_sgm_p1, 1, 222);
    r.stereo_sgm_p2 = c.integer("sgm_p2", r.stereo_sgm_p2, 1, 223);
    if (r.stereo_sgm_p2 <= r.stereo_sgm_p1) c.fail("sgm_p2", "must be larger than stereo.sgm_p1 (" + std::to_string(r.stereo_sgm_p1) + ")");
    c.finish();
  }
  {
    Section c = top.sub("perception");
    r.sigma_d_px = c.number("sigma_d_px", r.sigma_d_px, 0.0, 10.0);
    r.max_sigma_z_m = c.number("max_sigma_z_m", r.max_sigma_z_m, 0.01, 100.0);
    r.full_weight_sigma_m = c.number("full_weight_sigma_m", r.full_weight_sigma_m, 0.0, 100.0);
    r.max_jump_px = c.number("max_jump_px", r.max_jump_px, 0.0, 100.0);
    r.max_jump_ratio = c.number("max_jump_ratio", r.max_jump_ratio, 0.0, 10.0);
    r.jump_radius_px = c.integer("jump_radius_px", r.jump_radius_px, 1, 8);
    r.min_support = c.integer("min_support", r.min_support, 1, 255);
    r.perception_thread = c.choice("thread", r.perception_thread, {"auto", "inline", "worker"});
    c.finish();
  }
  {
    Section c = top.sub("control");
    r.rate_hz = c.number("rate_hz", r.rate_hz, 1.0, 200.0);
    r.v_max_mps = c.number("v_max_mps", 0.0, 0.01, 5.0);
    r.omega_max_radps = c.number("omega_max_radps", 0.0, 0.01, 10.0);
    r.acc_lin_mps2 = c.number("acc_lin_mps2", 0.0, 0.01, 10.0);
    r.acc_ang_radps2 = c.number("acc_ang_radps2", 0.0, 0.01, 20.0);
    r.wait_camera_s = c.number("wait_camera_s", r.wait_camera_s, 0.1, 600.0);
    r.wait_controllers_s = c.number("wait_controllers_s", r.wait_controllers_s, 0.1, 600.0);
    c.finish();
  }
  {
    Section c = top.sub("map");
    r.resolution_m = c.number("resolution_m", r.resolution_m, 0.02, 1.0);
    const std::vector<double> size = c.numbers("size_m", 2, 1.0, 500.0);
    if (!size.empty()) {
      r.map_width_m = size[0];
      r.map_height_m = size[1];
    }
    const std::vector<double> origin = c.numbers("origin_m", 2, -1e4, 1e4);
    if (!origin.empty()) {
      if (size.empty()) c.fail("origin_m", "needs size_m too");
      r.map_origin_x_m = origin[0];
      r.map_origin_y_m = origin[1];
    }
    r.map_hit = c.integer("hit", r.map_hit, 1, 127);
    r.map_miss = c.integer("miss", r.map_miss, 1, 127);
    r.map_occupied_above = c.integer("occupied_above", r.map_occupied_above, 0, 34);
    r.map_free_below = c.integer("free_below", r.map_free_below, -19, 0);
    r.map_stale_radius_m = c.number("stale_radius_m", r.map_stale_radius_m, 0.0, 2.0);
    r.map_load = resolve(c.text("load", ""));
    // The error_code form: a name the OS refuses (too long, no permission) is this key's error too,
    // not a filesystem_error past the callers (regression input in tests/fuzz/corpus/config_files_fuzz).
    std::error_code ec;
    if (!r.map_load.empty() && !fs::exists(r.map_load, ec)) {
      c.fail("load", (ec ? "cannot check the file (" + ec.message() + "): " : "file not found: ") + r.map_load);
    }
    r.map_save = c.flag("save", r.map_save);
    c.finish();
  }
  {
    Section c = top.sub("planner");
    r.min_passage_width_m = c.number("min_passage_width_m", r.min_passage_width_m, 0.0, 10.0);
    r.drift_margin_m = c.number("drift_margin_m", r.drift_margin_m, 0.0, 2.0);
    r.collision_margin_m = c.number("collision_margin_m", r.collision_margin_m, 0.0, 0.5);
    r.inflation_m = c.number("inflation_m", r.inflation_m, 0.0, 10.0);
    r.allow_unknown = c.flag("allow_unknown", r.allow_unknown);
    r.unknown_shadow_m = c.number("unknown_shadow_m", r.unknown_shadow_m, 0.0, 10.0);
    c.finish();
  }
  {
    Section c = top.sub("goal");
    const std::vector<double> p = c.numbers("position_m", 2, -1e4, 1e4);
    if (!p.empty()) {
      r.has_goal = true;
      r.goal_x_m = p[0];
      r.goal_y_m = p[1];
    }
    r.goal_file = resolve(c.text("file", ""));
    r.goal_socket = resolve(c.text("socket", ""));
    if (r.goal_socket.size() >= 100) c.fail("socket", "path longer than a Unix socket allows (107 bytes)");
    c.finish();
  }
  {
    Section c = top.sub("run");
    r.time_limit_s = c.number("time_limit_s", r.time_limit_s, 0.0, 1e7);
    r.abort_on_allocation = c.flag("abort_on_allocation", r.abort_on_allocation);
    r.progress_period_s = c.number("progress_period_s", r.progress_period_s, 0.1, 3600.0);
    r.counters_period_s = c.number("counters_period_s", r.counters_period_s, 0.1, 86400.0);
    r.metrics_file = resolve(c.text("metrics_file", ""));
    r.progress = c.flag("progress", r.progress);
    r.state_dir = resolve(c.text("state_dir", ""));
    c.finish();
  }
  {
    Section c = top.sub("realtime");
    r.realtime.lock_memory = c.flag("lock_memory", r.realtime.lock_memory);
    r.realtime.priority = c.integer("priority", r.realtime.priority, 0, 99);
    r.realtime.cpu = c.integer("cpu", r.realtime.cpu, -1, 1023);
    r.realtime.optional = c.flag("optional", r.realtime.optional);
    c.finish();
  }
  r.compute = top.choice("compute", r.compute, {"cpu", "cuda"});
  top.finish();
  return r;
}

RunConfig load_run_config(const std::string& path) {
  if (!fs::exists(path)) throw ConfigFileError("--config: file not found: " + path);
  RunConfig r = parse_run_config(io::yaml::read_file(path), fs::path(path).parent_path().string());
  r.source = path;
  return r;
}

}  // namespace stereonav::app
