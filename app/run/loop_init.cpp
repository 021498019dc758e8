// RunLoop's init: the stage configs of setup.h into the loop's parts (perception, map, navigator,
// kinematics, gate, odometry, goal inputs, state directory), every buffer sized here; and, at
// begin(), the e-stop latch persisted across restarts.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "run/loop_impl.h"
#include "run/setup.h"
#include "stereonav/io/ros_map.h"

namespace stereonav::app {

namespace fs = std::filesystem;

void RunLoop::Impl::init() {
  period_s = 1.0 / cfg.rate_hz;
  period_ns = app::period_ns(cfg);

  // Camera: open it, then perception sizes its buffers from what it will deliver.
  open_camera();
  camera_error.reserve(512);
  perception.init(ports.camera->info(), ports, board, cfg);

  // The map: a recorded one (its geometry), the config's extent, or the board's / scenario's.
  map::StateGrid prior;
  if (!cfg.map_load.empty()) io::load_ros_map(cfg.map_load, &prior);
  const MapExtent extent{ports.map_min_x_m, ports.map_min_y_m, ports.map_max_x_m, ports.map_max_y_m};
  const map::StateGrid* has_prior = cfg.map_load.empty() ? nullptr : &prior;
  perception.init_map(occupancy_config(cfg, extent, has_prior), has_prior, &prior_cells);
  const map::GridGeometry& geo = perception.grid().geometry();
  if (ports.sim != nullptr) ports.sim->track_map(geo, perception.usable_range_m());

  // Navigation and control: kinematics, the safety gate, odometry.
  const MotionLimits lim = motion_limits(board, cfg);
  nav = std::make_unique<plan::Navigator>(geo.width, geo.height, navigator_config(board, cfg, lim, period_s, geo.cell_count()));
  const control::DiffDriveConfig kin_cfg = kinematics_config(board);
  kin = std::make_unique<control::DiffDriveKinematics>(kin_cfg);
  gate_cfg = gate_config(cfg, lim, period_s);
  gate = std::make_unique<control::SetpointGate>(gate_cfg);
  max_frame_age_ns = static_cast<std::int64_t>(gate_cfg.max_frame_age_ms * 1e6);
  perception.set_future_tolerance_ns(static_cast<std::int64_t>(gate_cfg.future_stamp_tolerance_ms * 1e6));
  odom = std::make_unique<control::WheelOdometry>(kin_cfg);

  // Trajectory: one pose per cycle for the run's length (real boards: an hour at most, then counted).
  const double limit = cfg.time_limit_s > 0.0 ? cfg.time_limit_s : (ports.sim ? ports.sim->time_limit_s() : 3600.0);
  trajectory.reserve(static_cast<std::size_t>(limit * cfg.rate_hz) + 16);
  trajectory_t_s.reserve(trajectory.capacity());

  goal_inputs.open(cfg.goal_socket, cfg.goal_file);
  if (!out_dir.empty()) fs::create_directories(out_dir);
  init_recording();  // after the out dir: the recording may go into it
  latch.open(cfg.state_dir);
  metrics.init(cfg.metrics_file);
  periods.init();
  stages.init();
  perception.set_stage_stats(&stages);
  reaction.init();
  // The perception worker before the realtime settings: it stays SCHED_OTHER, on any CPU, so the
  // control thread preempts it.
  if (wants_worker()) {
    perception.start_worker();
  } else if (cfg.perception_thread == "replay-worker") {
    perception.start_worker(/*emulated=*/true);
  }

  // Last: the control thread real-time, with everything above allocated (and so locked).
  realtime = apply_realtime(cfg.realtime, ports.realtime_os != nullptr ? *ports.realtime_os : system_realtime_os());
  for (std::size_t at = 0; at < realtime.warnings.size();) {
    const std::size_t nl = realtime.warnings.find('\n', at);
    log_line(Severity::kWarning, realtime.warnings.substr(at, nl - at).c_str());
    at = nl == std::string::npos ? realtime.warnings.size() : nl + 1;
  }
  if (cfg.realtime.any()) {
    std::snprintf(text, sizeof text, "realtime: memory %s, %s%d, CPU %s%d", realtime.memory_locked ? "locked" : "not locked",
                  realtime.priority > 0 ? "SCHED_FIFO priority " : "SCHED_OTHER ", realtime.priority,
                  realtime.cpu >= 0 ? "" : "any ", realtime.cpu);
    log_line(text);
  }
}

void RunLoop::Impl::open_camera() {
  const hal::SystemdNotifier systemd = hal::SystemdNotifier::from_environment();
  const std::int64_t t0 = ports.clock->now_ns();
  std::string error;
  for (int tries = 1;; ++tries) {
    if (ports.camera->open(&error)) {
      if (tries > 1) {
        std::snprintf(text, sizeof text, "camera there after %d tries (%.1f s)", tries,
                      static_cast<double>(ports.clock->now_ns() - t0) * 1e-9);
        log_line(text);
      }
      return;
    }
    const double waited_s = static_cast<double>(ports.clock->now_ns() - t0) * 1e-9;
    if (waited_s >= cfg.wait_camera_s) {
      char why[64];
      std::snprintf(why, sizeof why, " (waited %.1f s, %d tries)", waited_s, tries);
      throw DeviceError("camera: " + error + why);
    }
    const std::string line = "WAIT_CAMERA: camera not there yet: " + error + "; retrying every 1 s for up to " +
                             std::to_string(static_cast<int>(std::ceil(cfg.wait_camera_s))) + " s (control.wait_camera_s)";
    log_line(line.c_str());
    // Start-up takes longer than TimeoutStartSec allows while we wait: tell systemd so.
    systemd.notify("STATUS=" + line + "\nEXTEND_TIMEOUT_USEC=3000000");
    waiter->wait_until_ns(ports.clock->now_ns() + 1000000000LL);
  }
}

// At start: a persisted latch, or the marker of a run that never ended cleanly, starts latched
// (the operator re-arms: `rearm` on the goal socket / file). Then this run's marker is written.
void RunLoop::Impl::init_persistence() {
  if (!latch.persisted()) {
    log_line("e-stop latch: not persisted (no run.state_dir / $STATE_DIRECTORY): a restart forgets it");
    return;
  }
  bool unclean = false;
  if (latch.start_latched(&unclean)) {
    gate->latch_estop();
    std::snprintf(text, sizeof text, "e-stop latch: STARTING LATCHED: %s (%s): send `rearm` (goal socket / file) to drive",
                  unclean ? "the previous run did not end cleanly" : "the e-stop was latched when the previous run ended",
                  unclean ? latch.running_path().c_str() : latch.latch_path().c_str());
    log_line(text);
    if (!goal_inputs.any() && ports.sim == nullptr) {
      log_line("warning: e-stop latch: no goal.socket or goal.file configured: `rearm` cannot arrive; configure one");
    }
    persist_latch(true);
  } else {
    std::snprintf(text, sizeof text, "e-stop latch: persisted in %s; the previous run ended cleanly, not latched",
                  cfg.state_dir.c_str());
    log_line(text);
  }
  latch.mark_running();
}

// The latch on disk follows the gate's (set on a press, cleared by a re-arm). No allocation.
void RunLoop::Impl::persist_latch(bool latched) {
  if (!latch.persist(latched) && !latch_write_warned) {
    latch_write_warned = true;
    std::snprintf(text, sizeof text, "warning: e-stop latch: cannot update %s: %s", latch.latch_path().c_str(), std::strerror(errno));
    log_line(text);
  }
}

}  // namespace stereonav::app
