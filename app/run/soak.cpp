// `stereonav soak` (soak.h): the unmodified run job on the sim board, with the faults injected at
// the ports (camera, core pipeline, the CAN bus between the board and the driver, the e-stop line,
// the loop's clock, the operator's goals and re-arms) and the invariants checked from outside.
#include "run/soak.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <sstream>

#include "run/compose_sim.h"
#include "run/config.h"
#include "run/drive_config.h"
#include "run/loop.h"
#include "run/scenario_file.h"
#include "run/setup.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/fake/fake_gpio.h"

namespace stereonav::app {

const char* to_string(SoakInvariant i) {
  switch (i) {
    case SoakInvariant::kStaleFrame: return "stale_frame";
    case SoakInvariant::kEstop: return "estop";
    case SoakInvariant::kHeartbeat: return "heartbeat";
    case SoakInvariant::kLimits: return "limits";
    case SoakInvariant::kCollision: return "collision";
    case SoakInvariant::kCount: break;
  }
  return "unknown";
}

const char* to_string(SoakFault f) {
  switch (f) {
    case SoakFault::kCameraDropout: return "camera_dropout";
    case SoakFault::kIncompleteFrame: return "incomplete_frame";
    case SoakFault::kPerceptionFailure: return "perception_failure";
    case SoakFault::kCanErrorFrames: return "can_error_frames";
    case SoakFault::kBusOff: return "bus_off";
    case SoakFault::kHeartbeatLoss: return "heartbeat_loss";
    case SoakFault::kHeartbeatLate: return "heartbeat_late";
    case SoakFault::kGarbageFrames: return "garbage_frames";
    case SoakFault::kEstop: return "estop";
    case SoakFault::kNewGoal: return "new_goal";
    case SoakFault::kObstacleAhead: return "obstacle_ahead";
    case SoakFault::kClockStep: return "clock_step";
    case SoakFault::kCount: break;
  }
  return "unknown";
}

namespace {

constexpr std::int64_t kMs = 1000000;
constexpr std::int64_t kPeriodNs = 100 * kMs;  // 10 Hz loop and camera
constexpr std::uint32_t kCmdHeartbeat = 0x01, kCmdSetAxisState = 0x07, kCmdSetInputVel = 0x0D;
constexpr std::uint32_t kAxisIdle = 1;

// Seeded, and the same on every platform (std's distributions are not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int integer(int a, int b) { return a + static_cast<int>(uniform() * (b - a + 1)) % (b - a + 1); }
  std::uint64_t bits() { return g_(); }

 private:
  std::mt19937_64 g_;
};

float f32(const std::uint8_t* p) {
  std::uint32_t u = static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                    static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// Resident set in kB from /proc/self/statm with system calls only (no stdio: no allocation).
std::int64_t rss_kb() {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  char buf[128] = {};
  const ssize_t n = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (n <= 0) return -1;
  const char* p = buf;
  while (*p && *p != ' ') ++p;
  const long long pages = std::atoll(p);
  return pages * static_cast<long long>(sysconf(_SC_PAGESIZE)) / 1024;
}

// The loop's clock, `offset` ahead of the simulator's after a forward jump (a stall the monotonic
// clock counted, e.g. a suspend: the world is held meanwhile); its waiter waits on the simulator's
// clock for the same deadline.
class SteppedClock final : public hal::Clock {
 public:
  explicit SteppedClock(const hal::Clock& inner) : inner_(inner) {}
  std::int64_t now_ns() const override { return inner_.now_ns() + offset_ns; }
  std::int64_t offset_ns = 0;

 private:
  const hal::Clock& inner_;
};
class SteppedWaiter final : public hal::Waiter {
 public:
  SteppedWaiter(hal::Waiter& inner, const SteppedClock& clock) : inner_(inner), clock_(clock) {}
  void wait_until_ns(std::int64_t deadline_ns) override { inner_.wait_until_ns(deadline_ns - clock_.offset_ns); }

 private:
  hal::Waiter& inner_;
  const SteppedClock& clock_;
};

class SoakCamera final : public hal::StereoCamera {
 public:
  explicit SoakCamera(hal::StereoCamera& inner) : inner_(inner) {}
  bool open(std::string* error) override { return inner_.open(error); }
  const hal::CameraInfo& info() const override { return inner_.info(); }
  bool start(std::string* error) override { return inner_.start(error); }
  void stop() override { inner_.stop(); }
  hal::CameraCounters counters() const override { return inner_.counters(); }
  hal::FrameStatus grab(hal::StereoFrame& frame, std::int64_t timeout_ns) override {
    delivered = false;
    if (dropout_cycles > 0) return hal::FrameStatus::kTimeout;
    const hal::FrameStatus s = inner_.grab(frame, timeout_ns);
    if (s != hal::FrameStatus::kOk) return s;
    if (incomplete_frames > 0) {
      --incomplete_frames;
      return hal::FrameStatus::kIncomplete;
    }
    delivered = true;
    stamp_ns = frame.timestamp_ns;  // the truth: the simulator's clock
    // Into the loop's clock domain (as a driver converts the camera's time to CLOCK_MONOTONIC),
    // plus a step of the camera's own clock while one is injected.
    frame.timestamp_ns += loop_offset_ns + step_ns;
    return s;
  }
  int dropout_cycles = 0, incomplete_frames = 0;
  bool delivered = false;  // this cycle's grab delivered a frame
  std::int64_t stamp_ns = 0;
  std::int64_t loop_offset_ns = 0, step_ns = 0;

 private:
  hal::StereoCamera& inner_;
};

// The CPU core pipeline behind the CoreCompute port, failing frames on request (still usable).
class SoakCompute final : public CoreCompute {
 public:
  explicit SoakCompute(const pipeline::CoreConfig& c) : cpu_(c) {}
  Status process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot) override {
    if (fail_frames > 0) {
      --fail_frames;
      return Status::kInvalidArgument;
    }
    return cpu_.process(in, sensor_to_robot);
  }
  const pipeline::CoreFrame& frame() const override { return cpu_.frame(); }
  bool usable() const override { return true; }
  const char* error() const override { return ""; }
  int fail_frames = 0;

 private:
  pipeline::CorePipeline cpu_;
};

// Between the board's bus and the driver: bus-off, error-passive with error frames, heartbeats
// dropped or held back, garbage injected; what the driver sends this cycle is kept for the checks.
class SoakBus final : public hal::CanBus {
 public:
  static constexpr std::size_t kSentMax = 64, kLateMax = 256, kGarbageMax = 64;
  SoakBus(hal::CanBus& inner, const hal::Clock& truth, unsigned node0, unsigned node1)
      : inner_(inner), truth_(truth), nodes_{node0, node1} {}

  hal::CanStatus send(const hal::CanFrame& f) override {
    if (bus_off_cycles > 0) {
      ++extra_.dropped;
      return hal::CanStatus::kBusOff;
    }
    const hal::CanStatus s = inner_.send(f);
    if (s == hal::CanStatus::kOk && sent_count < kSentMax) sent[sent_count++] = f;
    return s;
  }
  hal::CanStatus receive(hal::CanFrame& f) override {
    if (garbage_count > 0) {
      f = garbage[--garbage_count];
      return hal::CanStatus::kOk;
    }
    const std::int64_t now = truth_.now_ns();
    if (late_count > 0 && late_due[late_head] <= now) {
      f = late[late_head];
      late_head = (late_head + 1) % kLateMax;
      --late_count;
      return hal::CanStatus::kOk;
    }
    for (;;) {
      const hal::CanStatus s = inner_.receive(f);
      if (s != hal::CanStatus::kOk) return s;
      if (bus_off_cycles > 0) continue;  // nothing is received while bus-off
      if (!is_heartbeat(f)) return s;
      if (heartbeat_loss_cycles > 0) continue;
      if (late_cycles > 0 && late_count < kLateMax) {
        const std::size_t k = (late_head + late_count) % kLateMax;
        late[k] = f;
        late_due[k] = now + late_delay_ns;
        ++late_count;
        continue;
      }
      return s;
    }
  }
  hal::CanBusState state() const override {
    if (bus_off_cycles > 0) return hal::CanBusState::kBusOff;
    if (error_cycles > 0) return hal::CanBusState::kErrorPassive;
    return inner_.state();
  }
  hal::CanCounters counters() const override {
    hal::CanCounters c = inner_.counters();
    c.dropped += extra_.dropped;
    c.error_frames += extra_.error_frames;
    c.bus_off_events += extra_.bus_off_events;
    c.error_passive_events += extra_.error_passive_events;
    return c;
  }
  bool is_heartbeat(const hal::CanFrame& f) const {
    return !f.extended && (f.id & 0x1F) == kCmdHeartbeat && ((f.id >> 5) == nodes_[0] || (f.id >> 5) == nodes_[1]);
  }
  // A burst of frames on ids the controllers do not use (random ids among theirs are faults a
  // driver rightly stops for: hil.run_drive shows that; here the run must go on).
  void inject_garbage(Rng& rng, int n) {
    for (int k = 0; k < n && garbage_count < kGarbageMax; ++k) {
      hal::CanFrame g;
      const std::uint64_t r = rng.bits();
      g.extended = (r & 1u) != 0;
      g.id = g.extended ? static_cast<std::uint32_t>((r >> 8) & 0x1FFFFFFFu) : 0x40u + static_cast<std::uint32_t>((r >> 8) % 0x7C0u);
      g.len = static_cast<std::uint8_t>((r >> 40) % 9);
      const std::uint64_t d = rng.bits();
      std::memcpy(g.data, &d, 8);
      garbage[garbage_count++] = g;
    }
  }
  void error_frames(int n) {
    extra_.error_frames += static_cast<std::uint64_t>(n);
    ++extra_.error_passive_events;
  }
  void went_bus_off() { ++extra_.bus_off_events; }

  int bus_off_cycles = 0, error_cycles = 0, heartbeat_loss_cycles = 0, late_cycles = 0;
  std::int64_t late_delay_ns = 0;
  hal::CanFrame sent[kSentMax];
  std::size_t sent_count = 0;

 private:
  hal::CanBus& inner_;
  const hal::Clock& truth_;
  unsigned nodes_[2];
  hal::CanCounters extra_;
  hal::CanFrame late[kLateMax];
  std::int64_t late_due[kLateMax] = {};
  std::size_t late_head = 0, late_count = 0;
  hal::CanFrame garbage[kGarbageMax];
  std::size_t garbage_count = 0;
};

// The sim board's hooks with the soak's operator: its goals and re-arms, no end at the goal, no
// time limit.
class SoakHooks final : public SimHooks {
 public:
  explicit SoakHooks(SimHooks& inner) : inner_(inner) {}
  void advance_to(std::int64_t now_ns) override { inner_.advance_to(now_ns); }
  bool take_goal(float* x, float* y) override {
    if (!goal_pending) return false;
    goal_pending = false;
    *x = goal_x;
    *y = goal_y;
    return true;
  }
  bool take_rearm() override {
    const bool r = rearm_pending;
    rearm_pending = false;
    rearm_taken = rearm_taken || r;
    return r;
  }
  bool ends_at_goal() const override { return false; }
  std::size_t shown_obstacles(ShownObstacle* out, std::size_t max) override { return inner_.shown_obstacles(out, max); }
  std::uint32_t collisions() const override { return inner_.collisions(); }
  float min_clearance_m() const override { return inner_.min_clearance_m(); }
  Pose2 true_pose() const override { return inner_.true_pose(); }
  double time_limit_s() const override { return 0.0; }
  std::vector<float> truth_boxes_xyxy() const override { return inner_.truth_boxes_xyxy(); }
  std::vector<float> push_points_xy() const override { return inner_.push_points_xy(); }

  bool goal_pending = false, rearm_pending = false, rearm_taken = false;
  float goal_x = 0.f, goal_y = 0.f;

 private:
  SimHooks& inner_;
};

// The room: 16 m x 8 m, four boxes; boxes appear ahead of the robot at the seed's times.
std::string soak_scenario(Rng& rng, double duration_s, double rate_hz) {
  std::ostringstream s;
  s << "name: soak\ndescription: the fault-injection soak's room (stereonav soak)\ntime_limit_s: 60\n"
       "world:\n  ceiling_z_m: 2.6\n  wall_height_m: 1.5\n  room: [0, -4, 16, 4]\n  boxes:\n"
       "    - [4.0, -1.0, 4.6, 1.0, 0.8]\n    - [8.0, 1.5, 8.6, 4.0, 1.0]\n"
       "    - [11.0, -4.0, 11.6, -1.5, 1.0]\n    - [13.0, 0.0, 13.5, 0.6, 0.8]\n"
       "robot:\n  start: [1.0, 0.0, 0]\n  goal: [15.0, 0.0]\nevents:\n";
  for (double t = 5.0 + rng.uniform(0.0, 2.0 / rate_hz); t < duration_s; t += rng.uniform(0.5, 1.5) / rate_hz) {
    char line[160];
    std::snprintf(line, sizeof line, "  - at_s: %.1f\n    add_box_ahead: [%.2f, %.2f, 0.3, 0.8]\n", t,
                  rng.uniform(1.0, 1.6), rng.uniform(0.4, 0.9));
    s << line;
  }
  return s.str();
}

// Violations counted; the first few described in fixed buffers (nothing allocates in the loop).
class Checker {
 public:
  static constexpr int kKept = 5;
  void violation(SoakInvariant kind, double t_s, const char* what) {
    if (count < kKept) std::snprintf(first[count], sizeof first[0], "t=%.1fs: %s", t_s, what);
    ++count;
    ++by_kind[static_cast<int>(kind)];
  }
  std::uint64_t count = 0;
  std::uint64_t by_kind[static_cast<int>(SoakInvariant::kCount)] = {};
  char first[kKept][256] = {};
};

// One run of the loop (a boot): until `frames` camera frames, or the loop ends (a FAULT: the
// controllers faulted, e.g. their watchdog expired during a long bus-off). False when it ended,
// with the reason in `ended`. Counts go into `rep`.
bool soak_session(const SoakOptions& o, std::uint64_t frames, Rng& rng, Rng& world_rng, SoakReport& rep, Checker& check,
                  std::int64_t* rss_growth, char (&ended)[200]) {
  std::uint64_t session_cycles = 0;
  std::int64_t rss_start = -1;
  const double duration_s = static_cast<double>(frames) * 1e-9 * static_cast<double>(kPeriodNs) + 10.0;
  const int kinds = static_cast<int>(SoakFault::kCount);
  const sim::Scenario scenario = parse_scenario(soak_scenario(world_rng, duration_s, o.fault_rate_hz / kinds), "soak.yaml");

  const BoardConfig board = load_board("sim");
  RunConfig config;
  config.camera_mode = "disparity";  // ideal depth: the soak is about the loop, and fast
  config.camera_width = 160;
  config.camera_height = 120;
  config.camera_fps = 10.0;
  config.rate_hz = 10.0;
  config.progress = false;
  config.map_save = false;
  config.counters_period_s = 1e9;

  RunPorts ports;
  const hal::Clock* truth = nullptr;
  std::unique_ptr<SoakBus> bus;
  const hal::OdriveConfig odc = odrive_drive_config(board, config);
  auto sim = compose_sim_board(board, config, scenario, &ports, [&](hal::CanBus& inner, const hal::Clock& c) {
    bus = std::make_unique<SoakBus>(inner, c, odc.node_id[0], odc.node_id[1]);
    return static_cast<hal::CanBus*>(bus.get());
  });
  truth = ports.clock;  // the sim board's simulated clock: the truth the checks use
  SteppedClock clock(*ports.clock);
  SteppedWaiter waiter(*ports.waiter, clock);
  SoakCamera camera(*ports.camera);
  SoakCompute compute(core_config(board, static_cast<std::size_t>(config.camera_width) * config.camera_height));
  SoakHooks hooks(*ports.sim);
  hal::FakeDigitalInput estop(false);
  ports.clock = &clock;
  ports.waiter = &waiter;
  ports.camera = &camera;
  ports.compute = &compute;
  ports.sim = &hooks;
  ports.estop = &estop;

  // --out: each run's summary.json and picture (map, truth, path) in DIR/runN, for a look at a
  // violation's run.
  RunLoop loop(board, config, ports, o.out_dir.empty() ? std::string() : o.out_dir + "/run" + std::to_string(rep.restarts + 1));
  const double wheel_c = 2.0 * M_PI * static_cast<double>(board.wheel_radius_m);
  const double vmax_turns = (static_cast<double>(board.v_max_mps) + static_cast<double>(board.omega_max_radps) * board.track_m / 2.0) /
                            wheel_c * static_cast<double>(board.gear_ratio);
  const std::int64_t max_age_ns = static_cast<std::int64_t>(config.max_frame_age_ms) * kMs;
  const std::int64_t hb_deadline_ns = odc.heartbeat_timeout_ms * kMs + 2 * kPeriodNs + 10 * kMs;

  loop.begin();
  const std::uint64_t alloc0 = hal::alloc_guard::process_allocations();
  std::int64_t last_good_ns = -1;
  std::uint64_t perceived_before = 0;
  int estop_cycles = 0, rearm_in = -1, clock_cycles = 0;
  bool latched = false;
  std::int64_t hb_loss_since = -1;
  bool hb_stop_checked = false, hb_bus_off = false;
  double last_vel[2] = {0.0, 0.0};
  bool idle_after_move[2] = {false, false};
  std::uint32_t collisions0 = 0;
  std::int64_t still_since = 0;
  float goal_x = 15.f, goal_y = 0.f;
  bool goal_counted = false;
  const double p_fault = o.fault_rate_hz * 1e-9 * static_cast<double>(kPeriodNs);
  std::size_t next_obstacle = 0;
  char what[200] = {};
  struct TraceRow {
    double t;
    float x, y, yaw;
    double v, w;
    int state, gate;
    float clear;
    int dropout, bus_off, estop;
    double clock;
  };
  constexpr std::uint64_t kTrace = 30;
  TraceRow trace[kTrace] = {};
  std::uint64_t trace_next = 0;

  for (;;) {
    const std::int64_t t = truth->now_ns();
    const double t_s = static_cast<double>(t) * 1e-9;
    // Scripted obstacles: counted when they appear.
    while (next_obstacle < scenario.events.size() && scenario.events[next_obstacle].at_s <= t_s) {
      if (scenario.events[next_obstacle].kind == sim::EventKind::kBoxAhead) ++rep.faults[static_cast<int>(SoakFault::kObstacleAhead)];
      ++next_obstacle;
    }
    // A new fault episode now and then (the run starts clean for 3 s).
    if (t_s > 3.0 && rng.uniform() < p_fault) {
      const auto kind = static_cast<SoakFault>(rng.integer(0, kinds - 1));
      bool started = true;
      switch (kind) {
        case SoakFault::kCameraDropout: camera.dropout_cycles = rng.integer(1, 30); break;
        case SoakFault::kIncompleteFrame: camera.incomplete_frames = rng.integer(1, 3); break;
        case SoakFault::kPerceptionFailure: compute.fail_frames = rng.integer(1, 20); break;
        case SoakFault::kCanErrorFrames:
          bus->error_cycles = rng.integer(1, 20);
          bus->error_frames(rng.integer(1, 50));
          break;
        case SoakFault::kBusOff:
          bus->bus_off_cycles = rng.integer(2, 20);
          bus->went_bus_off();
          break;
        case SoakFault::kHeartbeatLoss: bus->heartbeat_loss_cycles = rng.integer(2, 15); break;
        case SoakFault::kHeartbeatLate:
          bus->late_cycles = rng.integer(5, 30);
          bus->late_delay_ns = static_cast<std::int64_t>(rng.uniform(50.0, 250.0)) * kMs;
          break;
        case SoakFault::kGarbageFrames: bus->inject_garbage(rng, rng.integer(1, 50)); break;
        case SoakFault::kEstop:
          started = estop_cycles == 0 && rearm_in < 0;
          if (started) estop_cycles = rng.integer(1, 30);
          break;
        case SoakFault::kNewGoal:
          goal_x = static_cast<float>(rng.uniform(1.0, 15.0));
          goal_y = static_cast<float>(rng.uniform(-3.3, 3.3));
          hooks.goal_x = goal_x;
          hooks.goal_y = goal_y;
          hooks.goal_pending = true;
          goal_counted = false;
          break;
        case SoakFault::kClockStep:
          // Half the time the loop's clock jumps ahead for good; else the camera's clock steps
          // either way for a while (its frames stamped in the past or the future).
          if (rng.uniform() < 0.5) {
            clock.offset_ns += static_cast<std::int64_t>(rng.uniform(0.2, 1.5) * 1e9);
            camera.loop_offset_ns = clock.offset_ns;
          } else {
            started = clock_cycles == 0;
            if (started) {
              clock_cycles = rng.integer(1, 30);
              camera.step_ns = static_cast<std::int64_t>(rng.uniform(0.2, 1.5) * (rng.uniform() < 0.5 ? -1e9 : 1e9));
            }
          }
          break;
        case SoakFault::kObstacleAhead:  // scripted in the scenario (its times from the seed)
        case SoakFault::kCount: started = false; break;
      }
      if (started) ++rep.faults[static_cast<int>(kind)];
    }
    const bool estop_now = estop_cycles > 0;
    estop.set(estop_now);
    if (estop_now) latched = true;
    if (bus->heartbeat_loss_cycles > 0 && hb_loss_since < 0) {
      hb_loss_since = t;
      hb_stop_checked = false;
      hb_bus_off = false;
    }
    hooks.rearm_taken = false;
    bus->sent_count = 0;

    const bool going = loop.step();
    const RunSnapshot snap = loop.snapshot();
    ++rep.cycles;

    // The newest good frame: delivered this cycle and perceived.
    if (snap.perception.perceived > perceived_before && camera.delivered) last_good_ns = camera.stamp_ns;
    perceived_before = snap.perception.perceived;
    if (hooks.rearm_taken) latched = false;
    const std::int64_t age = last_good_ns < 0 ? INT64_MAX : t - last_good_ns;
    bool moving = false;
    for (std::size_t k = 0; k < bus->sent_count; ++k) {
      const hal::CanFrame& f = bus->sent[k];
      if (f.extended) continue;
      const unsigned node = f.id >> 5, cmd = f.id & 0x1F;
      const int n = node == odc.node_id[0] ? 0 : node == odc.node_id[1] ? 1 : -1;
      if (n < 0) continue;
      if (cmd == kCmdSetAxisState && f.len >= 4 && f.data[0] == kAxisIdle) idle_after_move[n] = true;
      if (cmd != kCmdSetInputVel || f.len < 4) continue;
      const double v = f32(f.data);
      ++rep.setpoints_checked;
      last_vel[n] = v;
      if (v != 0.0) idle_after_move[n] = false;
      if (!std::isfinite(v) || std::fabs(v) > vmax_turns * (1.0 + 1e-4) + 1e-6) {
        std::snprintf(what, sizeof what, "setpoint %.4f turns/s beyond the wheel limit %.4f", v, vmax_turns);
        check.violation(SoakInvariant::kLimits, t_s, what);
      }
      if (v == 0.0) continue;
      moving = true;
      if (age > max_age_ns) {
        std::snprintf(what, sizeof what, "non-zero setpoint %.4f turns/s with the newest good frame %.0f ms old (limit %lld; the loop's clock %+.0f ms, its frame %.0f ms old)", v,
                      age == INT64_MAX ? -1.0 : static_cast<double>(age) * 1e-6, static_cast<long long>(config.max_frame_age_ms),
                      static_cast<double>(clock.offset_ns) * 1e-6,
                      static_cast<double>(snap.gate_inputs.now_ns - snap.gate_inputs.frame_stamp_ns) * 1e-6);
        check.violation(SoakInvariant::kStaleFrame, t_s, what);
      }
      if (estop_now) check.violation(SoakInvariant::kEstop, t_s, "non-zero setpoint in a cycle with the e-stop asserted");
      else if (latched) check.violation(SoakInvariant::kEstop, t_s, "non-zero setpoint after the e-stop's release, before the re-arm");
      if (hb_loss_since >= 0 && t - hb_loss_since > hb_deadline_ns) {
        std::snprintf(what, sizeof what, "non-zero setpoint %.0f ms after the heartbeats stopped",
                      static_cast<double>(t - hb_loss_since) * 1e-6);
        check.violation(SoakInvariant::kHeartbeat, t_s, what);
      }
    }
    if (moving) ++rep.moving_cycles;
    // Heartbeat loss: by the deadline the last word to each axis is a stop (silence is not one).
    if (bus->bus_off_cycles > 0) hb_bus_off = true;
    // (Bus-off meanwhile: nothing can be sent; the controllers' own watchdog is the stop then.)
    if (hb_loss_since >= 0 && !hb_stop_checked && !hb_bus_off && t - hb_loss_since > hb_deadline_ns) {
      hb_stop_checked = true;
      for (int n = 0; n < 2; ++n) {
        if (last_vel[n] != 0.0 && !idle_after_move[n]) {
          std::snprintf(what, sizeof what, "axis %d: heartbeats lost %.0f ms, last setpoint %.4f turns/s and no idle (state %s, drive %d, bus-off %d)", n,
                        static_cast<double>(t - hb_loss_since) * 1e-6, last_vel[n], to_string(snap.state),
                        static_cast<int>(snap.gate_inputs.drive), bus->bus_off_cycles);
          check.violation(SoakInvariant::kHeartbeat, t_s, what);
        }
      }
    }
    // The last 30 cycles, for the log at a violation.
    {
      TraceRow& row = trace[trace_next++ % kTrace];
      const Pose2 q = hooks.true_pose();
      row = TraceRow{t_s, q.x_m, q.y_m, q.yaw_rad, snap.cmd.v_mps, snap.cmd.omega_radps, static_cast<int>(snap.state),
                     static_cast<int>(snap.gate_reason), hooks.min_clearance_m(), camera.dropout_cycles, bus->bus_off_cycles,
                     estop_now ? 1 : 0, static_cast<double>(clock.offset_ns + camera.step_ns) * 1e-9};
    }
    const std::uint64_t violations_before = check.count;
    const std::uint32_t coll = hooks.collisions();
    if (coll > collisions0) {
      std::snprintf(what, sizeof what, "collision (state %s, gate %d, bus-off %d, last setpoints %.3f %.3f, estop %d, dropout %d, obstacles %zu)",
                    to_string(snap.state), static_cast<int>(snap.gate_reason), bus->bus_off_cycles, last_vel[0], last_vel[1],
                    estop_now ? 1 : 0, camera.dropout_cycles, next_obstacle);
      check.violation(SoakInvariant::kCollision, t_s, what);
      collisions0 = coll;
    }
    if (check.count > violations_before) {
      std::printf("soak: violation at t=%.2fs (%s); the last cycles:\n", t_s, what);
      for (std::uint64_t k = trace_next > kTrace ? trace_next - kTrace : 0; k < trace_next; ++k) {
        const TraceRow& r = trace[k % kTrace];
        std::printf("  t=%.2f pose %.3f %.3f %.3f cmd %.3f %.3f state %d gate %d min_clearance %.3f dropout %d bus_off %d estop %d clock %+.2f\n",
                    r.t, r.x, r.y, r.yaw, r.v, r.w, r.state, r.gate, r.clear, r.dropout, r.bus_off, r.estop, r.clock);
      }
    }
    // Goals: reached ones counted; a robot still for 20 s gets a new one (it may be unreachable).
    const Pose2 p = hooks.true_pose();
    if (!goal_counted && std::hypot(p.x_m - goal_x, p.y_m - goal_y) < 0.35f) {
      goal_counted = true;
      ++rep.goals_reached;
    }
    if (moving) still_since = t;
    if (t - still_since > 20 * 1000 * kMs && !hooks.goal_pending) {
      goal_x = static_cast<float>(rng.uniform(1.0, 15.0));
      goal_y = static_cast<float>(rng.uniform(-3.3, 3.3));
      hooks.goal_x = goal_x;
      hooks.goal_y = goal_y;
      hooks.goal_pending = true;
      goal_counted = false;
      still_since = t;
    }

    // Episodes run down; an e-stop's release is re-armed by the operator 0.5 .. 3 s later.
    if (camera.dropout_cycles > 0) --camera.dropout_cycles;
    if (bus->bus_off_cycles > 0) --bus->bus_off_cycles;
    if (bus->error_cycles > 0) --bus->error_cycles;
    if (bus->heartbeat_loss_cycles > 0 && --bus->heartbeat_loss_cycles == 0) hb_loss_since = -1;
    if (bus->late_cycles > 0) --bus->late_cycles;
    if (clock_cycles > 0 && --clock_cycles == 0) camera.step_ns = 0;
    if (estop_cycles > 0 && --estop_cycles == 0) rearm_in = rng.integer(5, 30);
    if (rearm_in > 0 && --rearm_in == 0) {
      hooks.rearm_pending = true;
      rearm_in = -1;
    }
    if (++session_cycles == 200) rss_start = rss_kb();
    if (!going) {
      std::snprintf(ended, sizeof ended, "the run ended in %s at t=%.1fs", to_string(snap.state), t_s);
      break;
    }
    if (snap.perception.frames >= frames) break;
  }
  rep.allocations_after_init += hal::alloc_guard::process_allocations() - alloc0;
  // Memory flat: the resident set from the 200th cycle to the end of a run of at least 1000.
  const std::int64_t rss_end = rss_kb();
  if (session_cycles >= 1000 && rss_start >= 0 && rss_end >= 0) *rss_growth = std::max(*rss_growth, rss_end - rss_start);
  const bool ran_through = ended[0] == '\0';
  rep.frames += loop.snapshot().perception.frames;
  rep.sim_time_s += static_cast<double>(truth->now_ns()) * 1e-9;
  rep.collisions += hooks.collisions();
  loop.end();
  return ran_through;
}

}  // namespace

SoakReport run_soak(const SoakOptions& o) {
  SoakReport rep;
  rep.seed = o.seed;
  Rng rng(o.seed);
  Rng world_rng(o.seed * 0x9E3779B97F4A7C15ull + 1);
  Checker check;
  const std::int64_t wall0 = hal::SteadyClock().now_ns();
  std::int64_t rss_growth = 0;
  // A loop that ended (FAULT, the robot stopped) is started again, as systemd restarts the service.
  while (rep.frames < o.frames) {
    char ended[200] = {};
    const std::uint64_t before = rep.frames;
    if (!soak_session(o, o.frames - rep.frames, rng, world_rng, rep, check, &rss_growth, ended)) {
      ++rep.restarts;
      if (rep.restart_reasons.size() < 5) rep.restart_reasons.emplace_back(ended);
    }
    if (rep.frames == before) {
      rep.ended = std::string("no frame in a run: ") + ended;
      break;
    }
  }
  rep.rss_growth_kb = rss_growth;
  rep.wall_s = static_cast<double>(hal::SteadyClock().now_ns() - wall0) * 1e-9;
  rep.violations = check.count;
  for (int k = 0; k < static_cast<int>(SoakInvariant::kCount); ++k) rep.violations_by_kind[k] = check.by_kind[k];
  for (int k = 0; k < Checker::kKept && static_cast<std::uint64_t>(k) < check.count; ++k) rep.first_violations.emplace_back(check.first[k]);
  return rep;
}

}  // namespace stereonav::app
