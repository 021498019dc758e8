// RunLoop's state, shared by the loop (loop.cpp: init, the state machine, the cycle, the
// fixed-rate schedule) and its report (report.cpp: progress and counters lines, the outputs).
// Private to app/run: the seams it holds (Perception, GoalInputs, StateLog, LatchStore,
// SystemdWatchdog) are the ones with their own headers and tests.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "out/record_topics.h"
#include "out/live_server.h"
#include "out/recorder.h"
#include "run/goal_inputs.h"
#include "run/latch_store.h"
#include "run/loop.h"
#include "run/metrics_file.h"
#include "run/exit_status.h"
#include "run/perception.h"
#include "run/period_stats.h"
#include "run/reaction.h"
#include "run/realtime.h"
#include "run/run_state.h"
#include "run/signals.h"
#include "run/stage_stats.h"

namespace stereonav::app {

struct RunLoop::Impl final : GoalSink {
  BoardConfig board;
  RunConfig cfg;
  RunPorts ports;
  std::string out_dir;

  std::int64_t period_ns = 100000000;
  double period_s = 0.1;
  hal::SteadyClock wall;
  hal::SleepWaiter sleeper{stop_signal_flag()};  // the cycle's wait when the ports bring none
  hal::Waiter* waiter = &sleeper;

  Perception perception;
  std::unique_ptr<plan::Navigator> nav;
  plan::NavigatorStatus nav_status;

  // Control.
  std::unique_ptr<control::DiffDriveKinematics> kin;
  std::unique_ptr<control::SetpointGate> gate;
  control::GateConfig gate_cfg;
  std::unique_ptr<control::WheelOdometry> odom;
  std::int64_t odom_stamp_ns = -1;
  Twist2 last_cmd;
  bool led_written = false, led_level = false;  // what the status LED shows now
  ControlCounters cc;

  // Goal.
  bool has_goal = false;
  float goal_x = 0.f, goal_y = 0.f;
  GoalInputs goal_inputs;
  std::int64_t cycle_now_ns = 0;  // the cycle's time, for the goal sink's log lines

  // State machine and log.
  RunState state = RunState::kInit;
  HoldCause cause = HoldCause::kStarting;
  StateLog log;
  std::int64_t state_since_ns = 0;
  std::int64_t t0_ns = 0;
  std::int64_t t0_wall_ns = 0;
  std::int64_t max_frame_age_ns = 0;
  control::GateInputs last_gi;
  control::StopReason last_reason = control::StopReason::kStarting;

  LatchStore latch;  // the e-stop latch across restarts (run.state_dir)
  MetricsFile metrics;  // run.metrics_file: the counters for node_exporter
  bool latch_write_warned = false;

  // run() in pieces (begin / step / end).
  SystemdWatchdog watchdog;
  std::int64_t now = 0, k = 0;
  double limit_s = 0.0;

  // Counters.
  std::uint64_t cycles = 0, frame_timeouts = 0, frames_incomplete = 0;
  std::uint64_t overruns = 0, trajectory_dropped = 0, setpoints = 0;
  std::uint32_t prior_cells = 0;
  double driven_m = 0.0;
  Pose2 prev_pose;
  bool have_prev_pose = false;
  std::vector<Pose2> trajectory;
  std::vector<double> trajectory_t_s;  // the run clock at each pose (trajectory.tum)
  std::int64_t next_progress_ns = 0, next_counters_ns = 0;
  std::uint64_t alloc_at_loop_start = 0;
  std::uint64_t heap_after_init = 0;
  ReactionMeter reaction;               // obstacle appearance -> reacting setpoint (summary.json reaction)
  std::int64_t cycle_wall_start_ns = 0, cycle_compute_ns = 0;  // this cycle's start, the last one's compute
  PeriodStats periods;                  // wall-clock time between cycle starts (summary.json loop)
  StageStats stages{wall};              // per-stage wall-clock time, frame-to-setpoint latency (timings_ms, latency_ms)
  std::int64_t last_cycle_wall_ns = -1;
  RealtimeApplied realtime;             // what `realtime:` got from the kernel
  bool loop_ended = false;  // end() has taken heap_after_init
  std::int64_t next_goal_retry_ns = 0;

  // Recording (--record; recording.cpp): the recorder and its topics, what was recorded last.
  std::unique_ptr<Recorder> rec;
  std::unique_ptr<LiveServer> live;  // --live: the recorder's sink
  std::string live_endpoint;         // ws://ADDR:PORT as bound
  RecordTopics rt;
  std::uint64_t record_frames = 0, record_map_version = 0;
  std::int64_t next_map_record_ns = 0;
  float camera_xyz[3] = {0.f, 0.f, 0.f}, camera_xyzw[4] = {0.f, 0.f, 0.f, 1.f};  // base_link -> camera
  bool record_stop_logged = false;
  ReplayCycleRaw cycle_in;  // this cycle's inputs from outside (the recording's /replay/cycle)
  void note_input(std::uint8_t kind, float x = 0.f, float y = 0.f) {
    if (cycle_in.events < 4) {
      cycle_in.event[cycle_in.events++] = ReplayEvent{kind, x, y};
    } else {
      cycle_in.events_lost = 1;  // said in the recording: replay refuses it rather than diverge
    }
  }

  // End.
  bool reached = false;
  char end_reason[256] = {};  // no std::string: it is set inside the allocation-free loop
  int exit_code = 0;
  int fault_exit = kExitFault;  // the exit status a FAULT ends the run with (a wait that ran out: 69)
  char text[256] = {};
  // The camera's start, retried while WAIT_CAMERA lasts when it failed (a camera not there yet).
  bool camera_started = false;
  std::string camera_error;  // reserved at init: a failed start's message needs no allocation
  std::int64_t next_camera_start_ns = 0;

  double seconds(std::int64_t now_ns) const { return static_cast<double>(now_ns - t0_ns) * 1e-9; }
  void enter(RunState to, std::int64_t now_ns, const char* reason) {
    log.record(seconds(now_ns), state, to, reason);
    watchdog.status(to_string(to), reason);
    if (rec) post_state(*rec, rt.state, record_time(now_ns), to_string(state), to_string(to), reason);
    state = to;
    state_since_ns = now_ns;
  }
  Pose2 pose() const;
  Twist2 twist() const;
  void set_goal(float x, float y, std::int64_t now_ns, const char* source);

  // GoalSink: the goal socket's and file's commands.
  void on_goal(float x_m, float y_m, const char* source) override {
    note_input(1, x_m, y_m);
    set_goal(x_m, y_m, cycle_now_ns, source);
  }
  void on_rearm(const char* source) override;
  void on_cancel(const char* source) override;
  void on_refused(const char* text, const char* source) override;

  void init_recording();
  void record_cycle(std::int64_t now_ns, bool frame_ok, bool perceived);
  void record_setpoint(std::int64_t now_ns, const Twist2d& cmd, const double axis_turns_s[2]);
  void end_recording();
  // Message times: the loop clock (simulated time on the sim board), never before 0.
  std::uint64_t record_time(std::int64_t now_ns) const { return now_ns > 0 ? static_cast<std::uint64_t>(now_ns) : 0u; }

  void init();
  // perception.thread: the worker on a real clock ("auto"), or when asked for.
  bool wants_worker() const {
    return cfg.perception_thread == "worker" || (cfg.perception_thread == "auto" && !ports.simulated_time);
  }
  void write_metrics(std::int64_t now_ns);  // run.metrics_file, at each counters period and at exit
  // Opens the camera, waiting for one that is not there yet (retried every second for
  // control.wait_camera_s, each try logged and told to systemd); then DeviceError.
  void open_camera();
  void init_persistence();
  void persist_latch(bool latched);
  void poll_goal_inputs(std::int64_t now_ns);
  void cycle(std::int64_t now_ns);
  bool start_sequence(std::int64_t now_ns, hal::WheelDrive& drive);
  void show_status(std::int64_t now_ns, bool ended);
  void drive_setpoint(std::int64_t now_ns, const control::GateOutput& g, hal::WheelDrive& drive);
  static constexpr double kReactDv = 0.02, kReactDomega = 0.15;  // m/s, rad/s: a slowdown, a steer
  static constexpr float kInTheWayMarginM = 0.15f;  // beyond the robot's radius, of the path ahead
  void watch_obstacles(std::int64_t now_ns);
  bool reacts(const Twist2d& cmd) const;
  void meter_reaction(const Twist2d& cmd, const double axis[2], double sent_rt);
  void update_state(std::int64_t now_ns, const control::GateOutput& g);
  void describe_hold(HoldCause c, std::int64_t now_ns);
  void print_progress(std::int64_t now_ns);
  void print_counters(std::int64_t now_ns, const char* when);
  void finish(std::int64_t now_ns);
  void write_outputs(std::int64_t now_ns);
};

}  // namespace stereonav::app
