// The `stereonav run` main loop: init (every buffer sized), then one fixed-rate cycle after the
// other: controllers polled, camera grabbed, frame -> cloud -> core pipeline -> occupancy grid,
// goals taken, navigator stepped, the safety gate applied, setpoints sent; the state machine and
// its log; progress and counters; outputs at the end. docs/app.md describes it for users.
#include "run/loop.h"

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "run/outputs.h"
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/sd_notify.h"
#include "stereonav/io/ros_map.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav::app {

namespace fs = std::filesystem;

const char* to_string(RunState s) {
  switch (s) {
    case RunState::kInit: return "INIT";
    case RunState::kWaitCamera: return "WAIT_CAMERA";
    case RunState::kWaitControllers: return "WAIT_CONTROLLERS";
    case RunState::kRunning: return "RUNNING";
    case RunState::kHold: return "HOLD";
    case RunState::kFault: return "FAULT";
  }
  return "UNKNOWN";
}

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

constexpr std::size_t kMaxStateChanges = 1024;
constexpr double kPi = 3.14159265358979323846;

// Why the robot is held, coarse enough that a change is an event worth a log line.
enum class HoldCause : std::uint8_t {
  kNone, kStarting, kStale, kFutureStamp, kCollecting, kEstop, kEstopLatched, kDriveNotReady, kDriveLost, kBusOff,
  kRecovering, kInvalid, kMap, kNoGoal, kGoalReached, kClosestReachable, kNoPath, kDriveFault,
};

// Goal text: "X Y" or "X,Y" (metres, map frame), "rearm", "cancel". Returns 1 for a goal, 2 rearm,
// 3 cancel, 0 for anything else. No allocation (strtod on a stack buffer).
int parse_goal_text(const char* text, float* x, float* y) {
  while (*text == ' ' || *text == '\t' || *text == '\n' || *text == '\r') ++text;
  if (std::strncmp(text, "rearm", 5) == 0) return 2;
  if (std::strncmp(text, "cancel", 6) == 0) return 3;
  char* end = nullptr;
  const double a = std::strtod(text, &end);
  if (end == text) return 0;
  while (*end == ' ' || *end == ',' || *end == '\t') ++end;
  char* end2 = nullptr;
  const double b = std::strtod(end, &end2);
  if (end2 == end || !std::isfinite(a) || !std::isfinite(b)) return 0;
  *x = static_cast<float>(a);
  *y = static_cast<float>(b);
  return 1;
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGHUP: return "SIGHUP";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGTERM: return "SIGTERM";
    default: return "signal";
  }
}

// The GPU pipeline (compute: cuda) behind the loop's CoreCompute port.
class GpuCompute final : public CoreCompute {
 public:
  explicit GpuCompute(std::unique_ptr<cuda::GpuPipeline> p) : p_(std::move(p)) {}
  Status process(CloudView in, const RigidTransform& sensor_to_robot) override { return p_->process(in, sensor_to_robot); }
  const CoreFrame& frame() const override { return p_->frame(); }
  bool usable() const override { return p_->ready(); }
  const char* error() const override { return p_->error().c_str(); }

 private:
  std::unique_ptr<cuda::GpuPipeline> p_;
};

// Files of the state directory (run.state_dir / $STATE_DIRECTORY): the e-stop latch, and the
// marker of a run in progress (left behind by a crash, SIGKILL or a watchdog abort).
constexpr const char* kLatchFile = "estop-latched";
constexpr const char* kRunningFile = "running";

bool write_small_file(const char* path, const char* text) {
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  const std::size_t n = std::strlen(text);
  const bool ok = ::write(fd, text, n) == static_cast<ssize_t>(n) && ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

control::DriveStatus drive_status(hal::DriveState s) {
  switch (s) {
    case hal::DriveState::kReady: return control::DriveStatus::kReady;
    case hal::DriveState::kLost: return control::DriveStatus::kLost;
    case hal::DriveState::kFault: return control::DriveStatus::kFault;
    default: return control::DriveStatus::kNotReady;
  }
}

}  // namespace

struct RunLoop::Impl {
  BoardConfig board;
  RunConfig cfg;
  RunPorts ports;
  std::string out_dir;

  std::int64_t period_ns = 100000000;
  double period_s = 0.1;
  hal::SteadyClock wall;
  hal::SleepWaiter sleeper{&g_stop_signal};  // the cycle's wait when the ports bring none
  hal::Waiter* waiter = &sleeper;

  // Camera and perception buffers.
  hal::ImageBuffer left, right, disparity;
  hal::StereoFrame frame;
  PointCloud cloud;
  std::unique_ptr<stereo::StereoPipeline> stereo_front;  // stereo-pair cameras only
  RigidTransform sensor_to_robot;
  std::unique_ptr<CorePipeline> pipeline;       // compute: cpu, and always the fallback (sized at init)
  std::unique_ptr<CoreCompute> gpu;              // compute: cuda, when a device is usable
  CoreCompute* accel = nullptr;                  // gpu, or the test's ports.compute; null: the CPU
  bool on_cpu_fallback = false;                  // accel died: the CPU pipeline runs from now on
  std::unique_ptr<map::OccupancyGrid> grid;
  map::StateGrid states;
  bool map_dirty = true;
  std::unique_ptr<plan::Navigator> nav;
  plan::NavigatorStatus nav_status;

  // Control.
  control::DiffDriveConfig kin_cfg;
  std::unique_ptr<control::DiffDriveKinematics> kin;
  std::unique_ptr<control::SetpointGate> gate;
  control::GateConfig gate_cfg;
  std::unique_ptr<control::WheelOdometry> odom;
  std::int64_t odom_stamp_ns = -1;
  map::Twist2 last_cmd;

  // Goal.
  bool has_goal = false;
  float goal_x = 0.f, goal_y = 0.f;
  int goal_socket_fd = -1;
  struct timespec goal_file_mtime = {0, 0};
  std::int64_t next_goal_check_ns = 0;

  // State machine and log.
  RunState state = RunState::kInit;
  HoldCause cause = HoldCause::kStarting;
  std::vector<StateChange> changes;
  std::uint64_t changes_dropped = 0;
  std::int64_t state_since_ns = 0;
  std::int64_t t0_ns = 0;
  std::int64_t t0_wall_ns = 0;

  // Frame bookkeeping: only perceived and integrated frames count for the gate (issue 15).
  bool have_frame = false;
  std::int64_t frame_stamp_ns = 0;
  std::uint64_t frame_seq = 0;
  bool have_integrated = false;
  std::int64_t last_integrate_ns = 0;
  std::int64_t max_frame_age_ns = 0, future_tolerance_ns = 0;
  PerceptionCounters pc;
  bool perception_failing = false;      // in a run of failed frames
  bool failing_logged = false;          // its start was logged (so its end is too)
  std::uint64_t failed_in_run = 0;
  std::int64_t next_failure_log_ns = 0;  // at most one "perception failing" line a second
  control::GateInputs last_gi;
  control::StopReason last_reason = control::StopReason::kStarting;

  // The e-stop latch across restarts (run.state_dir): paths built at init, no allocation later.
  std::string latch_path, running_path;
  bool latch_on_disk = false;
  bool latch_write_warned = false;

  // run() in pieces (begin / step / end).
  hal::SystemdNotifier notifier;
  std::int64_t watchdog_ns = 0, next_watchdog_ns = 0, now = 0, k = 0;
  double limit_s = 0.0;

  // Counters.
  std::uint64_t cycles = 0, frames = 0, frame_timeouts = 0, frames_incomplete = 0, frames_degraded = 0;
  std::uint64_t overruns = 0, trajectory_dropped = 0, setpoints = 0;
  std::uint32_t prior_cells = 0;
  double driven_m = 0.0;
  map::Pose2 prev_pose;
  bool have_prev_pose = false;
  std::vector<map::Pose2> trajectory;
  std::int64_t next_progress_ns = 0, next_counters_ns = 0;
  std::uint64_t alloc_at_loop_start = 0;
  std::uint64_t heap_after_init = 0;
  std::int64_t no_path_since_ns = -1, next_goal_retry_ns = 0;

  // End.
  bool finished = false;
  bool reached = false;
  char end_reason[256] = {};  // no std::string: it is set inside the allocation-free loop
  int exit_code = 0;
  char text[256] = {};

  double seconds(std::int64_t now_ns) const { return static_cast<double>(now_ns - t0_ns) * 1e-9; }

  void log_line(const char* line) {
    std::fputs(line, stdout);
    std::fputc('\n', stdout);
  }

  void enter(RunState to, std::int64_t now_ns, const char* reason) {
    StateChange c;
    c.t_s = seconds(now_ns);
    c.from = state;
    c.to = to;
    std::size_t n = 0;  // `reason` may be `text`: copy by hand, no overlapping snprintf
    while (reason[n] != '\0' && n + 1 < sizeof c.reason) {
      c.reason[n] = reason[n];
      ++n;
    }
    c.reason[n] = '\0';
    if (changes.size() < changes.capacity()) {
      changes.push_back(c);
    } else {
      ++changes_dropped;
    }
    char line[384];
    std::snprintf(line, sizeof line, "state %s -> %s at t=%.2fs: %s", to_string(state), to_string(to), c.t_s, c.reason);
    log_line(line);
    state = to;
    state_since_ns = now_ns;
  }

  map::Pose2 pose() const {
    if (ports.pose != nullptr) return ports.pose->pose();
    const map::Pose2 o = odom->pose().as_pose2();
    // Odometry starts at the configured start pose in the map frame.
    const float c = std::cos(ports.start_yaw_rad), s = std::sin(ports.start_yaw_rad);
    return {ports.start_x_m + c * o.x_m - s * o.y_m, ports.start_y_m + s * o.x_m + c * o.y_m,
            static_cast<float>(std::remainder(static_cast<double>(o.yaw_rad + ports.start_yaw_rad), 2.0 * kPi))};
  }
  map::Twist2 twist() const {
    if (ports.pose != nullptr) return ports.pose->twist();
    return {static_cast<float>(odom->pose().v_mps), static_cast<float>(odom->pose().omega_radps)};
  }

  void set_goal(float x, float y, std::int64_t now_ns, const char* source) {
    has_goal = true;
    goal_x = x;
    goal_y = y;
    nav->set_goal({x, y});
    std::snprintf(text, sizeof text, "goal (%.2f, %.2f) from %s at t=%.2fs", static_cast<double>(x),
                  static_cast<double>(y), source, seconds(now_ns));
    log_line(text);
  }

  void init();
  void init_goal_inputs();
  void poll_goal_inputs(std::int64_t now_ns);
  void process_frame(std::int64_t now_ns);
  const char* perceive(std::int64_t now_ns);
  void perception_failed(std::int64_t now_ns, const char* what);
  void init_persistence();
  void persist_latch(bool latched);
  void cycle(std::int64_t now_ns);
  void update_state(std::int64_t now_ns, const control::GateOutput& g);
  void print_progress(std::int64_t now_ns);
  void print_counters(std::int64_t now_ns, const char* when);
  void finish(std::int64_t now_ns);
  void write_outputs(std::int64_t now_ns);
};

void RunLoop::Impl::init() {
  period_s = 1.0 / cfg.rate_hz;
  period_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg.rate_hz));
  changes.reserve(kMaxStateChanges);

  // Camera: open and size the frame buffers from what it will deliver.
  std::string error;
  if (!ports.camera->open(&error)) throw ConfigError("camera: " + error);
  const hal::CameraInfo& info = ports.camera->info();
  if (info.kind == hal::FrameKind::kStereoPair) {
    if (!ports.has_calibration) throw ConfigError("camera: " + info.description + " sends stereo pairs but the board has no calibration");
    if (info.format != hal::PixelFormat::kMono8) throw ConfigError("camera: stereo pairs must be Mono8");
    left.allocate(info.width, info.height, hal::PixelFormat::kMono8);
    right.allocate(info.width, info.height, hal::PixelFormat::kMono8);
    frame.left = left.view();
    frame.right = right.view();
    // The composition's settings, with the run config's matcher choice on top.
    stereo::StereoPipelineConfig sc = ports.stereo;
    if (!cfg.stereo_matcher.empty()) stereo::parse_matcher(cfg.stereo_matcher, &sc.matcher.kind);
    sc.matcher.threads = cfg.stereo_threads;
    sc.matcher.sgm_paths = cfg.stereo_sgm_paths;
    const std::string bad_matcher = stereo::validate(sc.matcher);
    if (!bad_matcher.empty()) throw ConfigError("stereo: " + bad_matcher);
    stereo_front = std::make_unique<stereo::StereoPipeline>();
    stereo_front->init(ports.calibration, sc, nullptr);
    cloud.reserve_at_init(stereo_front->points_capacity());
  } else if (info.kind == hal::FrameKind::kDisparity) {
    disparity.allocate(info.width, info.height, hal::PixelFormat::kDisparity16);
    frame.disparity = disparity.view();
    cloud.reserve_at_init(static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height));
    if (validate(ports.reproject)) throw ConfigError("camera: invalid rectified camera model");
  } else {
    throw ConfigError("camera: " + info.description + " is a mono camera: the run needs stereo pairs or disparity");
  }

  // Perception.
  Extrinsics ext;
  ext.height_m = board.camera_height_m;
  ext.pitch_rad = deg_to_rad(board.camera_pitch_deg);
  ext.roll_rad = deg_to_rad(board.camera_roll_deg);
  ext.yaw_rad = deg_to_rad(board.camera_yaw_deg);
  ext.x_m = board.camera_x_m;
  ext.y_m = board.camera_y_m;
  sensor_to_robot = optical_to_robot(ext);
  CoreConfig core;
  core.filter.max_range_m = 12.f;
  core.obstacle.ceiling_m = board.robot_height_m + 0.2f;
  core.filter.ceiling_m = core.obstacle.ceiling_m;
  core.max_input_points = cloud.capacity();
  if (const ::stereonav::ConfigError e = validate(core)) {
    throw ConfigError(std::string("core pipeline settings: ") + e.section + "." + e.field);
  }
  if (ports.compute != nullptr) {
    accel = ports.compute;
  } else if (cfg.compute == "cuda") {
    std::string why;
    if (cuda::available(&why)) {
      auto p = std::make_unique<cuda::GpuPipeline>(core, cloud.capacity());
      if (p->ready()) {
        gpu = std::make_unique<GpuCompute>(std::move(p));
      } else {
        why = p->error();
      }
    }
    if (gpu) {
      accel = gpu.get();
      log_line("compute: cuda (the core pipeline on the GPU; the CPU pipeline is its fallback)");
    } else {
      std::snprintf(text, sizeof text, "compute: cuda requested but not usable (%s): using the CPU", why.c_str());
      log_line(text);
    }
  }
  // Always sized here: the fallback when the GPU dies mid-run, so switching allocates nothing.
  pipeline = std::make_unique<CorePipeline>(core);

  // The map: a recorded one (its geometry), the config's extent, or the board's / scenario's.
  map::OccupancyConfig occ;
  map::StateGrid prior;
  if (!cfg.map_load.empty()) {
    io::load_ros_map(cfg.map_load, &prior);
    const map::GridGeometry& g = prior.geometry();
    occ.resolution_m = g.resolution_m;
    occ.width_m = static_cast<float>(g.width) * g.resolution_m;
    occ.height_m = static_cast<float>(g.height) * g.resolution_m;
    occ.origin_x_m = g.origin_x_m;
    occ.origin_y_m = g.origin_y_m;
  } else if (cfg.map_width_m > 0.0) {
    occ.resolution_m = static_cast<float>(cfg.resolution_m);
    occ.width_m = static_cast<float>(cfg.map_width_m);
    occ.height_m = static_cast<float>(cfg.map_height_m);
    occ.origin_x_m = static_cast<float>(cfg.map_origin_x_m);
    occ.origin_y_m = static_cast<float>(cfg.map_origin_y_m);
  } else {
    const float r = static_cast<float>(cfg.resolution_m);
    // Cell edges on multiples of the resolution, so a recorded map of this run lines up next time.
    occ.resolution_m = r;
    occ.origin_x_m = std::floor(ports.map_min_x_m / r) * r;
    occ.origin_y_m = std::floor(ports.map_min_y_m / r) * r;
    occ.width_m = std::ceil((ports.map_max_x_m - occ.origin_x_m) / r) * r;
    occ.height_m = std::ceil((ports.map_max_y_m - occ.origin_y_m) / r) * r;
  }
  occ.max_ray_m = 8.f;
  if (const char* f = map::validate(occ).field) throw ConfigError(std::string("map: invalid occupancy setting ") + f);
  grid = std::make_unique<map::OccupancyGrid>(occ);
  states.reserve_at_init(grid->geometry());
  if (!cfg.map_load.empty()) {
    map::PriorStats ps;
    if (grid->load_prior(prior, &ps) != Status::kOk) throw ConfigError("map.load: the recorded map does not fit the grid");
    prior_cells = ps.cells_loaded;
  }
  (void)grid->to_states(&states);

  // Navigation.
  plan::NavigatorConfig nc;
  nc.inflation.robot_radius_m = board.robot_radius_m;
  nc.inflation.drift_margin_m = static_cast<float>(cfg.drift_margin_m);
  nc.inflation.min_passage_width_m = static_cast<float>(cfg.min_passage_width_m);
  nc.inflation.inflation_m = static_cast<float>(cfg.inflation_m);
  nc.inflation.allow_unknown = cfg.allow_unknown;
  const double v_max = cfg.v_max_mps > 0.0 ? cfg.v_max_mps : board.v_max_mps;
  const double w_max = cfg.omega_max_radps > 0.0 ? cfg.omega_max_radps : board.omega_max_radps;
  const double a_lin = cfg.acc_lin_mps2 > 0.0 ? cfg.acc_lin_mps2 : board.acc_lin_mps2;
  const double a_ang = cfg.acc_ang_radps2 > 0.0 ? cfg.acc_ang_radps2 : board.acc_ang_radps2;
  nc.teb.robot_radius_m = board.robot_radius_m;
  nc.teb.v_max_mps = static_cast<float>(v_max);
  nc.teb.omega_max_radps = static_cast<float>(w_max);
  nc.teb.acc_lin_mps2 = static_cast<float>(a_lin);
  nc.teb.acc_ang_radps2 = static_cast<float>(a_ang);
  nc.teb.control_period_s = static_cast<float>(period_s);
  const int cells = static_cast<int>(grid->geometry().cell_count());
  nc.max_path_points = static_cast<std::uint32_t>(cells < 16384 ? 16384 : cells);
  if (const char* f = plan::validate(nc).field) throw ConfigError(std::string("planner: invalid setting ") + f);
  nav = std::make_unique<plan::Navigator>(grid->geometry().width, grid->geometry().height, nc);

  // Control: kinematics, the safety gate, odometry.
  kin_cfg.wheel_radius_m = board.wheel_radius_m;
  kin_cfg.track_width_m = board.track_m;
  kin_cfg.gear_ratio = board.gear_ratio;
  kin_cfg.direction[0] = board.direction_left;
  kin_cfg.direction[1] = board.direction_right;
  if (control::validate(kin_cfg)) throw ConfigError("board robot geometry: invalid for the kinematics");
  kin = std::make_unique<control::DiffDriveKinematics>(kin_cfg);
  gate_cfg.max_frame_age_ms = cfg.max_frame_age_ms;
  gate_cfg.fresh_frames_to_resume = cfg.resume_frames;
  gate_cfg.v_max_mps = v_max;
  gate_cfg.omega_max_radps = w_max;
  gate_cfg.a_max_mps2 = a_lin;
  gate_cfg.alpha_max_radps2 = a_ang;
  gate_cfg.max_dt_ms = 2000.0 * period_s;
  if (control::validate(gate_cfg)) throw ConfigError("control: invalid limits for the safety gate");
  gate = std::make_unique<control::SetpointGate>(gate_cfg);
  max_frame_age_ns = static_cast<std::int64_t>(gate_cfg.max_frame_age_ms * 1e6);
  future_tolerance_ns = static_cast<std::int64_t>(gate_cfg.future_stamp_tolerance_ms * 1e6);
  odom = std::make_unique<control::WheelOdometry>(kin_cfg);

  // Trajectory: one pose per cycle for the run's length (real boards: an hour at most, then counted).
  const double limit = cfg.time_limit_s > 0.0 ? cfg.time_limit_s : (ports.sim ? ports.sim->time_limit_s() : 3600.0);
  trajectory.reserve(static_cast<std::size_t>(limit * cfg.rate_hz) + 16);

  // Goals: --goal / config first, else the scenario's.
  init_goal_inputs();
  if (!out_dir.empty()) fs::create_directories(out_dir);
  if (!cfg.state_dir.empty()) {
    std::error_code ec;
    fs::create_directories(cfg.state_dir, ec);
    if (ec) throw ConfigError("run.state_dir: cannot create " + cfg.state_dir + ": " + ec.message());
    latch_path = (fs::path(cfg.state_dir) / kLatchFile).string();
    running_path = (fs::path(cfg.state_dir) / kRunningFile).string();
  }
}

// At start: a persisted latch, or the marker of a run that never ended cleanly, starts latched
// (the operator re-arms: `rearm` on the goal socket / file). Then this run's marker is written.
void RunLoop::Impl::init_persistence() {
  if (running_path.empty()) {
    log_line("e-stop latch: not persisted (no run.state_dir / $STATE_DIRECTORY): a restart forgets it");
    return;
  }
  const bool latched_before = ::access(latch_path.c_str(), F_OK) == 0;
  const bool unclean = ::access(running_path.c_str(), F_OK) == 0;
  if (latched_before || unclean) {
    gate->latch_estop();
    std::snprintf(text, sizeof text, "e-stop latch: STARTING LATCHED: %s (%s): send `rearm` (goal socket / file) to drive",
                  unclean ? "the previous run did not end cleanly" : "the e-stop was latched when the previous run ended",
                  unclean ? running_path.c_str() : latch_path.c_str());
    log_line(text);
    if (cfg.goal_socket.empty() && cfg.goal_file.empty() && ports.sim == nullptr) {
      log_line("warning: e-stop latch: no goal.socket or goal.file configured: `rearm` cannot arrive; configure one");
    }
    persist_latch(true);
  } else {
    std::snprintf(text, sizeof text, "e-stop latch: persisted in %s; the previous run ended cleanly, not latched",
                  cfg.state_dir.c_str());
    log_line(text);
  }
  if (!write_small_file(running_path.c_str(), "running\n")) {
    throw ConfigError("run.state_dir: cannot write " + running_path + ": " + std::strerror(errno));
  }
}

// The latch on disk follows the gate's (set on a press, cleared by a re-arm). No allocation.
void RunLoop::Impl::persist_latch(bool latched) {
  latch_on_disk = latched;
  if (latch_path.empty()) return;
  const bool ok = latched ? write_small_file(latch_path.c_str(), "latched\n")
                          : (::unlink(latch_path.c_str()) == 0 || errno == ENOENT);
  if (!ok && !latch_write_warned) {
    latch_write_warned = true;
    std::snprintf(text, sizeof text, "warning: e-stop latch: cannot update %s: %s", latch_path.c_str(), std::strerror(errno));
    log_line(text);
  }
}

void RunLoop::Impl::init_goal_inputs() {
  if (!cfg.goal_socket.empty()) {
    goal_socket_fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (goal_socket_fd < 0) throw ConfigError("goal.socket: cannot create a Unix socket: " + std::string(std::strerror(errno)));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", cfg.goal_socket.c_str());
    ::unlink(cfg.goal_socket.c_str());
    if (::bind(goal_socket_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      throw ConfigError("goal.socket: cannot bind " + cfg.goal_socket + ": " + std::strerror(errno));
    }
  }
}

void RunLoop::Impl::poll_goal_inputs(std::int64_t now_ns) {
  float x = 0.f, y = 0.f;
  if (ports.sim != nullptr) {
    if (ports.sim->take_goal(&x, &y)) set_goal(x, y, now_ns, "scenario event");
    if (ports.sim->take_rearm() && gate->rearm()) log_line("e-stop re-armed (scenario)");
  }
  char buf[256];
  if (goal_socket_fd >= 0) {
    for (;;) {
      const ssize_t n = ::recv(goal_socket_fd, buf, sizeof buf - 1, 0);
      if (n <= 0) break;
      buf[n] = '\0';
      const int what = parse_goal_text(buf, &x, &y);
      if (what == 1) set_goal(x, y, now_ns, "socket");
      if (what == 2 && gate->rearm()) log_line("e-stop re-armed (socket)");
      if (what == 3) {
        has_goal = false;
        nav->clear_goal();
        log_line("goal cancelled (socket)");
      }
    }
  }
  if (!cfg.goal_file.empty() && now_ns >= next_goal_check_ns) {
    next_goal_check_ns = now_ns + 200000000;  // 5 checks per second of loop time
    struct stat st;
    if (::stat(cfg.goal_file.c_str(), &st) == 0 &&
        (st.st_mtim.tv_sec != goal_file_mtime.tv_sec || st.st_mtim.tv_nsec != goal_file_mtime.tv_nsec)) {
      goal_file_mtime = st.st_mtim;
      const int fd = ::open(cfg.goal_file.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd >= 0) {
        const ssize_t n = ::read(fd, buf, sizeof buf - 1);
        ::close(fd);
        if (n > 0) {
          buf[n] = '\0';
          // The last non-empty line counts.
          char* line = buf;
          for (char* p = buf; *p != '\0'; ++p) {
            if (*p == '\n' && p[1] != '\0' && p[1] != '\n') line = p + 1;
          }
          const int what = parse_goal_text(line, &x, &y);
          if (what == 1) set_goal(x, y, now_ns, "goal file");
          if (what == 2 && gate->rearm()) log_line("e-stop re-armed (goal file)");
          if (what == 3) {
            has_goal = false;
            nav->clear_goal();
            log_line("goal cancelled (goal file)");
          }
        }
      }
    }
  }
}

// One complete frame: perceived and integrated, or counted (and logged) by the step that failed.
// Only a frame that passed every step refreshes what the gate sees (have_frame, stamp, sequence).
void RunLoop::Impl::process_frame(std::int64_t now_ns) {
  ++frames;
  if (frame.timestamp_ns - now_ns > future_tolerance_ns) {
    ++pc.future_stamps;
    perception_failed(now_ns, "stamped in the future");
    return;
  }
  if (const char* what = perceive(now_ns)) {
    perception_failed(now_ns, what);
    return;
  }
  have_frame = true;
  frame_stamp_ns = frame.timestamp_ns;
  frame_seq = frame.sequence;
  ++pc.perceived;
  if (perception_failing) {
    perception_failing = false;
    if (failing_logged) {
      std::snprintf(text, sizeof text, "perception: frames perceived again at t=%.2fs after %llu failed", seconds(now_ns),
                    static_cast<unsigned long long>(failed_in_run));
      log_line(text);
    }
  }
}

void RunLoop::Impl::perception_failed(std::int64_t now_ns, const char* what) {
  ++pc.failed;
  if (!perception_failing) {
    perception_failing = true;
    failed_in_run = 0;
    failing_logged = now_ns >= next_failure_log_ns;
    if (failing_logged) {
      next_failure_log_ns = now_ns + 1000000000;
      std::snprintf(text, sizeof text,
                    "perception: frame %llu not used (%s) at t=%.2fs: held on the last perceived frame (counts: counters line)",
                    static_cast<unsigned long long>(frame.sequence), what, seconds(now_ns));
      log_line(text);
    }
  }
  ++failed_in_run;
}

// Returns nullptr when the frame went through, else the step that failed (counted here).
const char* RunLoop::Impl::perceive(std::int64_t now_ns) {
  if (stereo_front) {
    if (stereo_front->process(frame, cloud) != Status::kOk) {
      ++pc.failed_stereo;
      return "stereo front end failed";
    }
  } else {
    const hal::ImageView& d = frame.disparity;
    const Status rs = reproject_disparity(reinterpret_cast<const std::uint16_t*>(d.data), d.stride / 2,
                                          static_cast<std::uint32_t>(d.width), static_cast<std::uint32_t>(d.height),
                                          static_cast<float>(ports.camera->info().disparity_scale), ports.reproject, cloud);
    if (rs != Status::kOk) {
      ++pc.failed_reprojection;
      return "reprojection failed";
    }
  }
  Status s = Status::kOk;
  const CoreFrame* f = nullptr;
  if (accel != nullptr && !on_cpu_fallback) {
    s = accel->process(cloud.view(), sensor_to_robot);
    if (s == Status::kInvalidArgument && !accel->usable()) {
      // The device is gone for good (a CUDA fault): the CPU pipeline, sized at init, takes this
      // frame and every later one. The gate held nothing stale meanwhile: this frame is redone.
      on_cpu_fallback = true;
      ++pc.compute_fallbacks;
      std::snprintf(text, sizeof text, "compute: the GPU pipeline failed (%s) at t=%.2fs: falling back to the CPU pipeline",
                    accel->error(), seconds(now_ns));
      log_line(text);
    } else {
      f = &accel->frame();
    }
  }
  if (f == nullptr) {
    s = pipeline->process(cloud.view(), sensor_to_robot);
    f = &pipeline->frame();
  }
  if (f->degraded || s == Status::kCapacityExceeded) ++frames_degraded;
  if (s == Status::kInvalidArgument) {
    ++pc.failed_pipeline;
    return "core pipeline: invalid argument";
  }
  const float dt = have_integrated ? static_cast<float>(now_ns - last_integrate_ns) * 1e-9f : 0.f;
  if (grid->integrate(f->obstacle_points.view(), f->floor_points.view(), pose(), sensor_to_robot.t.x(),
                      sensor_to_robot.t.y(), dt) != Status::kOk) {
    ++pc.failed_integrate;
    return "map integrate failed";
  }
  have_integrated = true;
  last_integrate_ns = now_ns;
  if (!grid->last_change().empty()) {
    map_dirty = true;
    if (grid->to_states(&states) != Status::kOk) {
      ++pc.failed_integrate;
      return "map states failed";
    }
  }
  return nullptr;
}

void RunLoop::Impl::update_state(std::int64_t now_ns, const control::GateOutput& g) {
  using R = control::StopReason;
  HoldCause c = HoldCause::kNone;
  switch (g.reason) {
    case R::kNone: break;
    case R::kStarting: c = HoldCause::kStarting; break;
    case R::kNoFrame:
    case R::kFrameStale: c = HoldCause::kStale; break;
    case R::kFrameFromFuture: c = HoldCause::kFutureStamp; break;
    case R::kCollectingFrames: c = HoldCause::kCollecting; break;
    case R::kMapNotReady: c = HoldCause::kMap; break;
    case R::kDriveNotReady: c = HoldCause::kDriveNotReady; break;
    case R::kDriveLost: c = HoldCause::kDriveLost; break;
    case R::kDriveFault: c = HoldCause::kDriveFault; break;
    case R::kBusOff: c = HoldCause::kBusOff; break;
    case R::kRecovering: c = HoldCause::kRecovering; break;
    case R::kEstop: c = HoldCause::kEstop; break;
    case R::kEstopLatched: c = HoldCause::kEstopLatched; break;
    case R::kInvalidRequest: c = HoldCause::kInvalid; break;
  }
  if (c == HoldCause::kNone) {
    if (!has_goal) {
      c = HoldCause::kNoGoal;
    } else if (nav_status.goal_reached) {
      c = nav_status.reachable ? HoldCause::kGoalReached : HoldCause::kClosestReachable;
    } else if (!nav_status.has_path) {
      c = HoldCause::kNoPath;
    }
  }
  if (c == HoldCause::kDriveFault) {
    std::snprintf(text, sizeof text, "controllers fault: %s", ports.drive->fault_reason());
    enter(RunState::kFault, now_ns, text);
    cause = c;
    return;
  }
  const RunState want = c == HoldCause::kNone ? RunState::kRunning : RunState::kHold;
  if (want == state && c == cause) return;
  cause = c;
  const double age_ms = have_frame ? static_cast<double>(now_ns - frame_stamp_ns) * 1e-6 : -1.0;
  switch (c) {
    case HoldCause::kNone: std::snprintf(text, sizeof text, "driving to the goal (%.2f, %.2f)", static_cast<double>(goal_x), static_cast<double>(goal_y)); break;
    case HoldCause::kStarting: std::snprintf(text, sizeof text, "starting: camera, map and controllers not yet all confirmed"); break;
    case HoldCause::kStale: std::snprintf(text, sizeof text, "stale input: newest camera frame %.0f ms old (limit %d ms)", age_ms, cfg.max_frame_age_ms); break;
    case HoldCause::kFutureStamp: std::snprintf(text, sizeof text, "invalid input: newest camera frame stamped %.0f ms in the future (tolerance %.0f ms)", -age_ms, gate_cfg.future_stamp_tolerance_ms); break;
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
  enter(want, now_ns, text);
}

void RunLoop::Impl::cycle(std::int64_t now_ns) {
  ++cycles;
  if (ports.sim != nullptr) ports.sim->advance_to(now_ns);
  hal::WheelDrive& drive = *ports.drive;
  drive.poll(now_ns);
  const hal::WheelFeedback fb = drive.feedback();
  if (fb.valid && fb.stamp_ns != odom_stamp_ns) {
    odom_stamp_ns = fb.stamp_ns;
    (void)odom->update(fb.pos_turns, fb.stamp_ns);
  }

  // Camera: whatever arrived since the last cycle (never waits).
  const hal::FrameStatus fs = ports.camera->grab(frame, 0);
  if (fs == hal::FrameStatus::kOk) {
    process_frame(now_ns);
  } else if (fs == hal::FrameStatus::kTimeout) {
    ++frame_timeouts;
  } else {
    ++frames_incomplete;
  }

  poll_goal_inputs(now_ns);

  bool estop = false;
  if (ports.estop != nullptr) {
    bool asserted = true;
    if (!ports.estop->read(&asserted)) asserted = true;  // unreadable: stop
    estop = asserted;
  }

  const map::Pose2 p = pose();
  if (have_prev_pose) driven_m += std::hypot(static_cast<double>(p.x_m - prev_pose.x_m), static_cast<double>(p.y_m - prev_pose.y_m));
  prev_pose = p;
  have_prev_pose = true;
  const map::Pose2 truth = ports.sim != nullptr ? ports.sim->true_pose() : p;
  if (trajectory.size() < trajectory.capacity()) {
    trajectory.push_back(truth);
  } else {
    ++trajectory_dropped;
  }

  // The state machine's start sequence.
  if (state == RunState::kInit) {
    std::string error;
    if (!ports.camera->start(&error)) {
      enter(RunState::kFault, now_ns, "camera did not start");
      return;
    }
    std::snprintf(text, sizeof text, "camera started (%s)", ports.camera->info().description.c_str());
    enter(RunState::kWaitCamera, now_ns, text);
  }
  if (state == RunState::kWaitCamera) {
    if (have_frame) {
      drive.start(now_ns);
      enter(RunState::kWaitControllers, now_ns, "first camera frame processed; starting the controllers");
    } else if (static_cast<double>(now_ns - state_since_ns) * 1e-9 > cfg.wait_camera_s) {
      std::snprintf(text, sizeof text, "no camera frame within %.1f s (%llu received, %llu not perceived)",
                    cfg.wait_camera_s, static_cast<unsigned long long>(frames), static_cast<unsigned long long>(pc.failed));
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
      enter(RunState::kFault, now_ns, text);
    }
  }

  control::GateInputs gi;
  gi.now_ns = now_ns;
  gi.have_frame = have_frame;
  gi.frame_stamp_ns = frame_stamp_ns;
  gi.frame_seq = frame_seq;
  // The map is usable when a frame was integrated within max_frame_age (not merely constructed).
  gi.map_ok = have_integrated && now_ns - last_integrate_ns <= max_frame_age_ns;
  gi.drive = drive_status(drive.state());
  const hal::CanBusState bs = ports.bus != nullptr ? ports.bus->state() : hal::CanBusState::kActive;
  gi.bus_ok = bs != hal::CanBusState::kBusOff && bs != hal::CanBusState::kDown;
  gi.estop_asserted = estop;
  last_gi = gi;

  if (state == RunState::kRunning || state == RunState::kHold) {
    if (has_goal) {
      nav_status = nav->step(states, map_dirty, p, twist());
      map_dirty = false;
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
    const control::GateOutput g = gate->update(gi);
    last_gi = gi;
    last_reason = g.reason;
    if (gate->estop_latched() != latch_on_disk) persist_latch(gate->estop_latched());
    update_state(now_ns, g);
    if (state == RunState::kFault) {
      drive.stop(now_ns);
      return;
    }
    double axis[2] = {0.0, 0.0};
    (void)kin->to_axis(g.cmd, axis);
    drive.command(axis, now_ns);
    ++setpoints;
    last_cmd = {static_cast<float>(g.cmd.v_mps), static_cast<float>(g.cmd.omega_radps)};
  } else if (state == RunState::kWaitControllers) {
    // Zero while the controllers come up: it feeds the watchdog the driver armed, which only
    // setpoints feed, so a slow start cannot let it expire before the first real setpoint.
    const double zero[2] = {0.0, 0.0};
    drive.command(zero, now_ns);
  } else if (state == RunState::kFault) {
    drive.stop(now_ns);
  }
}

void RunLoop::Impl::print_progress(std::int64_t now_ns) {
  const map::Pose2 p = pose();
  const double dist = has_goal ? std::hypot(static_cast<double>(goal_x - p.x_m), static_cast<double>(goal_y - p.y_m)) : -1.0;
  const double wall_s = static_cast<double>(wall.now_ns() - t0_wall_ns) * 1e-9;
  std::snprintf(text, sizeof text, "progress t=%.1fs state=%s dist_to_goal=%.2fm pose=(%.2f, %.2f) v=%.2fm/s fps=%.1f",
                seconds(now_ns), to_string(state), dist, static_cast<double>(p.x_m), static_cast<double>(p.y_m),
                static_cast<double>(last_cmd.v_mps), wall_s > 0.0 ? static_cast<double>(frames) / wall_s : 0.0);
  log_line(text);
}

void RunLoop::Impl::print_counters(std::int64_t now_ns, const char* when) {
  const hal::CanCounters cc = ports.bus != nullptr ? ports.bus->counters() : hal::CanCounters{};
  const std::uint64_t allocs = hal::alloc_guard::process_allocations() - alloc_at_loop_start;
  char line[512];
  // Two calls: glibc's printf allocates a scratch buffer beyond about 20 conversions in one format.
  const int n = std::snprintf(line, sizeof line,
                "counters (%s) t=%.1fs state=%s cycles=%llu frames=%llu timeouts=%llu incomplete=%llu degraded=%llu "
                "allocations=%llu can_sent=%llu can_received=%llu can_errors=%llu overruns=%llu replans=%u ",
                when, seconds(now_ns), to_string(state), static_cast<unsigned long long>(cycles),
                static_cast<unsigned long long>(frames), static_cast<unsigned long long>(frame_timeouts),
                static_cast<unsigned long long>(frames_incomplete), static_cast<unsigned long long>(frames_degraded),
                static_cast<unsigned long long>(allocs), static_cast<unsigned long long>(cc.sent),
                static_cast<unsigned long long>(cc.received),
                static_cast<unsigned long long>(cc.tx_errors + cc.rx_errors + cc.dropped + cc.error_frames),
                static_cast<unsigned long long>(overruns), nav_status.replans);
  const std::size_t used = n > 0 && static_cast<std::size_t>(n) < sizeof line ? static_cast<std::size_t>(n) : 0;
  std::snprintf(line + used, sizeof line - used,
                "perceived=%llu failed=%llu failed_stereo=%llu failed_reprojection=%llu failed_pipeline=%llu "
                "failed_integrate=%llu future_stamps=%llu compute_fallbacks=%llu",
                static_cast<unsigned long long>(pc.perceived), static_cast<unsigned long long>(pc.failed),
                static_cast<unsigned long long>(pc.failed_stereo), static_cast<unsigned long long>(pc.failed_reprojection),
                static_cast<unsigned long long>(pc.failed_pipeline), static_cast<unsigned long long>(pc.failed_integrate),
                static_cast<unsigned long long>(pc.future_stamps), static_cast<unsigned long long>(pc.compute_fallbacks));
  log_line(line);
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
  r.frames = frames;
  r.fps = r.wall_s > 0.0 ? static_cast<double>(frames) / r.wall_s : 0.0;
  r.heap_allocations_after_init = heap_after_init;
  r.changes = changes.data();
  r.change_count = changes.size();
  r.changes_dropped = changes_dropped;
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
  r.frames_degraded = frames_degraded;
  r.frames_perceived = pc.perceived;
  r.frames_failed = pc.failed;
  r.frames_failed_stereo = pc.failed_stereo;
  r.frames_failed_reprojection = pc.failed_reprojection;
  r.frames_failed_pipeline = pc.failed_pipeline;
  r.frames_failed_integrate = pc.failed_integrate;
  r.frames_future_stamp = pc.future_stamps;
  r.compute_fallbacks = pc.compute_fallbacks;
  if (ports.bus != nullptr) {
    const hal::CanCounters cc = ports.bus->counters();
    r.can_sent = cc.sent;
    r.can_received = cc.received;
    r.can_errors = cc.tx_errors + cc.rx_errors + cc.dropped + cc.error_frames;
  }
  r.setpoints = setpoints;
  r.prior_cells_loaded = prior_cells;
  r.map_loaded = cfg.map_load;
  if (out_dir.empty()) return;
  const fs::path dir(out_dir);
  if (cfg.map_save) {
    io::save_ros_map((dir / "map.yaml").string(), states);
    r.files.push_back("map.yaml");
    r.files.push_back("map.pgm");
  }
  PictureInput pic;
  pic.states = &states;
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
  r.files.push_back("summary.json");
  write_summary_json((dir / "summary.json").string(), r);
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

RunLoop::~RunLoop() {
  if (impl_ && impl_->goal_socket_fd >= 0) {
    ::close(impl_->goal_socket_fd);
    ::unlink(impl_->cfg.goal_socket.c_str());
  }
}

void RunLoop::request_stop(int signal_number) { g_stop_signal = signal_number; }

RunResult RunLoop::run() {
  begin();
  while (step()) {
  }
  return end();
}

void RunLoop::begin() {
  Impl& m = *impl_;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  // The same controlled stop for each (a dropped ssh session is SIGHUP, Ctrl-Backslash SIGQUIT).
  for (const int sig : kStopSignals) ::sigaction(sig, &sa, nullptr);

  hal::Clock& clock = *m.ports.clock;
  m.t0_ns = clock.now_ns();
  m.t0_wall_ns = m.wall.now_ns();
  m.state_since_ns = m.t0_ns;
  m.next_progress_ns = m.t0_ns;
  m.next_failure_log_ns = m.t0_ns;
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
  std::snprintf(m.text, sizeof m.text, "init done: board %s, %s, map %dx%d cells of %.2f m, control %.1f Hz%s",
                m.board.name.c_str(), m.ports.camera->info().description.c_str(), m.grid->geometry().width,
                m.grid->geometry().height, static_cast<double>(m.grid->geometry().resolution_m), m.cfg.rate_hz,
                m.ports.simulated_time ? ", simulated time" : "");
  m.log_line(m.text);
  m.init_persistence();
  std::fflush(stdout);

  // Under systemd (Type=notify, WatchdogSec): READY once the loop runs, WATCHDOG=1 from the loop
  // itself, so a hung loop gets the service restarted. Disabled when $NOTIFY_SOCKET is not set.
  m.notifier = hal::SystemdNotifier::from_environment();
  m.watchdog_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(m.notifier.watchdog_interval()).count();
  m.next_watchdog_ns = m.wall.now_ns();
  m.notifier.ready();

  // From here on nothing may allocate: count (and abort, when configured).
  m.alloc_at_loop_start = hal::alloc_guard::process_allocations();
  if (m.cfg.abort_on_allocation) hal::alloc_guard::set_abort_on_allocation(true);
  m.now = m.t0_ns;
  m.k = 0;
}

bool RunLoop::step() {
  Impl& m = *impl_;
  if (g_stop_signal != 0) {
    const int sig = static_cast<int>(g_stop_signal);
    std::snprintf(m.end_reason, sizeof m.end_reason, "stopped by signal %d (%s)", sig, signal_name(sig));
    m.log_line(m.end_reason);
    return false;
  }
  m.cycle(m.now);
  if (m.watchdog_ns > 0 && m.wall.now_ns() >= m.next_watchdog_ns) {
    m.notifier.watchdog();
    m.next_watchdog_ns = m.wall.now_ns() + m.watchdog_ns;
  }
  if (m.state == RunState::kFault && (m.ports.sim != nullptr || !m.changes.empty())) {
    std::snprintf(m.end_reason, sizeof m.end_reason, "%s", m.changes.empty() ? "fault" : m.changes.back().reason);
    m.exit_code = 3;
    return false;
  }
  if (m.ports.sim != nullptr && m.state == RunState::kHold &&
      (m.cause == HoldCause::kGoalReached || m.cause == HoldCause::kClosestReachable)) {
    m.reached = m.cause == HoldCause::kGoalReached;
    std::snprintf(m.end_reason, sizeof m.end_reason, "%s", m.changes.back().reason);
    return false;
  }
  if (m.limit_s > 0.0 && m.seconds(m.now) >= m.limit_s) {
    std::snprintf(m.end_reason, sizeof m.end_reason, "time limit %.0f s reached in state %s (%s)", m.limit_s,
                  to_string(m.state), m.changes.empty() ? "" : m.changes.back().reason);
    m.log_line(m.end_reason);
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
  hal::alloc_guard::set_abort_on_allocation(false);
  m.notifier.stopping();
  m.finish(m.now);
  m.print_counters(m.now, "exit");
  if (m.heap_after_init > 0) {
    std::printf("warning: %llu heap allocations after init\n", static_cast<unsigned long long>(m.heap_after_init));
  }
  m.write_outputs(m.now);
  // A clean end (outputs written): the next start need not begin latched for this run's sake.
  if (!m.running_path.empty()) ::unlink(m.running_path.c_str());
  RunResult res;
  res.exit_code = m.exit_code;
  res.reached = m.reached;
  res.reason = m.reached ? std::string("goal reached") : std::string(m.end_reason);
  return res;
}

RunSnapshot RunLoop::snapshot() const {
  const Impl& m = *impl_;
  RunSnapshot r;
  r.state = m.state;
  r.gate_reason = m.last_reason;
  r.gate_inputs = m.last_gi;
  r.cmd = {static_cast<double>(m.last_cmd.v_mps), static_cast<double>(m.last_cmd.omega_radps)};
  r.estop_latched = m.gate->estop_latched();
  r.on_cpu_fallback = m.on_cpu_fallback;
  r.perception = m.pc;
  r.perception.frames = m.frames;
  r.cycles = m.cycles;
  r.setpoints = m.setpoints;
  return r;
}

}  // namespace stereonav::app
