// `stereonav run`: the board description (board/<name>/board.yaml: the wiring as data) and the
// run config (--config FILE), both validated at start; docs/config.md is the schema.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "run/realtime.h"
#include "run/schema.h"

namespace stereonav::app {

// One board's wiring and geometry.
struct BoardConfig {
  std::string name;
  std::string description;
  std::string camera_uri = "sim:";  // sim: | replay:DIR | gige:NAME | uvc:VID:PID
  std::string camera_calibration;   // stereo calibration file (real cameras), resolved against the board file
  // Camera on the robot (robot frame: x forward, y left, z up; origin on the floor).
  float camera_height_m = 0.5f, camera_pitch_deg = 15.f, camera_roll_deg = 0.f, camera_yaw_deg = 0.f;
  float camera_x_m = 0.f, camera_y_m = 0.f;
  std::string can_interface = "sim";  // sim: the in-process bus; else a SocketCAN interface (can0, vcan0)
  std::string can_protocol = "odrive";  // odrive | canopen
  int node_id_left = 0, node_id_right = 1;
  // The controllers' own watchdog, armed and read back at every start (docs/can.md); `watchdog:
  // off` skips it (logged at every start). Endpoint ids: ODrive firmware 0.6.10 defaults.
  bool watchdog = true;
  int watchdog_timeout_ms = 300;  // > 2 control periods (checked against control.rate_hz)
  int odrive_watchdog_timeout_endpoint = 200, odrive_enable_watchdog_endpoint = 201;
  int canopen_abort_connection_option = 3;  // 0x6007: 1 fault, 2 disable voltage, 3 quick stop
  std::string estop_chip;  // "" = no e-stop line (sim: the scripted e-stop)
  int estop_line = -1;
  bool estop_none = false;  // gpio `estop: none`: a real board without e-stop, said explicitly
  bool estop_active_low = true;
  // The status LED (run_state.h status_led_on): chip label/name and line; -1: none.
  std::string led_chip;
  int led_line = -1;
  bool led_active_low = false;
  float robot_radius_m = 0.25f, robot_height_m = 0.6f, track_m = 0.40f, wheel_radius_m = 0.08f;
  float gear_ratio = 1.f;        // motor turns per wheel turn
  int direction_left = 1, direction_right = 1;  // +1 / -1: axis sign for forward motion
  float v_max_mps = 0.5f, omega_max_radps = 1.0f, acc_lin_mps2 = 0.5f, acc_ang_radps2 = 1.5f;
};

// The run config: everything a deployment may tune. Defaults are the board's where it has one.
struct RunConfig {
  // Command line only (`run --record FILE.mcap --record-images N`): the MCAP recording, and every
  // how many camera frames the images go into it (docs/recording.md). Empty: no recording.
  std::string record_path;
  int record_images_every = 1;
  // What `stereonav replay` needs to rebuild the run (board, config and scenario texts, command-line
  // overrides; docs/recording.md), written into the recording's metadata by the command.
  std::vector<std::pair<std::string, std::string>> record_setup;
  // Command line only (`run --live [ADDR:]PORT`): the Foxglove WebSocket server's address and port
  // ("" = none); on the sim board simulated time is then paced to real time unless live_paced is
  // false (`--live-unpaced`: tests).
  std::string live_endpoint;
  bool live_paced = true;
  std::string compute = "cpu";  // cpu | cuda (the core pipeline on the GPU; CPU fallback with a message)
  // camera
  std::string camera_mode = "pair";  // sim only: pair (the stereo front end in the loop) | disparity (ideal depth)
  // Sim camera size and lens; 0 = the mode's (camera_defaults below).
  int camera_width = 0, camera_height = 0;
  double camera_fps = 10.0;
  double camera_hfov_deg = 0.0;
  std::string camera_sensor = "module";  // sim pair mode: module (noise, eyes differ) | ideal
  int camera_seed = 1;                   // sim pair mode: the sensor noise's seed
  int max_frame_age_ms = 200;
  int resume_frames = 3;
  // stereo (stereo-pair cameras): the matcher, "" = the composition's (fixed-bm); sgm's threads
  // (0 = the cores) and paths (4, 5 or 8: SgmConfig::paths)
  std::string stereo_matcher;
  int stereo_threads = 0;
  int stereo_sgm_paths = 4;
  // sgm's smoothness penalties in the loop (census Hamming units). P1 30, not the matcher's 10:
  // on weakly textured surfaces the larger P1 gives a third of the wrong depth (docs/mapping.md).
  int stereo_sgm_p1 = 30, stereo_sgm_p2 = 120;
  // perception against stereo matching errors (docs/mapping.md): the depth model (disparity error
  // sigma_d, the sigma_Z bound that sets the usable range, the sigma_Z of full-weight evidence),
  // depth-discontinuity rejection, obstacle support (points per cell per frame)
  // max_sigma_z 0.2 m: two map cells; beyond it a hit lands in the wrong cell more often than not
  // (docs/mapping.md has the pair-mode runs that chose it).
  double sigma_d_px = 0.5, max_sigma_z_m = 0.2, full_weight_sigma_m = 0.05;
  double max_jump_px = 1.0, max_jump_ratio = 0.1;
  int jump_radius_px = 2;
  int min_support = 3;
  // Where frames are perceived (run/perception.h): "inline" in the control cycle, "worker" on a
  // thread of its own, "auto" the worker on a real clock and inline in simulated time.
  std::string perception_thread = "auto";
  // control
  double rate_hz = 10.0;
  double v_max_mps = 0.0, omega_max_radps = 0.0, acc_lin_mps2 = 0.0, acc_ang_radps2 = 0.0;  // 0: board's
  double wait_camera_s = 5.0, wait_controllers_s = 5.0;
  // map
  double resolution_m = 0.1;
  double map_width_m = 0.0, map_height_m = 0.0, map_origin_x_m = 0.0, map_origin_y_m = 0.0;  // 0 size: scenario's
  // evidence per frame (log-odds, 0.1 nat units): a hit, a miss, the occupied / free thresholds
  int map_hit = 4, map_miss = 2, map_occupied_above = 5, map_free_below = -2;
  double map_stale_radius_m = 0.4;  // free cells beside a new obstacle, unobserved since: unknown and blocked
  std::string map_load;   // a recorded map (ROS YAML) to start from
  bool map_save = true;   // save the recorded map at exit (into --out)
  // planner
  double min_passage_width_m = 0.7, drift_margin_m = 0.05, inflation_m = 0.5;
  double collision_margin_m = 0.03;  // the local planner's hard clearance beyond the robot radius
  bool allow_unknown = true;
  // Unknown cells this close to an occupied one plan as blocked (plan::InflationConfig); 0 = off,
  // the default: 0.3 removed a wall-end contact but cost elsewhere (docs/mapping.md).
  double unknown_shadow_m = 0.0;
  // goal
  bool has_goal = false;
  double goal_x_m = 0.0, goal_y_m = 0.0;
  std::string goal_file;    // watched: "X Y" on its last line; re-read when it changes
  std::string goal_socket;  // Unix datagram socket: each datagram "X Y"
  // run
  double time_limit_s = 0.0;  // sim: 0 = the scenario's; real boards: 0 = until a signal
  bool abort_on_allocation = false;
  // realtime: the control thread at the end of init (run/realtime.h; docs/app.md "Real time").
  RealtimeConfig realtime;
  double progress_period_s = 1.0;
  double counters_period_s = 10.0;
  std::string metrics_file;  // "": none; else the counters as a Prometheus textfile, every counters_period_s
  bool progress = true;
  // Where the e-stop latch and the unclean-exit marker persist across restarts ("" = not persisted;
  // `stereonav run` then takes $STATE_DIRECTORY, set by systemd's StateDirectory=).
  std::string state_dir;
  std::string source = "(defaults)";
  // Command line only (`stereonav run --clear-errors`), never from a file: Clear_Errors / fault
  // reset of the controllers at start is an operator's decision.
  bool clear_errors = false;
};

// The sim camera's size and lens with the mode's defaults filled in: disparity ("ideal depth")
// 320x240 at 90 degrees; pair (a real module, docs/simulator.md) 640x480 at 64 degrees
// (f = 512 px, B = 0.12 m).
struct CameraGeometry {
  int width = 0, height = 0;
  double hfov_deg = 0.0;
};
CameraGeometry camera_defaults(const RunConfig& config);

// Reads and validates; throws ConfigFileError naming the key. Relative file names (map.load,
// goal.file) are resolved against the config file's directory; a missing map file is an error.
RunConfig load_run_config(const std::string& path);
RunConfig parse_run_config(const io::yaml::Node& root, const std::string& base_dir);

// Board files: board/<name>/board.yaml. Looked up by name among the boards compiled into the
// binary, then <exe dir>/../share/stereonav/board/<name>/board.yaml, then as a path.
BoardConfig load_board(const std::string& name_or_path);
BoardConfig parse_board(const io::yaml::Node& root, const std::string& base_dir);
// A board file's text and the directory its relative paths resolve against (what load_board reads).
struct BoardSource {
  std::string text, base_dir, name;
};
BoardSource board_source(const std::string& name_or_path);
std::string read_text_file(const std::string& path, const std::string& what);  // ConfigFileError

// Text of a scenario compiled into the binary ("board/sim/scenarios/x.yaml"); nullptr when there
// is none by that name. The board files: stereonav/board/board_files.h.
const char* embedded_file(const std::string& repo_path);
// The bundled scenario names, sorted.
std::vector<std::string> embedded_scenarios();
// The executable's directory ("" when unknown).
std::string exe_dir();

}  // namespace stereonav::app
