// The simulator board's composition root and its physics stepping.
#include "run/compose_sim.h"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "stereonav/hal/fake/fake_can_bus.h"
#include "stereonav/hal/fake/fake_gpio.h"
#include "run/drive_config.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/sim/sim_camera.h"
#include "stereonav/sim/sim_odrive.h"
#include "stereonav/sim/sim_robot.h"
#include "stereonav/sim/sim_world.h"
#if __has_include("stereonav/hal/socketcan/socketcan_bus.h")
#include "stereonav/hal/socketcan/socketcan_bus.h"
#define STEREONAV_SIM_HAVE_SOCKETCAN 1
#endif

namespace stereonav::app {

namespace {
constexpr std::int64_t kPhysicsStepNs = 10000000;  // 100 Hz: the controllers' encoder rate
constexpr double kRearmDelayS = 0.5;               // the scripted operator re-arms this long after release

double realtime_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// The SimCamera as the loop sees it. On a real bus (HIL) it logs, once per scripted dropout, the
// last frame it delivered before the dropout, with the CLOCK_REALTIME of that grab, so a candump
// log (gettimeofday stamps) can be judged against it. Prints from the loop into the line buffer
// stdout got at init: no allocation.
class LoggingCamera final : public hal::StereoCamera {
 public:
  LoggingCamera(sim::SimCamera& cam, const hal::Clock& clock, std::vector<std::pair<double, double>> dropouts, bool log)
      : cam_(cam), clock_(clock), dropouts_(std::move(dropouts)), logged_(dropouts_.size(), 0), log_(log) {}
  bool open(std::string* error) override { return cam_.open(error); }
  const hal::CameraInfo& info() const override { return cam_.info(); }
  bool start(std::string* error) override { return cam_.start(error); }
  void stop() override { cam_.stop(); }
  hal::CameraCounters counters() const override { return cam_.counters(); }
  hal::FrameStatus grab(hal::StereoFrame& frame, std::int64_t timeout_ns) override {
    const hal::FrameStatus s = cam_.grab(frame, timeout_ns);
    if (!log_) return s;
    if (s == hal::FrameStatus::kOk) {
      last_t_s_ = static_cast<double>(frame.timestamp_ns) * 1e-9;
      last_rt_s_ = realtime_s();
      last_seq_ = frame.sequence;
      have_ = true;
      return s;
    }
    const double t = static_cast<double>(clock_.now_ns()) * 1e-9;
    for (std::size_t k = 0; k < dropouts_.size(); ++k) {
      if (logged_[k] == 0 && t >= dropouts_[k].first && t < dropouts_[k].second && have_) {
        logged_[k] = 1;
        std::printf("sim camera: dropout at t=%.3fs; last frame seq %llu at t=%.3fs realtime=%.6f\n", t,
                    static_cast<unsigned long long>(last_seq_), last_t_s_, last_rt_s_);
      }
    }
    return s;
  }

 private:
  sim::SimCamera& cam_;
  const hal::Clock& clock_;
  std::vector<std::pair<double, double>> dropouts_;
  std::vector<std::uint8_t> logged_;
  bool log_;
  bool have_ = false;
  double last_t_s_ = 0.0, last_rt_s_ = 0.0;
  std::uint64_t last_seq_ = 0;
};

}  // namespace

class SimBoard final : public SimHooks, public PoseSource {
 public:
  SimBoard(const BoardConfig& board, const RunConfig& config, const sim::Scenario& scenario)
      : board_(board),
        scenario_(scenario),
        world_(scenario),
        robot_(geometry(board), {scenario.start_x_m, scenario.start_y_m, scenario.start_yaw_rad}),
        app_bus_(net_.endpoint()),
        odrive_bus_(net_.endpoint()) {
    real_bus_ = !board.can_interface.empty() && board.can_interface != "sim";
    if (real_bus_) {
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
      // The controllers are another process on that bus (e.g. stereonav-sim-odrive): none here.
    } else {
      bus_ = &app_bus_;
      odrive_ = std::make_unique<sim::SimOdrive>(odrive_bus_, odrive_config(board), 0);
    }
    check_drive_safety(board, config);
    drive_ = std::make_unique<hal::OdriveDrive>(*bus_, odrive_drive_config(board, config));
    log_drive_safety(board, config, /*real_board=*/false);
    control_period_ns_ = static_cast<std::int64_t>(std::llround(1e9 / config.rate_hz));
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
    logging_camera_ = std::make_unique<LoggingCamera>(*camera_, clock_, cc.dropouts_s, real_bus_);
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
    // The simulated controllers answer the watchdog endpoints the board names (the driver arms them).
    c.watchdog_timeout_endpoint = static_cast<std::uint16_t>(b.odrive_watchdog_timeout_endpoint);
    c.enable_watchdog_endpoint = static_cast<std::uint16_t>(b.odrive_enable_watchdog_endpoint);
    return c;
  }

  // --- SimHooks ---
  void advance_to(std::int64_t now_ns) override {
    if (real_bus_) pace(now_ns);
    while (sim_ns_ < now_ns) {
      const std::int64_t step = std::min(kPhysicsStepNs, now_ns - sim_ns_);
      sim_ns_ += step;
      const double t = static_cast<double>(sim_ns_) * 1e-9;
      apply_events(t);
      world_.update(t);
      double axis_vel[2] = {0.0, 0.0};  // turns/s, motor side
      if (odrive_) {
        odrive_->step(sim_ns_);
        axis_vel[0] = odrive_->axis(0).vel;
        axis_vel[1] = odrive_->axis(1).vel;
      } else {
        // Real bus: the wheels turn as the controllers' encoder estimates heard on the bus say
        // (as decoded by the driver's last poll); silent controllers (older than two control
        // periods, e.g. killed) leave the wheels standing.
        const hal::WheelFeedback fb = drive_->feedback();
        if (fb.valid && now_ns - fb.stamp_ns <= 2 * control_period_ns_) {
          axis_vel[0] = fb.vel_turns_s[0];
          axis_vel[1] = fb.vel_turns_s[1];
        }
      }
      // Axis turns/s (motor side) -> wheel turns/s.
      const double wl = axis_vel[0] / board_.gear_ratio * board_.direction_left;
      const double wr = axis_vel[1] / board_.gear_ratio * board_.direction_right;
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

  ~SimBoard() override {
    if (real_bus_ && paced_) {
      std::printf("sim board: paced to CLOCK_MONOTONIC on %s: %llu cycles late, worst %.1f ms behind\n",
                  board_.can_interface.c_str(), static_cast<unsigned long long>(late_cycles_),
                  static_cast<double>(worst_lag_ns_) * 1e-6);
    }
  }

  hal::FakeClock& clock() { return clock_; }
  hal::Waiter& waiter() { return waiter_; }
  hal::StereoCamera& camera() { return *logging_camera_; }
  hal::OdriveDrive& drive() { return *drive_; }
  hal::CanBus& bus() { return *bus_; }
  hal::FakeDigitalInput& estop() { return estop_; }
  const sim::PinholeCamera& camera_model() const { return camera_model_; }

 private:
  // Real bus: the simulated clock (the loop's, starting at 0) follows CLOCK_MONOTONIC, so the
  // controllers on the bus, which run on real time, see setpoints at the real control rate. The
  // loop advances the simulated clock by one period per cycle; here the cycle waits for its
  // deadline. A late cycle is not waited for (the loop then catches up, as on a real board).
  void pace(std::int64_t now_ns) {
    if (!paced_) {
      paced_ = true;
      origin_mono_ns_ = steady_.now_ns() - now_ns;
      origin_rt_s_ = realtime_s() - static_cast<double>(now_ns) * 1e-9;
      std::printf("sim board: SocketCAN %s, no simulated controllers; simulated time paced to real time, "
                  "t=0 at realtime=%.6f\n",
                  board_.can_interface.c_str(), origin_rt_s_);
      std::fflush(stdout);
    }
    const std::int64_t deadline = origin_mono_ns_ + now_ns;
    const std::int64_t lag = steady_.now_ns() - deadline;
    if (lag > 0) {
      if (lag > 1000000) ++late_cycles_;
      worst_lag_ns_ = std::max(worst_lag_ns_, lag);
      return;
    }
    sleeper_.wait_until_ns(deadline);
  }
  // Real bus: scripted events with their CLOCK_REALTIME, for the candump checks.
  void log_event(const char* what, double t) {
    if (!real_bus_) return;
    std::printf("sim event: %s at t=%.3fs realtime=%.6f\n", what, t, realtime_s());
  }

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
          case sim::EventKind::kEstop:
            estop_.set(true);
            log_event("e-stop asserted", t);
            break;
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
        log_event("e-stop released", t);
      }
      if (e.kind == sim::EventKind::kEstop && fired_[k] == 2 && t >= e.until_s + kRearmDelayS) {
        fired_[k] = 3;
        rearm_pending_ = true;
        log_event("e-stop re-armed by the scripted operator", t);
      }
    }
  }

  BoardConfig board_;
  sim::Scenario scenario_;
  hal::FakeClock clock_;
  hal::FakeClockWaiter waiter_{clock_};
  sim::World world_;
  sim::SimRobot robot_;
  hal::FakeCanNetwork net_;
  hal::FakeCanEndpoint& app_bus_;
  hal::FakeCanEndpoint& odrive_bus_;
  hal::SteadyClock steady_;
  hal::SleepWaiter sleeper_;  // pacing to steady_ (CLOCK_MONOTONIC)
  bool real_bus_ = false;  // board can.interface names a SocketCAN interface (HIL)
#ifdef STEREONAV_SIM_HAVE_SOCKETCAN
  std::unique_ptr<hal::SocketCanBus> socketcan_;
#endif
  hal::CanBus* bus_ = nullptr;
  std::unique_ptr<sim::SimOdrive> odrive_;  // only on the in-process bus
  std::unique_ptr<hal::OdriveDrive> drive_;
  std::int64_t control_period_ns_ = 100000000;
  bool paced_ = false;
  std::int64_t origin_mono_ns_ = 0;
  double origin_rt_s_ = 0.0;
  std::uint64_t late_cycles_ = 0;
  std::int64_t worst_lag_ns_ = 0;
  hal::FakeDigitalInput estop_;
  std::unique_ptr<sim::SimCamera> camera_;
  std::unique_ptr<LoggingCamera> logging_camera_;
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
  ports->waiter = &b->waiter();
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
  // Pair mode's stereo front end: the allocation-free matcher (0 heap allocations after init) with
  // settings measured on the scenarios (docs/simulator.md): at f = 160 px, B = 0.12 m one pixel of
  // disparity error is ~1.3 m at 5 m, so farther points only add false obstacles; the left-right
  // check made the runs worse here.
  ports->stereo.matcher.kind = stereo::MatcherKind::kFixedBm;
  ports->stereo.matcher.uniqueness_ratio = 25;
  ports->stereo.matcher.disp12_max_diff = -1;
  ports->stereo.max_depth_m = 5.f;
  ports->board_name = board.name;
  ports->scenario_name = scenario.name;
  return b;
}

}  // namespace stereonav::app
