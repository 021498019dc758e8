// The simulator board's composition root: maps the board file and the run config onto the sim
// rig (board/sim's SimRig: physics, events, pacing) and the drive side, and fills the loop's ports.
#include "run/compose_sim.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "run/can_tap.h"
#include "run/drive_config.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/sim/map_truth.h"
#include "stereonav/sim/sim_rig.h"
#if __has_include("stereonav/hal/socketcan/socketcan_bus.h")
#include "stereonav/hal/socketcan/socketcan_bus.h"
#define STEREONAV_SIM_HAVE_SOCKETCAN 1
#endif

namespace stereonav::app {

namespace {

sim::SimRigConfig rig_config(const BoardConfig& board, const RunConfig& config) {
  sim::SimRigConfig rc;
  rc.robot.radius_m = board.robot_radius_m;
  rc.robot.height_m = board.robot_height_m;
  rc.robot.track_m = board.track_m;
  rc.robot.wheel_radius_m = board.wheel_radius_m;
  rc.robot.wheel_accel_turns_s2 = 1000.f;  // the SimOdrive's lag is the motor model
  rc.gear_ratio = board.gear_ratio;
  rc.direction_left = board.direction_left;
  rc.direction_right = board.direction_right;
  rc.odrive.node_id[0] = static_cast<std::uint8_t>(board.node_id_left);
  rc.odrive.node_id[1] = static_cast<std::uint8_t>(board.node_id_right);
  rc.odrive.velocity_time_constant_s = 0.05;
  // The simulated controllers answer the watchdog endpoints the board names (the driver arms them).
  rc.odrive.watchdog_timeout_endpoint = static_cast<std::uint16_t>(board.odrive_watchdog_timeout_endpoint);
  rc.odrive.enable_watchdog_endpoint = static_cast<std::uint16_t>(board.odrive_enable_watchdog_endpoint);
  rc.control_period_ns = static_cast<std::int64_t>(std::llround(1e9 / config.rate_hz));
  sim::SimCameraConfig& cc = rc.camera;
  const CameraGeometry g = camera_defaults(config);
  const int w = g.width, h = g.height;
  const float f = static_cast<float>(0.5 * w / std::tan(0.5 * g.hfov_deg * M_PI / 180.0));
  cc.camera = sim::PinholeCamera{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), f, f,
                                 0.5f * static_cast<float>(w - 1), 0.5f * static_cast<float>(h - 1), 0.12f};
  cc.extrinsics.height_m = board.camera_height_m;
  cc.extrinsics.pitch_rad = deg_to_rad(board.camera_pitch_deg);
  cc.extrinsics.roll_rad = deg_to_rad(board.camera_roll_deg);
  cc.extrinsics.yaw_rad = deg_to_rad(board.camera_yaw_deg);
  cc.extrinsics.x_m = board.camera_x_m;
  cc.extrinsics.y_m = board.camera_y_m;
  cc.pair_mode = config.camera_mode == "pair";
  if (config.camera_sensor == "ideal") cc.sensor = sim::SensorModel{};
  cc.sensor.seed = static_cast<std::uint32_t>(config.camera_seed);
  cc.fps = config.camera_fps;
  // A SocketCAN interface (HIL): the controllers are another process on it.
  if (!board.can_interface.empty() && board.can_interface != "sim") rc.real_bus = board.can_interface;
  rc.pace_real_time = !config.live_endpoint.empty() && config.live_paced;
  return rc;
}

}  // namespace

// The rig as the loop's SimHooks and PoseSource (the simulator's localisation is its truth), and
// the drive side: the real OdriveDrive on the rig's in-process bus, or on SocketCAN (HIL).
class SimBoard final : public SimHooks, public PoseSource {
 public:
  SimBoard(const BoardConfig& board, const RunConfig& config, const sim::Scenario& scenario,
           const BusInterposer& interpose)
      : rig_(rig_config(board, config), scenario, steady_, sleeper_) {
    truth_.view.x_m = board.camera_x_m;
    truth_.view.y_m = board.camera_y_m;
    truth_.view.yaw_rad = static_cast<float>(deg_to_rad(board.camera_yaw_deg));
    truth_.view.half_fov_rad = static_cast<float>(0.5 * camera_defaults(config).hfov_deg * M_PI / 180.0);
    truth_.robot_height_m = board.robot_height_m;
    if (rig_.real_bus()) {
      if (board.can_protocol != "odrive") {
        throw ConfigFileError("board " + board.name + ": the sim board drives ODrive controllers (can.protocol odrive), not " +
                          board.can_protocol);
      }
#ifdef STEREONAV_SIM_HAVE_SOCKETCAN
      socketcan_ = std::make_unique<hal::SocketCanBus>(steady_);
      if (!socketcan_->open(board.can_interface.c_str())) {
        throw ConfigFileError("board " + board.name + ": CAN: " + socketcan_->error());
      }
      bus_ = socketcan_.get();
#else
      throw ConfigFileError("board " + board.name + ": can.interface " + board.can_interface +
                        ": this build has no SocketCAN backend (hal/socketcan)");
#endif
    } else {
      bus_ = &rig_.app_bus();
    }
    check_drive_safety(board, config);
    if (interpose) bus_ = interpose(*bus_, rig_.clock());
    tap_ = std::make_unique<CanTap>(*bus_);
    drive_ = std::make_unique<hal::OdriveDrive>(*tap_, odrive_drive_config(board, config));
    log_drive_safety(board, config, /*real_board=*/false);
    rig_.follow(*drive_);
  }

  // --- SimHooks ---
  void advance_to(std::int64_t now_ns) override { rig_.advance_to(now_ns); }
  bool take_goal(float* x, float* y) override { return rig_.take_goal(x, y); }
  bool take_rearm() override { return rig_.take_rearm(); }
  std::size_t shown_obstacles(ShownObstacle* out, std::size_t max) override {
    const sim::SimCamera& cam = rig_.camera();
    const std::size_t n = std::min(max, cam.shown_count());
    for (std::size_t k = 0; k < n; ++k) {
      const sim::ShownBox& b = cam.shown()[k];
      out[k] = ShownObstacle{b.box_id, b.moving, b.min_x_m, b.min_y_m, b.max_x_m, b.max_y_m};
    }
    return n;
  }
  std::uint32_t collisions() const override { return rig_.collisions(); }
  float min_clearance_m() const override { return rig_.min_clearance_m(); }
  Pose2 true_pose() const override { return rig_.pose(); }
  double time_limit_s() const override { return rig_.scenario().time_limit_s; }
  std::vector<float> truth_boxes_xyxy() const override { return rig_.truth_boxes_xyxy(); }
  std::vector<float> push_points_xy() const override { return rig_.push_points_xy(); }
  void track_map(const map::GridGeometry& lattice, float usable_range_m) override {
    truth_.view.min_range_m = 0.1f;
    truth_.view.max_range_m = usable_range_m;
    rig_.camera().set_visibility_range(usable_range_m);
    map_truth_ = std::make_unique<sim::MapTruth>(truth_, lattice);
  }
  void frame_perceived() override {
    if (map_truth_) map_truth_->observe(rig_.world(), rig_.pose());
  }
  bool score_map(const map::StateGrid& map, MapQualityReport* out) const override {
    if (!map_truth_) return false;
    const sim::MapQuality q = map_truth_->score(rig_.world(), map);
    *out = MapQualityReport{q.occupied_cells, q.false_occupied_cells, q.seen_cells, q.missed_cells, q.precision, q.recall};
    return true;
  }

  // --- PoseSource ---
  Pose2 pose() const override { return rig_.pose(); }
  Twist2 twist() const override { return rig_.twist(); }

  sim::SimRig& rig() { return rig_; }
  hal::OdriveDrive& drive() { return *drive_; }
  CanTap& bus() { return *tap_; }

 private:
  hal::SteadyClock steady_;
  hal::SleepWaiter sleeper_;  // the rig's pacing to steady_ (CLOCK_MONOTONIC) on a real bus
  sim::SimRig rig_;
  sim::MapTruthConfig truth_;
  std::unique_ptr<sim::MapTruth> map_truth_;  // from track_map() on
#ifdef STEREONAV_SIM_HAVE_SOCKETCAN
  std::unique_ptr<hal::SocketCanBus> socketcan_;
#endif
  hal::CanBus* bus_ = nullptr;
  std::unique_ptr<CanTap> tap_;  // the drive's view of bus_
  std::unique_ptr<hal::OdriveDrive> drive_;
};

std::shared_ptr<SimBoard> compose_sim_board(const BoardConfig& board, const RunConfig& config,
                                            const sim::Scenario& scenario, RunPorts* ports,
                                            const BusInterposer& interpose) {
  auto b = std::make_shared<SimBoard>(board, config, scenario, interpose);
  sim::SimRig& rig = b->rig();
  ports->clock = &rig.clock();
  ports->simulated_time = true;
  ports->waiter = &rig.waiter();
  ports->camera = &rig.camera();
  ports->drive = &b->drive();
  ports->bus = &b->bus();
  ports->can_tap = &b->bus();
  ports->estop = &rig.estop();
  ports->pose = b.get();
  ports->sim = b.get();
  fill_sim_setup(board, config, scenario, ports);
  return b;
}

sim::PinholeCamera sim_camera_model(const BoardConfig& board, const RunConfig& config) {
  return rig_config(board, config).camera.camera;
}

void fill_sim_setup(const BoardConfig& board, const RunConfig& config, const sim::Scenario& scenario, RunPorts* ports) {
  ports->start_x_m = scenario.start_x_m;
  ports->start_y_m = scenario.start_y_m;
  ports->start_yaw_rad = scenario.start_yaw_rad;
  ports->has_goal = scenario.has_goal;
  ports->goal_x_m = scenario.goal_x_m;
  ports->goal_y_m = scenario.goal_y_m;
  // The map: the scenario's extent, else the bounding box of its boxes and the start / goal.
  if (scenario.map_set()) {
    ports->map_min_x_m = scenario.map_min_x_m;
    ports->map_min_y_m = scenario.map_min_y_m;
    ports->map_max_x_m = scenario.map_max_x_m;
    ports->map_max_y_m = scenario.map_max_y_m;
  } else {
    float x0 = std::min(scenario.start_x_m, scenario.goal_x_m), x1 = std::max(scenario.start_x_m, scenario.goal_x_m);
    float y0 = std::min(scenario.start_y_m, scenario.goal_y_m), y1 = std::max(scenario.start_y_m, scenario.goal_y_m);
    for (const sim::WorldBox& wb : scenario.boxes) {
      x0 = std::min(x0, wb.box.min_m.x());
      y0 = std::min(y0, wb.box.min_m.y());
      x1 = std::max(x1, wb.box.max_m.x());
      y1 = std::max(y1, wb.box.max_m.y());
    }
    ports->map_min_x_m = x0 - 0.2f;
    ports->map_min_y_m = y0 - 0.2f;
    ports->map_max_x_m = x1 + 0.2f;
    ports->map_max_y_m = y1 + 0.2f;
  }
  const sim::PinholeCamera cam = sim_camera_model(board, config);
  ports->reproject.f_px = cam.fx;
  ports->reproject.cx_px = cam.cx;
  ports->reproject.cy_px = cam.cy;
  ports->reproject.baseline_m = cam.baseline_m;
  ports->reproject.min_disparity_px = 0.f;
  ports->reproject.min_depth_m = 0.1f;
  ports->reproject.max_depth_m = 20.f;
  // Pair mode: the ideal calibration of the simulated rig (no distortion, parallel cameras, the
  // right one `baseline` along +x of the left: x_right = x_left - B).
  ports->has_calibration = true;
  stereo::StereoCalibration& cal = ports->calibration;
  cal.image_width = static_cast<int>(cam.width);
  cal.image_height = static_cast<int>(cam.height);
  cal.K1 = {cam.fx, 0.0, cam.cx, 0.0, cam.fy, cam.cy, 0.0, 0.0, 1.0};
  cal.K2 = cal.K1;
  cal.D1.assign(5, 0.0);
  cal.D2.assign(5, 0.0);
  cal.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  cal.T = {-static_cast<double>(cam.baseline_m), 0.0, 0.0};
  // Pair mode's stereo front end: the semi-global matcher, the best we have (fixed-bm left false
  // obstacles and touched boxes in the scenarios, docs/mapping.md; both allocate nothing after
  // init), with settings measured on the scenarios with the former 320x240 camera: at
  // f = 160 px, B = 0.12 m one pixel of disparity error is ~1.3 m at 5 m (0.4 m at the 640x480
  // module's 512 px), so farther points only add false obstacles; the left-right check made the
  // runs worse there.
  ports->stereo.matcher.kind = stereo::MatcherKind::kSgm;
  ports->stereo.matcher.uniqueness_ratio = 25;
  ports->stereo.matcher.disp12_max_diff = -1;
  ports->stereo.max_depth_m = 5.f;
  // The search reaches the disparity of a surface 0.3 m away (f B / 0.3 m, whole 16s): nearer than
  // the search, a matcher finds a wrong, farther match. At least the 64 of the 320x240 camera, at
  // most 256 (cost grows with it): 64 at 320x240 (90 deg), 208 at 640x480 (64 deg).
  constexpr double kNearestMatched_m = 0.3;
  const double d_max = static_cast<double>(cam.fx * cam.baseline_m) / kNearestMatched_m;
  ports->stereo.matcher.num_disparities = std::clamp(static_cast<int>(std::ceil(d_max / 16.0)) * 16, 64, 256);
  // The speckle filter's blob limit grows with the image (100 px at 320 x 240): the same wrong
  // match covers 4x the pixels at 640 x 480.
  ports->stereo.matcher.speckle_window =
      std::max(100, static_cast<int>(100.0 * static_cast<double>(cam.width) * cam.height / (320.0 * 240.0)));
  ports->board_name = board.name;
  ports->scenario_name = scenario.name;
}

}  // namespace stereonav::app
