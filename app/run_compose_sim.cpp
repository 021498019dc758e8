// The simulator board's composition root and its physics stepping.
#include "run_compose_sim.h"

#include <algorithm>
#include <cmath>

#include "stereonav/hal/fake/fake_can_bus.h"
#include "stereonav/hal/fake/fake_gpio.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/sim/sim_camera.h"
#include "stereonav/sim/sim_odrive.h"
#include "stereonav/sim/sim_robot.h"
#include "stereonav/sim/sim_world.h"

namespace stereonav::app {

namespace {
constexpr std::int64_t kPhysicsStepNs = 10000000;  // 100 Hz: the controllers' encoder rate
constexpr double kRearmDelayS = 0.5;               // the scripted operator re-arms this long after release
}  // namespace

class SimBoard final : public SimHooks, public PoseSource {
 public:
  SimBoard(const BoardConfig& board, const RunConfig& config, const sim::Scenario& scenario)
      : board_(board),
        scenario_(scenario),
        world_(scenario),
        robot_(geometry(board), {scenario.start_x_m, scenario.start_y_m, scenario.start_yaw_rad}),
        app_bus_(net_.endpoint()),
        odrive_bus_(net_.endpoint()),
        odrive_(odrive_bus_, odrive_config(board), 0),
        drive_(app_bus_, drive_config(board)) {
    sim::SimCameraConfig cc;
    const int w = config.camera_width, h = config.camera_height;
    const float f = static_cast<float>(0.5 * w / std::tan(0.5 * config.camera_hfov_deg * M_PI / 180.0));
    cc.camera = sim::PinholeCamera{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), f, f,
                                   0.5f * static_cast<float>(w - 1), 0.5f * static_cast<float>(h - 1), 0.12f};
    cc.extrinsics.height_m = board.camera_height_m;
    cc.extrinsics.pitch_rad = deg_to_rad(board.camera_pitch_deg);
    cc.extrinsics.roll_rad = deg_to_rad(board.camera_roll_deg);
    cc.extrinsics.yaw_rad = deg_to_rad(board.camera_yaw_deg);
    cc.extrinsics.x_m = board.camera_x_m;
    cc.extrinsics.y_m = board.camera_y_m;
    cc.pair_mode = config.camera_mode == "pair";
    cc.fps = config.camera_fps;
    for (const sim::ScenarioEvent& e : scenario.events) {
      if (e.kind == sim::EventKind::kCameraDropout) cc.dropouts_s.emplace_back(e.at_s, e.until_s);
    }
    camera_model_ = cc.camera;
    camera_ = std::make_unique<sim::SimCamera>(cc, world_, robot_, clock_);
    events_ = scenario.events;
    std::stable_sort(events_.begin(), events_.end(),
                     [](const sim::ScenarioEvent& a, const sim::ScenarioEvent& b) { return a.at_s < b.at_s; });
    fired_.assign(events_.size(), 0);
    pushes_.reserve(2 * events_.size());
    min_clearance_ = world_.clearance_m(robot_.pose().x_m, robot_.pose().y_m, board.robot_radius_m, board.robot_height_m);
  }

  static sim::RobotGeometry geometry(const BoardConfig& b) {
    sim::RobotGeometry g;
    g.radius_m = b.robot_radius_m;
    g.height_m = b.robot_height_m;
    g.track_m = b.track_m;
    g.wheel_radius_m = b.wheel_radius_m;
    g.wheel_accel_turns_s2 = 1000.f;  // the SimOdrive's lag is the motor model
    return g;
  }
  static sim::SimOdriveConfig odrive_config(const BoardConfig& b) {
    sim::SimOdriveConfig c;
    c.node_id[0] = static_cast<std::uint8_t>(b.node_id_left);
    c.node_id[1] = static_cast<std::uint8_t>(b.node_id_right);
    c.velocity_time_constant_s = 0.05;
    return c;
  }
  static hal::OdriveConfig drive_config(const BoardConfig& b) {
    hal::OdriveConfig c;
    c.node_id[0] = static_cast<std::uint8_t>(b.node_id_left);
    c.node_id[1] = static_cast<std::uint8_t>(b.node_id_right);
    return c;
  }

  // --- SimHooks ---
  void advance_to(std::int64_t now_ns) override {
    while (sim_ns_ < now_ns) {
      const std::int64_t step = std::min(kPhysicsStepNs, now_ns - sim_ns_);
      sim_ns_ += step;
      const double t = static_cast<double>(sim_ns_) * 1e-9;
      apply_events(t);
      world_.update(t);
      odrive_.step(sim_ns_);
      // Axis turns/s (motor side) -> wheel turns/s.
      const double wl = odrive_.axis(0).vel / board_.gear_ratio * board_.direction_left;
      const double wr = odrive_.axis(1).vel / board_.gear_ratio * board_.direction_right;
      robot_.set_wheel_setpoints(wl, wr);
      robot_.step(static_cast<double>(step) * 1e-9);
      const float c = world_.clearance_m(robot_.pose().x_m, robot_.pose().y_m, board_.robot_radius_m,
                                         board_.robot_height_m);
      min_clearance_ = std::min(min_clearance_, c);
      const bool contact = c < 0.f;
      if (contact && !in_contact_) ++collisions_;
      in_contact_ = contact;
    }
    world_.update(static_cast<double>(now_ns) * 1e-9);
  }
  bool take_goal(float* x, float* y) override {
    if (!goal_pending_) return false;
    goal_pending_ = false;
    *x = goal_x_;
    *y = goal_y_;
    return true;
  }
  bool take_rearm() override {
    const bool r = rearm_pending_;
    rearm_pending_ = false;
    return r;
  }
  std::uint32_t collisions() const override { return collisions_; }
  float min_clearance_m() const override { return min_clearance_; }
  map::Pose2 true_pose() const override { return robot_.pose(); }
  double time_limit_s() const override { return scenario_.time_limit_s; }
  std::vector<float> truth_boxes_xyxy() const override {
    std::vector<float> out;
    for (std::size_t k = 0; k < world_.box_count(); ++k) {
      const sim::Box& b = world_.boxes()[k].box;
      if (b.min_m.z() >= scenario_.floor_z_m + board_.robot_height_m) continue;
      out.insert(out.end(), {b.min_m.x(), b.min_m.y(), b.max_m.x(), b.max_m.y()});
    }
    return out;
  }
  std::vector<float> push_points_xy() const override { return pushes_; }

  // --- PoseSource: the simulator's localisation is its truth ---
  map::Pose2 pose() const override { return robot_.pose(); }
  map::Twist2 twist() const override { return robot_.twist(); }

  hal::FakeClock& clock() { return clock_; }
  sim::SimCamera& camera() { return *camera_; }
  hal::OdriveDrive& drive() { return drive_; }
  hal::FakeCanEndpoint& bus() { return app_bus_; }
  hal::FakeDigitalInput& estop() { return estop_; }
  const sim::PinholeCamera& camera_model() const { return camera_model_; }

 private:
  void apply_events(double t) {
    for (std::size_t k = 0; k < events_.size(); ++k) {
      const sim::ScenarioEvent& e = events_[k];
      if (e.at_s > t) break;
      if (fired_[k] == 0) {
        fired_[k] = 1;
        switch (e.kind) {
          case sim::EventKind::kPush:
            if (pushes_.size() + 2 <= pushes_.capacity()) {
              pushes_.push_back(robot_.pose().x_m);
              pushes_.push_back(robot_.pose().y_m);
            }
            robot_.push(e.dx_m, e.dy_m, e.dyaw_rad);
            break;
          case sim::EventKind::kEstop: estop_.set(true); break;
          case sim::EventKind::kGoal:
            goal_pending_ = true;
            goal_x_ = e.x_m;
            goal_y_ = e.y_m;
            break;
          case sim::EventKind::kCameraDropout: break;  // the camera holds its windows
        }
      }
      if (e.kind == sim::EventKind::kEstop && fired_[k] == 1 && t >= e.until_s) {
        fired_[k] = 2;
        estop_.set(false);
      }
      if (e.kind == sim::EventKind::kEstop && fired_[k] == 2 && t >= e.until_s + kRearmDelayS) {
        fired_[k] = 3;
        rearm_pending_ = true;
      }
    }
  }

  BoardConfig board_;
  sim::Scenario scenario_;
  hal::FakeClock clock_;
  sim::World world_;
  sim::SimRobot robot_;
  hal::FakeCanNetwork net_;
  hal::FakeCanEndpoint& app_bus_;
  hal::FakeCanEndpoint& odrive_bus_;
  sim::SimOdrive odrive_;
  hal::OdriveDrive drive_;
  hal::FakeDigitalInput estop_;
  std::unique_ptr<sim::SimCamera> camera_;
  sim::PinholeCamera camera_model_;
  std::vector<sim::ScenarioEvent> events_;
  std::vector<std::uint8_t> fired_;  // 0 pending, 1 fired, 2 released (e-stop), 3 re-armed
  std::vector<float> pushes_;
  std::int64_t sim_ns_ = 0;
  float min_clearance_ = 0.f;
  bool in_contact_ = false;
  std::uint32_t collisions_ = 0;
  bool goal_pending_ = false, rearm_pending_ = false;
  float goal_x_ = 0.f, goal_y_ = 0.f;
};

std::shared_ptr<SimBoard> compose_sim_board(const BoardConfig& board, const RunConfig& config,
                                            const sim::Scenario& scenario, RunPorts* ports) {
  auto b = std::make_shared<SimBoard>(board, config, scenario);
  ports->clock = &b->clock();
  ports->simulated_time = true;
  ports->sim_clock = &b->clock();
  ports->camera = &b->camera();
  ports->drive = &b->drive();
  ports->bus = &b->bus();
  ports->estop = &b->estop();
  ports->pose = b.get();
  ports->sim = b.get();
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
  const sim::PinholeCamera& cam = b->camera_model();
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
  ports->board_name = board.name;
  ports->scenario_name = scenario.name;
  return b;
}

}  // namespace stereonav::app
