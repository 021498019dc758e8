// The `stereonav run` main loop: init (loop_init.cpp: every buffer sized), then one fixed-rate
// cycle after the other: controllers polled, camera grabbed and perceived (perception.h), goals
// taken (goal_inputs.h), navigator stepped, the safety gate applied, setpoints sent; the state
// machine and its transitions. The report (progress, counters, outputs) is report.cpp;
// docs/app.md describes it all for users.
#include "run/loop.h"

#include <time.h>

#include <cmath>
#include <cstdio>

#include "run/can_tap.h"
#include "run/loop_impl.h"
#include "run/robot_motion.h"
#include "run/version.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app {

namespace {

control::DriveStatus drive_status(hal::DriveState s) {
  switch (s) {
    case hal::DriveState::kReady: return control::DriveStatus::kReady;
    case hal::DriveState::kLost: return control::DriveStatus::kLost;
    case hal::DriveState::kFault: return control::DriveStatus::kFault;
    default: return control::DriveStatus::kNotReady;
  }
}

// CLOCK_REALTIME in seconds: the clock of candump's stamps (the HIL checks).
double realtime_s() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

Pose2 RunLoop::Impl::pose() const {
  if (ports.pose != nullptr) return ports.pose->pose();
  return odom_to_map(odom->pose().as_pose2(), {ports.start_x_m, ports.start_y_m, ports.start_yaw_rad});
}

Twist2 RunLoop::Impl::twist() const {
  if (ports.pose != nullptr) return ports.pose->twist();
  return {static_cast<float>(odom->pose().v_mps), static_cast<float>(odom->pose().omega_radps)};
}

void RunLoop::Impl::set_goal(float x, float y, std::int64_t now_ns, const char* source) {
  has_goal = true;
  goal_x = x;
  goal_y = y;
  nav->set_goal({x, y});
  std::snprintf(text, sizeof text, "goal (%.2f, %.2f) from %s at t=%.2fs", static_cast<double>(x),
                static_cast<double>(y), source, seconds(now_ns));
  log_line(text);
}

void RunLoop::Impl::on_rearm(const char* source) {
  note_input(2);
  if (!gate->rearm()) return;
  std::snprintf(text, sizeof text, "e-stop re-armed (%s)", source);
  log_line(text);
}

void RunLoop::Impl::on_cancel(const char* source) {
  note_input(3);
  has_goal = false;
  nav->clear_goal();
  std::snprintf(text, sizeof text, "goal cancelled (%s)", source);
  log_line(text);
}

void RunLoop::Impl::on_refused(const char* /*text*/, const char* /*source*/) { ++cc.goals_refused; }

void RunLoop::Impl::poll_goal_inputs(std::int64_t now_ns) {
  cycle_now_ns = now_ns;
  if (ports.sim != nullptr) {
    float x = 0.f, y = 0.f;
    if (ports.sim->take_goal(&x, &y)) on_goal(x, y, "scenario event");
    if (ports.sim->take_rearm()) on_rearm("scenario");
    ReplayEvent e;
    while (ports.sim->take_input(&e)) {
      if (e.kind == 1) on_goal(e.x_m, e.y_m, "replay");
      if (e.kind == 2) on_rearm("replay");
      if (e.kind == 3) on_cancel("replay");
    }
  }
  goal_inputs.poll(now_ns, *this);
}

void RunLoop::Impl::update_state(std::int64_t now_ns, const control::GateOutput& g) {
  const HoldCause c = hold_cause(g.reason, has_goal, nav_status);
  if (c == HoldCause::kDriveFault) {
    std::snprintf(text, sizeof text, "controllers fault: %s", ports.drive->fault_reason());
    enter(RunState::kFault, now_ns, text);
    cause = c;
    return;
  }
  const RunState want = c == HoldCause::kNone ? RunState::kRunning : RunState::kHold;
  if (want == state && c == cause) return;
  cause = c;
  describe_hold(c, now_ns);
  enter(want, now_ns, text);
}

// The transition's reason into `text`, with the numbers that explain it.
void RunLoop::Impl::describe_hold(HoldCause c, std::int64_t now_ns) {
  const double age_ms = perception.have_frame() ? static_cast<double>(now_ns - perception.frame_stamp_ns()) * 1e-6 : -1.0;
  switch (c) {
    case HoldCause::kNone: std::snprintf(text, sizeof text, "driving to the goal (%.2f, %.2f)", static_cast<double>(goal_x), static_cast<double>(goal_y)); break;
    case HoldCause::kStarting: std::snprintf(text, sizeof text, "starting: camera, map and controllers not yet all confirmed"); break;
    case HoldCause::kStale: std::snprintf(text, sizeof text, "stale input: newest camera frame %.0f ms old (limit %d ms)", age_ms, cfg.max_frame_age_ms); break;
    case HoldCause::kFutureStamp:
      if (-age_ms > gate_cfg.future_stamp_tolerance_ms) {
        std::snprintf(text, sizeof text, "invalid input: newest camera frame stamped %.0f ms in the future (tolerance %.0f ms)", -age_ms, gate_cfg.future_stamp_tolerance_ms);
      } else {  // the frame grabbed now was (not processed): the frames before it are not trusted
        std::snprintf(text, sizeof text, "invalid input: a camera frame stamped in the future (tolerance %.0f ms): this clock is behind the camera's, older frames not trusted", gate_cfg.future_stamp_tolerance_ms);
      }
      break;
    case HoldCause::kCollecting: std::snprintf(text, sizeof text, "waiting for %d fresh camera frames in a row", cfg.resume_frames); break;
    case HoldCause::kMap: std::snprintf(text, sizeof text, "map not ready"); break;
    case HoldCause::kDriveNotReady: std::snprintf(text, sizeof text, "controllers not ready (%s)", hal::to_string(ports.drive->state())); break;
    case HoldCause::kDriveLost: std::snprintf(text, sizeof text, "controllers lost: %s", ports.drive->fault_reason()); break;
    case HoldCause::kBusOff: std::snprintf(text, sizeof text, "CAN bus off or down"); break;
    case HoldCause::kRecovering: std::snprintf(text, sizeof text, "recovering: first setpoint after recovery is zero"); break;
    case HoldCause::kEstop: std::snprintf(text, sizeof text, "e-stop asserted"); break;
    case HoldCause::kEstopLatched: std::snprintf(text, sizeof text, "e-stop released, latched until re-armed"); break;
    case HoldCause::kInvalid: std::snprintf(text, sizeof text, "planner output not finite"); break;
    case HoldCause::kNoGoal: std::snprintf(text, sizeof text, "no goal"); break;
    case HoldCause::kGoalReached: std::snprintf(text, sizeof text, "goal reached"); break;
    case HoldCause::kClosestReachable: {
      const plan::Point2 e = nav->waypoints().size() > 0 ? nav->waypoints()[nav->waypoints().size() - 1] : plan::Point2{};
      std::snprintf(text, sizeof text, "goal unreachable: stopped at the closest reachable point (%.2f, %.2f), %.2f m from the goal",
                    static_cast<double>(e.x_m), static_cast<double>(e.y_m),
                    std::hypot(static_cast<double>(e.x_m - goal_x), static_cast<double>(e.y_m - goal_y)));
      break;
    }
    case HoldCause::kNoPath: std::snprintf(text, sizeof text, "no path: %s", plan::to_string(nav_status.plan_outcome)); break;
    case HoldCause::kDriveFault: break;
  }
}

void RunLoop::Impl::cycle(std::int64_t now_ns) {
  ++cycles;
  stages.commit_cycle();  // the previous cycle's stage times
  cycle_in = ReplayCycleRaw{};
  cycle_in.cycle = cycles;
  cycle_in.now_ns = now_ns;
  if (ports.can_tap != nullptr) ports.can_tap->set_time(now_ns);
  if (ports.sim != nullptr) ports.sim->advance_to(now_ns);
  // The period as it happened: wall-clock time between cycle starts, taken after the wait (a
  // paced simulator waits in advance_to).
  const std::int64_t wall_ns = wall.now_ns();
  if (last_cycle_wall_ns >= 0) periods.add(wall_ns - last_cycle_wall_ns);
  last_cycle_wall_ns = wall_ns;
  cycle_wall_start_ns = wall_ns;
  reaction.cycle_start(now_ns, cycle_compute_ns);
  hal::WheelDrive& drive = *ports.drive;
  drive.poll(now_ns);
  const hal::WheelFeedback fb = drive.feedback();
  if (fb.valid && fb.stamp_ns != odom_stamp_ns) {
    odom_stamp_ns = fb.stamp_ns;
    // A refused sample leaves the pose where it was (the next one is taken): counted.
    if (!odom->update(fb.pos_turns, fb.stamp_ns)) ++cc.odometry_rejected;
  }

  // Camera: whatever arrived since the last cycle (never waits).
  stages.begin(RunStage::kGrab);
  const hal::FrameStatus fs = ports.camera->grab(perception.frame(), 0);
  stages.end(RunStage::kGrab);
  cycle_in.frame_status = static_cast<std::uint8_t>(fs);
  if (fs == hal::FrameStatus::kOk) {
    cycle_in.frame_stamp_ns = perception.frame().timestamp_ns;
    cycle_in.frame_sequence = perception.frame().sequence;
  }
  bool perceived = false;
  const std::uint64_t future_before = perception.counters().future_stamps;
  if (fs == hal::FrameStatus::kOk) {
    if (ports.sim != nullptr) watch_obstacles(now_ns);
    if (perception.threaded()) {
      perception.frame_grabbed(now_ns, seconds(now_ns), pose());
    } else {
      perceived = perception.process_frame(now_ns, seconds(now_ns), pose());
    }
    if (perceived && ports.sim != nullptr) ports.sim->frame_perceived();
    if (perceived && reaction.pending() > 0) reaction.map_updated(perception.states());
  } else if (fs == hal::FrameStatus::kTimeout) {
    ++frame_timeouts;
  } else {
    ++frames_incomplete;
  }
  // The worker's finished frame (worker mode), integrated here on the control thread.
  if (perception.threaded()) {
    perceived = perception.take_result(now_ns, seconds(now_ns), ports.sim != nullptr && ports.sim->worker_result_due());
    cycle_in.worker_result = perception.result_taken() ? 1 : 0;
    if (perceived && ports.sim != nullptr) ports.sim->frame_perceived();
    if (perceived && reaction.pending() > 0) reaction.map_updated(perception.states());
  }
  if (perceived) stages.frame_perceived(perception.frame_stamp_ns());

  poll_goal_inputs(now_ns);

  bool estop = false;
  if (ports.estop != nullptr) {
    bool asserted = true;
    const bool read = ports.estop->read(&asserted);
    if (!read) asserted = true;  // unreadable: stop
    estop = asserted;
    cycle_in.has_estop = 1;
    cycle_in.estop_read = read ? 1 : 0;
    cycle_in.estop_asserted = asserted ? 1 : 0;
  }
  const hal::CanBusState bs = ports.bus != nullptr ? ports.bus->state() : hal::CanBusState::kActive;
  cycle_in.has_bus = ports.bus != nullptr ? 1 : 0;
  cycle_in.bus_state = static_cast<std::uint8_t>(bs);

  const Pose2 p = pose();
  if (have_prev_pose) driven_m += std::hypot(static_cast<double>(p.x_m - prev_pose.x_m), static_cast<double>(p.y_m - prev_pose.y_m));
  prev_pose = p;
  have_prev_pose = true;
  const Pose2 truth = ports.sim != nullptr ? ports.sim->true_pose() : p;
  if (trajectory.size() < trajectory.capacity() && trajectory_t_s.size() < trajectory_t_s.capacity()) {
    trajectory.push_back(truth);
    trajectory_t_s.push_back(static_cast<double>(now_ns) * 1e-9);
  } else {
    ++trajectory_dropped;
  }

  if (ports.pose != nullptr) {
    const Twist2 tw = twist();
    cycle_in.has_pose = 1;
    cycle_in.pose = p;
    cycle_in.v_mps = tw.v_mps;
    cycle_in.omega_radps = tw.omega_radps;
  }
  if (rec) record_cycle(now_ns, fs == hal::FrameStatus::kOk, perceived);
  if (!start_sequence(now_ns, drive)) return;

  control::GateInputs gi;
  gi.now_ns = now_ns;
  gi.have_frame = perception.have_frame();
  gi.frame_stamp_ns = perception.frame_stamp_ns();
  gi.frame_seq = perception.frame_seq();
  gi.future_frame_grabbed = perception.counters().future_stamps > future_before;
  // The map is usable when a frame was integrated within max_frame_age (not merely constructed).
  gi.map_ok = perception.map_fresh(now_ns, max_frame_age_ns);
  gi.drive = drive_status(drive.state());
  gi.bus_ok = bs != hal::CanBusState::kBusOff && bs != hal::CanBusState::kDown;
  gi.estop_asserted = estop;
  last_gi = gi;

  if (state == RunState::kRunning || state == RunState::kHold) {
    if (has_goal) {
      nav_status = nav->step(perception.states(), perception.take_map_dirty(), p, twist(), perception.grid().stale(), &stages);
      // No path (start refused): ask again every second; the map may have changed.
      if (!nav_status.has_path && now_ns >= next_goal_retry_ns) {
        next_goal_retry_ns = now_ns + 1000000000;
        nav->set_goal({goal_x, goal_y});
      }
    } else {
      nav_status = plan::NavigatorStatus{};
    }
    gi.request.v_mps = nav_status.command.v_mps;
    gi.request.omega_radps = nav_status.command.omega_radps;
    if (nav_status.goal_reached) gi.request = {};
    stages.begin(RunStage::kGate);
    const control::GateOutput g = gate->update(gi);
    stages.end(RunStage::kGate);
    last_gi = gi;
    last_reason = g.reason;
    if (gate->estop_latched() != latch.on_disk()) persist_latch(gate->estop_latched());
    update_state(now_ns, g);
    if (state == RunState::kFault) {
      drive.stop(now_ns);
      return;
    }
    drive_setpoint(now_ns, g, drive);
  } else if (state == RunState::kWaitControllers) {
    // Zero while the controllers come up: it feeds the watchdog the driver armed, which only
    // setpoints feed, so a slow start cannot let it expire before the first real setpoint.
    const double zero[2] = {0.0, 0.0};
    drive.command(zero, now_ns);
  } else if (state == RunState::kFault) {
    drive.stop(now_ns);
  }
}

// The gate's setpoint to the wheels. A twist the kinematics cannot convert is not driven: zero
// goes out instead (the robot holds, the controllers' watchdog stays fed), counted.
void RunLoop::Impl::drive_setpoint(std::int64_t now_ns, const control::GateOutput& g, hal::WheelDrive& drive) {
  double axis[2] = {0.0, 0.0};
  const SetpointOutcome o = axis_setpoint(*kin, g.cmd, axis);
  if (o == SetpointOutcome::kScaled) ++cc.setpoints_scaled;
  // The send's wall time is taken as the setpoint goes to the driver: its first axis's frame may
  // be on the bus before the call returns (the HIL check matches the bus log against it).
  const double sent_rt = reaction.pending() > 0 ? realtime_s() : 0.0;
  stages.begin(RunStage::kSend);
  drive.command(axis, now_ns);
  stages.end(RunStage::kSend);
  stages.setpoint_sent(now_ns, wall.now_ns() - cycle_wall_start_ns);
  ++setpoints;
  if (reaction.pending() > 0) meter_reaction(g.cmd, axis, sent_rt);
  if (rec) record_setpoint(now_ns, g.cmd, axis);
  if (o == SetpointOutcome::kRefused) {
    ++cc.setpoints_refused;
    last_cmd = {};
  } else {
    last_cmd = {static_cast<float>(g.cmd.v_mps), static_cast<float>(g.cmd.omega_radps)};
  }
}

// Obstacles the frame just grabbed shows coming into view (the simulator's truth); the capture's
// CLOCK_REALTIME is logged for the HIL check against the bus log.
void RunLoop::Impl::watch_obstacles(std::int64_t now_ns) {
  ShownObstacle shown[32];
  const std::size_t n = ports.sim->shown_obstacles(shown, 32);
  PathAhead path;
  const Pose2 p = pose();
  path.robot_x_m = p.x_m;
  path.robot_y_m = p.y_m;
  // In the way: within the robot's radius and a margin of the path it follows (none: nothing is).
  if (has_goal && nav_status.has_path && !nav->waypoints().done()) {
    path.points = nav->waypoints().window();
    path.count = nav->waypoints().size() - nav->waypoints().next_index();
    path.corridor_m = board.robot_radius_m + kInTheWayMarginM;
  }
  const hal::StereoFrame& f = perception.frame();
  const std::size_t started = reaction.frame(f.sequence, f.timestamp_ns, shown, n, path, perception.states());
  for (std::size_t j = started; j-- > 0;) {
    const ObstacleAppearance& a = reaction.newest(j);
    // CLOCK_REALTIME at this cycle's start (the grab), less the frame's age then.
    const double start_rt = realtime_s() - static_cast<double>(wall.now_ns() - cycle_wall_start_ns) * 1e-9;
    const double capture_rt = start_rt - static_cast<double>(now_ns - a.stamp_ns) * 1e-9;
    std::snprintf(text, sizeof text, "reaction: obstacle %u comes into view in the way in frame %llu, captured at t=%.3fs realtime=%.6f",
                  a.id, static_cast<unsigned long long>(a.frame_sequence), seconds(a.stamp_ns), capture_rt);
    log_line(text);
  }
}

// A setpoint that reacts (reaction.h): a stop, a slowdown, a steer (the band deformed) or a path
// regenerated because something blocks it.
bool RunLoop::Impl::reacts(const Twist2d& cmd) const {
  if (cmd.v_mps == 0.0 && cmd.omega_radps == 0.0) return true;
  if (nav_status.replanned == plan::ReplanReason::kBlockedAhead || nav_status.replanned == plan::ReplanReason::kLocalBlocked) return true;
  if (nav_status.local_stop == plan::TebStop::kNoFeasibleBand) return true;
  if (std::fabs(cmd.v_mps) < std::fabs(static_cast<double>(last_cmd.v_mps)) - kReactDv) return true;
  return std::fabs(cmd.omega_radps - static_cast<double>(last_cmd.omega_radps)) > kReactDomega;
}

// Called after the setpoint went to the driver (last_cmd is still the one before it).
void RunLoop::Impl::meter_reaction(const Twist2d& cmd, const double axis[2], double sent_rt) {
  const bool r = reacts(cmd);
  const std::int64_t compute = wall.now_ns() - cycle_wall_start_ns;
  double ms = 0.0;
  while (const ObstacleAppearance* a = reaction.setpoint(r, compute, &ms)) {
    std::snprintf(text, sizeof text,
                  "reaction: obstacle %u, %.1f ms from capture to setpoint v=%.3f w=%.3f (axis %.9g %.9g turns/s) sent at realtime=%.6f",
                  a->id, ms, cmd.v_mps, cmd.omega_radps, axis[0], axis[1], sent_rt);
    log_line(text);
  }
}

// The status LED follows the state (status_led_on); written on change only. A line that cannot be
// written is counted and retried, never a reason to stop.
void RunLoop::Impl::show_status(std::int64_t now_ns, bool ended) {
  if (ports.status_led == nullptr) return;
  const bool on = !ended && status_led_on(state, now_ns);
  if (led_written && on == led_level) return;
  if (ports.status_led->write(on)) {
    led_written = true;
    led_level = on;
  } else {
    ++cc.led_write_failures;
  }
}

// INIT -> WAIT_CAMERA -> WAIT_CONTROLLERS -> HOLD, or FAULT with the reason. False: nothing more
// this cycle.
bool RunLoop::Impl::start_sequence(std::int64_t now_ns, hal::WheelDrive& drive) {
  // A camera that does not start (not there yet, its stream refused) is retried every second for
  // control.wait_camera_s in WAIT_CAMERA, not a FAULT at the first try.
  const bool first = state == RunState::kInit;
  if ((first || state == RunState::kWaitCamera) && !camera_started && now_ns >= next_camera_start_ns) {
    camera_error.clear();
    camera_started = ports.camera->start(&camera_error);
    if (camera_started) {
      std::snprintf(text, sizeof text, "camera started (%s)", ports.camera->info().description.c_str());
    } else {
      std::snprintf(text, sizeof text, "camera did not start (%s): retrying every 1 s", camera_error.c_str());
      next_camera_start_ns = now_ns + 1000000000LL;
    }
    if (first) {
      enter(RunState::kWaitCamera, now_ns, text);
    } else {
      log_line(text);
    }
  }
  if (state == RunState::kWaitCamera) {
    if (perception.have_frame()) {
      drive.start(now_ns);
      enter(RunState::kWaitControllers, now_ns, "first camera frame processed; starting the controllers");
    } else if (static_cast<double>(now_ns - state_since_ns) * 1e-9 > cfg.wait_camera_s) {
      std::snprintf(text, sizeof text, "%s within %.1f s (%llu received, %llu not perceived)",
                    camera_started ? "no camera frame" : "camera did not start", cfg.wait_camera_s,
                    static_cast<unsigned long long>(perception.counters().frames),
                    static_cast<unsigned long long>(perception.counters().failed));
      // No frame at all: a camera that may come back, retried by systemd. Frames that our own
      // perception refused are our failure: FAULT, for an operator to look at.
      if (perception.counters().frames == 0) fault_exit = kExitUnavailable;
      enter(RunState::kFault, now_ns, text);
    }
  }
  if (state == RunState::kWaitControllers) {
    if (drive.state() == hal::DriveState::kReady) {
      enter(RunState::kHold, now_ns, "controllers in closed-loop velocity control");
      cause = HoldCause::kStarting;
    } else if (drive.state() == hal::DriveState::kFault ||
               static_cast<double>(now_ns - state_since_ns) * 1e-9 > cfg.wait_controllers_s) {
      std::snprintf(text, sizeof text, "controllers not ready within %.1f s (%s%s%s)", cfg.wait_controllers_s,
                    hal::to_string(drive.state()), drive.fault_reason()[0] ? ": " : "", drive.fault_reason());
      // A controller that reported a fault is an operator's to look at; one that never answered
      // (powered off, the bus not up yet) may come: systemd retries.
      if (drive.state() != hal::DriveState::kFault) fault_exit = kExitUnavailable;
      enter(RunState::kFault, now_ns, text);
    }
  }
  return true;
}

void RunLoop::Impl::finish(std::int64_t now_ns) {
  // Zero velocity whatever the drive's state (a drive that is not ready may still turn at its last
  // setpoint; the driver puts it on the bus while the bus is usable), then the controllers idle.
  const double zero[2] = {0.0, 0.0};
  const hal::DriveState before = ports.drive->state();
  ports.drive->command(zero, now_ns);
  ports.drive->stop(now_ns);
  std::snprintf(text, sizeof text, "shutdown: zero velocity, then idle, sent to the controllers (drive was %s)",
                hal::to_string(before));
  log_line(text);
  // One period later the controllers' answers are read. In simulated time the clock is moved
  // there first, so what arrives is stamped after the last cycle (replay tells them apart).
  if (ports.simulated_time) waiter->wait_until_ns(now_ns + period_ns);
  if (ports.can_tap != nullptr) ports.can_tap->set_time(now_ns + period_ns);
  if (ports.sim != nullptr) ports.sim->advance_to(now_ns + period_ns);
  ports.drive->poll(now_ns + period_ns);
}

RunLoop::RunLoop(const BoardConfig& board, const RunConfig& config, const RunPorts& ports, const std::string& out_dir)
    : impl_(std::make_unique<Impl>()) {
  impl_->board = board;
  impl_->cfg = config;
  impl_->ports = ports;
  if (ports.waiter != nullptr) impl_->waiter = ports.waiter;
  impl_->out_dir = out_dir;
  // journald reads whole lines: line-buffered even into a pipe; the buffer is allocated here.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  impl_->init();
}

RunLoop::~RunLoop() = default;  // GoalInputs closes and unlinks the goal socket

RunResult RunLoop::run() {
  begin();
  while (step()) {
  }
  return end();
}

void RunLoop::begin() {
  Impl& m = *impl_;
  install_stop_signals();

  hal::Clock& clock = *m.ports.clock;
  m.t0_ns = clock.now_ns();
  m.t0_wall_ns = m.wall.now_ns();
  m.state_since_ns = m.t0_ns;
  m.next_progress_ns = m.t0_ns;
  m.next_counters_ns = m.t0_ns + static_cast<std::int64_t>(m.cfg.counters_period_s * 1e9);
  float gx = 0.f, gy = 0.f;
  const char* goal_source = nullptr;
  if (m.cfg.has_goal) {
    gx = static_cast<float>(m.cfg.goal_x_m);
    gy = static_cast<float>(m.cfg.goal_y_m);
    goal_source = "the command line / config";
  } else if (m.ports.has_goal) {
    gx = m.ports.goal_x_m;
    gy = m.ports.goal_y_m;
    goal_source = "the scenario";
  }
  if (goal_source != nullptr) m.set_goal(gx, gy, m.t0_ns, goal_source);
  m.limit_s = m.cfg.time_limit_s > 0.0 ? m.cfg.time_limit_s : (m.ports.sim ? m.ports.sim->time_limit_s() : 0.0);
  const map::GridGeometry& geo = m.perception.grid().geometry();
  std::snprintf(m.text, sizeof m.text, "init done: stereonav %s (%s), board %s, %s, map %dx%d cells of %.2f m, control %.1f Hz%s",
                version(), git_describe(), m.board.name.c_str(), m.ports.camera->info().description.c_str(), geo.width, geo.height,
                static_cast<double>(geo.resolution_m), m.cfg.rate_hz,
                m.ports.simulated_time ? ", simulated time" : "");
  log_line(m.text);
  m.init_persistence();
  std::fflush(stdout);

  // Under systemd (Type=notify, WatchdogSec): READY once the loop runs, WATCHDOG=1 from the loop
  // itself, so a hung loop gets the service restarted. Disabled when $NOTIFY_SOCKET is not set.
  m.watchdog.start(hal::SystemdNotifier::from_environment(), m.wall.now_ns());
  // From here on log lines are written by the log's own thread (run/log_writer.h).
  run_log().set_journal(run_log().journal_from_environment());
  run_log().start();

  // From here on nothing may allocate: count (and abort, when configured).
  m.alloc_at_loop_start = hal::alloc_guard::process_allocations();
  if (m.cfg.abort_on_allocation) hal::alloc_guard::set_abort_on_allocation(true);
  m.now = m.t0_ns;
  m.k = 0;
}

bool RunLoop::step() {
  Impl& m = *impl_;
  if (*stop_signal_flag() != 0) {
    const int sig = static_cast<int>(*stop_signal_flag());
    std::snprintf(m.end_reason, sizeof m.end_reason, "stopped by signal %d (%s)", sig, signal_name(sig));
    log_line(m.end_reason);
    return false;
  }
  m.cycle(m.now);
  m.perception.dispatch();  // worker mode: the newest grabbed frame to an idle worker
  m.cycle_compute_ns = m.wall.now_ns() - m.cycle_wall_start_ns;
  m.show_status(m.now, false);
  m.watchdog.feed(m.wall.now_ns());
  if (m.state == RunState::kFault && (m.ports.sim != nullptr || !m.log.empty())) {
    std::snprintf(m.end_reason, sizeof m.end_reason, "%s", m.log.empty() ? "fault" : m.log.last_reason());
    m.exit_code = m.fault_exit;
    return false;
  }
  if (m.ports.sim != nullptr && m.ports.sim->ends_at_goal() && m.state == RunState::kHold &&
      (m.cause == HoldCause::kGoalReached || m.cause == HoldCause::kClosestReachable)) {
    m.reached = m.cause == HoldCause::kGoalReached;
    std::snprintf(m.end_reason, sizeof m.end_reason, "%s", m.log.last_reason());
    return false;
  }
  if (m.limit_s > 0.0 && m.seconds(m.now) >= m.limit_s) {
    std::snprintf(m.end_reason, sizeof m.end_reason, "time limit %.0f s reached in state %s (%s)", m.limit_s,
                  to_string(m.state), m.log.last_reason());
    log_line(m.end_reason);
    m.exit_code = 3;
    return false;
  }
  if (m.cfg.progress && m.now >= m.next_progress_ns) {
    m.next_progress_ns += static_cast<std::int64_t>(m.cfg.progress_period_s * 1e9);
    m.print_progress(m.now);
  }
  if (m.now >= m.next_counters_ns) {
    m.next_counters_ns += static_cast<std::int64_t>(m.cfg.counters_period_s * 1e9);
    m.print_counters(m.now, "periodic");
    m.write_metrics(m.now);
  }
  ++m.k;
  hal::Clock& clock = *m.ports.clock;
  const std::int64_t next = m.t0_ns + m.k * m.period_ns;
  // Late cycles are not waited for (the loop catches up) but counted.
  if (clock.now_ns() > next) {
    ++m.overruns;
  } else {
    m.waiter->wait_until_ns(next);
  }
  m.now = clock.now_ns();
  return true;
}

RunResult RunLoop::end() {
  Impl& m = *impl_;
  m.heap_after_init = hal::alloc_guard::process_allocations() - m.alloc_at_loop_start;
  m.loop_ended = true;
  hal::alloc_guard::set_abort_on_allocation(false);
  m.watchdog.stopping();
  m.perception.stop_worker();  // what it was working on is dropped; the map is the control thread's
  m.finish(m.now);
  m.end_recording();
  m.show_status(m.now, true);
  m.print_counters(m.now, "exit");
  m.write_metrics(m.now);
  run_log().stop();  // every line written before what follows on stdout
  if (run_log().dropped() > 0) {
    std::printf("warning: %llu log lines dropped (the log ring was full)\n", static_cast<unsigned long long>(run_log().dropped()));
  }
  if (m.heap_after_init > 0) {
    std::printf("warning: %llu heap allocations after init\n", static_cast<unsigned long long>(m.heap_after_init));
  }
  m.write_outputs(m.now);
  // A clean end (outputs written): the next start need not begin latched for this run's sake.
  m.latch.end_clean();
  RunResult res;
  res.exit_code = m.exit_code;
  res.reached = m.reached;
  res.reason = m.reached ? std::string("goal reached") : std::string(m.end_reason);
  return res;
}

void RunLoop::wait_perception_idle() { impl_->perception.wait_idle(); }

RunSnapshot RunLoop::snapshot() const {
  const Impl& m = *impl_;
  RunSnapshot r;
  r.state = m.state;
  r.gate_reason = m.last_reason;
  r.gate_inputs = m.last_gi;
  r.cmd = {static_cast<double>(m.last_cmd.v_mps), static_cast<double>(m.last_cmd.omega_radps)};
  r.estop_latched = m.gate->estop_latched();
  r.on_cpu_fallback = m.perception.on_cpu_fallback();
  r.perception = m.perception.counters();
  r.control = m.cc;
  r.cycles = m.cycles;
  r.setpoints = m.setpoints;
  return r;
}

std::vector<StateChange> RunLoop::state_log() const { return impl_->log.changes(); }

}  // namespace stereonav::app
