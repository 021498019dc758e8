// The run's report: the progress and counters lines while it runs, and at its end the outputs in
// --out (summary.json, the recorded map, run.png; docs/app.md lists them). Output time allocates;
// the lines do not (stack buffers).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "run/loop_impl.h"
#include "run/outputs.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/io/ros_map.h"

namespace stereonav::app {

namespace fs = std::filesystem;

void RunLoop::Impl::print_progress(std::int64_t now_ns) {
  const Pose2 p = pose();
  const double dist = has_goal ? std::hypot(static_cast<double>(goal_x - p.x_m), static_cast<double>(goal_y - p.y_m)) : -1.0;
  const double wall_s = static_cast<double>(wall.now_ns() - t0_wall_ns) * 1e-9;
  std::snprintf(text, sizeof text, "progress t=%.1fs state=%s dist_to_goal=%.2fm pose=(%.2f, %.2f) v=%.2fm/s fps=%.1f",
                seconds(now_ns), to_string(state), dist, static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                static_cast<double>(last_cmd.v_mps), wall_s > 0.0 ? static_cast<double>(perception.counters().frames) / wall_s : 0.0);
  log_line(text);
}

void RunLoop::Impl::print_counters(std::int64_t now_ns, const char* when) {
  const hal::CanCounters can = ports.bus != nullptr ? ports.bus->counters() : hal::CanCounters{};
  const PerceptionCounters& pc = perception.counters();
  // After the loop (the exit line): the loop's count, not what shutdown allocates (closing the
  // recording writes its summary section).
  const std::uint64_t allocs = loop_ended ? heap_after_init : hal::alloc_guard::process_allocations() - alloc_at_loop_start;
  char line[640];
  // Two calls: glibc's printf allocates a scratch buffer beyond about 20 conversions in one format.
  const int n = std::snprintf(line, sizeof line,
                "counters (%s) t=%.1fs state=%s cycles=%llu frames=%llu timeouts=%llu incomplete=%llu degraded=%llu "
                "allocations=%llu can_sent=%llu can_received=%llu can_errors=%llu overruns=%llu replans=%u ",
                when, seconds(now_ns), to_string(state), static_cast<unsigned long long>(cycles),
                static_cast<unsigned long long>(perception.counters().frames), static_cast<unsigned long long>(frame_timeouts),
                static_cast<unsigned long long>(frames_incomplete), static_cast<unsigned long long>(perception.frames_degraded()),
                static_cast<unsigned long long>(allocs), static_cast<unsigned long long>(can.sent),
                static_cast<unsigned long long>(can.received),
                static_cast<unsigned long long>(can.tx_errors + can.rx_errors + can.dropped + can.error_frames),
                static_cast<unsigned long long>(overruns), nav_status.replans);
  const std::size_t used = n > 0 && static_cast<std::size_t>(n) < sizeof line ? static_cast<std::size_t>(n) : 0;
  std::snprintf(line + used, sizeof line - used,
                "perceived=%llu failed=%llu failed_stereo=%llu failed_reprojection=%llu failed_pipeline=%llu "
                "failed_integrate=%llu future_stamps=%llu compute_fallbacks=%llu",
                static_cast<unsigned long long>(pc.perceived), static_cast<unsigned long long>(pc.failed),
                static_cast<unsigned long long>(pc.failed_stereo), static_cast<unsigned long long>(pc.failed_reprojection),
                static_cast<unsigned long long>(pc.failed_pipeline), static_cast<unsigned long long>(pc.failed_integrate),
                static_cast<unsigned long long>(pc.future_stamps), static_cast<unsigned long long>(pc.compute_fallbacks));
  const std::size_t used2 = std::strlen(line);
  std::snprintf(line + used2, sizeof line - used2,
                " odometry_rejected=%llu setpoints_refused=%llu setpoints_scaled=%llu goals_refused=%llu led_write_failures=%llu",
                static_cast<unsigned long long>(cc.odometry_rejected), static_cast<unsigned long long>(cc.setpoints_refused),
                static_cast<unsigned long long>(cc.setpoints_scaled), static_cast<unsigned long long>(cc.goals_refused),
                static_cast<unsigned long long>(cc.led_write_failures));
  log_line(line);
}

void RunLoop::Impl::write_metrics(std::int64_t now_ns) {
  if (!metrics.enabled()) return;
  static const char* const kStates[] = {"INIT", "WAIT_CAMERA", "WAIT_CONTROLLERS", "RUNNING", "HOLD", "FAULT"};
  std::size_t current = 0;
  for (std::size_t i = 0; i < 6; ++i) current = std::strcmp(kStates[i], to_string(state)) == 0 ? i : current;
  const hal::CanCounters can = ports.bus != nullptr ? ports.bus->counters() : hal::CanCounters{};
  const PerceptionCounters& pc = perception.counters();
  const std::uint64_t allocs = loop_ended ? heap_after_init : hal::alloc_guard::process_allocations() - alloc_at_loop_start;
  auto d = [](std::uint64_t v) { return static_cast<double>(v); };
  const Metric m[] = {
      {"stereonav_uptime_seconds", "Run clock since the start.", "gauge", seconds(now_ns)},
      {"stereonav_cycles_total", "Control cycles.", "counter", d(cycles)},
      {"stereonav_overruns_total", "Control cycles that started late.", "counter", d(overruns)},
      {"stereonav_frames_total", "Camera frames received.", "counter", d(pc.frames)},
      {"stereonav_frames_perceived_total", "Frames that reached the map.", "counter", d(pc.perceived)},
      {"stereonav_frames_failed_total", "Frames perception refused.", "counter", d(pc.failed)},
      {"stereonav_frame_timeouts_total", "Cycles without a new frame.", "counter", d(frame_timeouts)},
      {"stereonav_frames_incomplete_total", "Frames the camera delivered incomplete.", "counter", d(frames_incomplete)},
      {"stereonav_frames_degraded_total", "Frames with too little valid depth.", "counter", d(perception.frames_degraded())},
      {"stereonav_replans_total", "Global plans made.", "counter", d(nav_status.replans)},
      {"stereonav_setpoints_refused_total", "Setpoints the safety gate refused.", "counter", d(cc.setpoints_refused)},
      {"stereonav_setpoints_scaled_total", "Setpoints the safety gate scaled to the limits.", "counter", d(cc.setpoints_scaled)},
      {"stereonav_can_sent_total", "CAN frames sent.", "counter", d(can.sent)},
      {"stereonav_can_received_total", "CAN frames received.", "counter", d(can.received)},
      {"stereonav_can_errors_total", "CAN send/receive errors, drops and error frames.", "counter",
       d(can.tx_errors + can.rx_errors + can.dropped + can.error_frames)},
      {"stereonav_heap_allocations_after_init_total", "Heap allocations since the loop started (0 expected).", "counter", d(allocs)},
      {"stereonav_metrics_write_failures_total", "Failed writes of this file.", "counter", d(metrics.failures())},
  };
  metrics.write(kStates, 6, current, m, sizeof m / sizeof m[0]);
}

void RunLoop::Impl::write_outputs(std::int64_t now_ns) {
  RunReport r;
  r.board = ports.board_name;
  r.scenario = ports.scenario_name;
  r.reached = reached;
  r.reason = reached ? "" : std::string(end_reason);
  r.time_s = seconds(now_ns);
  r.wall_s = static_cast<double>(wall.now_ns() - t0_wall_ns) * 1e-9;
  r.path_length_m = driven_m;
  r.min_clearance_m = ports.sim != nullptr ? static_cast<double>(ports.sim->min_clearance_m()) : std::nan("");
  r.collisions = ports.sim != nullptr ? ports.sim->collisions() : 0;
  const PerceptionCounters& pc = perception.counters();
  r.frames = pc.frames;
  r.fps = r.wall_s > 0.0 ? static_cast<double>(pc.frames) / r.wall_s : 0.0;
  r.heap_allocations_after_init = heap_after_init;
  r.changes = log.changes().data();
  r.change_count = log.changes().size();
  r.changes_dropped = log.dropped();
  r.has_goal = has_goal;
  r.goal_x_m = goal_x;
  r.goal_y_m = goal_y;
  r.final_pose = ports.sim != nullptr ? ports.sim->true_pose() : pose();
  r.distance_to_goal_m = std::hypot(static_cast<double>(goal_x - r.final_pose.x_m), static_cast<double>(goal_y - r.final_pose.y_m));
  r.goal_reachable = nav_status.reachable;
  if (nav->waypoints().size() > 0) {
    const plan::Point2 e = nav->waypoints()[nav->waypoints().size() - 1];
    r.closest_x_m = e.x_m;
    r.closest_y_m = e.y_m;
  }
  r.replans = nav_status.replans;
  r.cycles = cycles;
  r.overruns = overruns;
  r.frame_timeouts = frame_timeouts;
  r.frames_degraded = perception.frames_degraded();
  r.frames_perceived = pc.perceived;
  r.frames_failed = pc.failed;
  r.frames_failed_stereo = pc.failed_stereo;
  r.frames_failed_reprojection = pc.failed_reprojection;
  r.frames_failed_pipeline = pc.failed_pipeline;
  r.frames_failed_integrate = pc.failed_integrate;
  r.frames_future_stamp = pc.future_stamps;
  r.compute_fallbacks = pc.compute_fallbacks;
  r.frames_skipped = perception.frames_skipped();
  r.perception_worker = perception.threaded();
  if (ports.bus != nullptr) {
    const hal::CanCounters can = ports.bus->counters();
    r.can_sent = can.sent;
    r.can_received = can.received;
    r.can_errors = can.tx_errors + can.rx_errors + can.dropped + can.error_frames;
  }
  r.setpoints = setpoints;
  r.reaction = reaction.report();
  stages.commit_cycle();  // the last cycle's
  r.stages = &stages;
  r.loop_rate_hz = cfg.rate_hz;
  r.loop_periods = periods.count();
  r.period_ms_p50 = periods.quantile_ms(0.5);
  r.period_ms_p99 = periods.quantile_ms(0.99);
  r.period_ms_max = periods.max_ms();
  r.rt_memory_locked = realtime.memory_locked;
  r.rt_priority = realtime.priority;
  r.rt_cpu = realtime.cpu;
  if (live) {
    const LiveCounts c = live->counts();
    r.has_live = true;
    r.live_endpoint = live_endpoint;
    r.live_clients = c.clients;
    r.live_refused = c.clients_refused;
    r.live_sent = c.messages_sent;
    r.live_dropped = c.messages_dropped;
    r.live_bytes = c.bytes_sent;
    r.live_allocations = c.allocations;
  }
  if (rec && !cfg.record_path.empty()) {
    const RecorderCounts c = rec->counts();
    r.has_record = true;
    r.record_file = cfg.record_path;
    r.record_messages = c.messages;
    r.record_dropped = c.dropped;
    r.record_bytes = c.bytes;
    r.record_stopped = c.stopped;
    r.record_error = rec->error();
  }
  r.prior_cells_loaded = prior_cells;
  r.has_map_quality = ports.sim != nullptr && ports.sim->score_map(perception.states(), &r.map_quality);
  r.map_loaded = cfg.map_load;
  if (ports.camera != nullptr) {
    const hal::CameraInfo& info = ports.camera->info();
    const bool pair = info.kind == hal::FrameKind::kStereoPair;
    r.camera_mode = pair ? "pair" : "disparity";
    r.camera_width = info.width;
    r.camera_height = info.height;
    // The matcher as Perception::init picks it: the run config's over the composition's.
    r.camera_matcher = !pair ? "none" : !cfg.stereo_matcher.empty() ? cfg.stereo_matcher : stereo::to_string(ports.stereo.matcher.kind);
  }
  if (out_dir.empty()) return;
  const fs::path dir(out_dir);
  if (cfg.map_save) {
    io::save_ros_map((dir / "map.yaml").string(), perception.states());
    r.files.push_back("map.yaml");
    r.files.push_back("map.pgm");
  }
  PictureInput pic;
  pic.states = &perception.states();
  pic.nav = nav.get();
  pic.trajectory = trajectory.data();
  pic.trajectory_size = trajectory.size();
  if (ports.sim != nullptr) {
    pic.truth_boxes_xyxy = ports.sim->truth_boxes_xyxy();
    pic.push_points_xy = ports.sim->push_points_xy();
  }
  pic.start = {ports.start_x_m, ports.start_y_m, ports.start_yaw_rad};
  pic.has_goal = has_goal;
  pic.goal_x_m = goal_x;
  pic.goal_y_m = goal_y;
  pic.robot_radius_m = board.robot_radius_m;
  write_run_picture((dir / "run.png").string(), pic);
  r.files.push_back("run.png");
  write_trajectory_tum((dir / "trajectory.tum").string(), trajectory_t_s.data(), trajectory.data(), trajectory.size());
  r.files.push_back("trajectory.tum");
  r.files.push_back("summary.json");
  write_summary_json((dir / "summary.json").string(), r);
}

}  // namespace stereonav::app
