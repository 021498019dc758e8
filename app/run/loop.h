// `stereonav run`: the firmware's main loop, board-agnostic. A composition root (compose_*.cpp)
// builds the ports from the board data; RunLoop sizes every buffer in its constructor, then runs
// the fixed-rate control loop on the injected clock through the explicit state machine
//   INIT -> WAIT_CAMERA -> WAIT_CONTROLLERS -> RUNNING <-> HOLD -> FAULT
// (docs/app.md). Nothing in cycle() allocates; the allocation guard counts what does.
#pragma once

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "out/record_topics.h"
#include "run/config.h"
#include "run/outputs.h"
#include "run/reaction.h"
#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/algo/control/diff_drive_kinematics.h"
#include "stereonav/algo/control/setpoint_gate.h"
#include "stereonav/algo/control/wheel_odometry.h"
#include "stereonav/algo/map/occupancy_grid.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/algo/plan/navigator.h"
#include "stereonav/hal/camera.h"
#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/gpio.h"
#include "stereonav/hal/wheel_drive.h"
#include "stereonav/stereo/calibration.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav::app {

enum class RunState : std::uint8_t { kInit, kWaitCamera, kWaitControllers, kRunning, kHold, kFault };
const char* to_string(RunState s);

struct StateChange {
  double t_s = 0.0;
  RunState from = RunState::kInit, to = RunState::kInit;
  char reason[120] = {};
};

// Where the robot is (map frame) and how fast it goes. Real boards: wheel odometry; the sim board:
// the simulator's localisation (its true pose), see docs/simulator.md.
class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual Pose2 pose() const = 0;
  virtual Twist2 twist() const = 0;
};

// What only the simulator board has: moving the world to the loop's time, scripted goals and
// re-arms, truth for the summary. Real boards pass none.
class SimHooks {
 public:
  virtual ~SimHooks() = default;
  virtual void advance_to(std::int64_t now_ns) = 0;  // world, events, controllers, body
  virtual bool take_goal(float* x_m, float* y_m) = 0;  // a scripted new goal since the last call
  virtual bool take_rearm() = 0;                        // a scripted e-stop re-arm
  // A replayed run's operator inputs (goals, re-arms, cancels), one at a time in the order the
  // recorded loop took them (`stereonav replay`); the simulator has none.
  virtual bool take_input(ReplayEvent* /*e*/) { return false; }
  // A replay of a run with the perception worker: whether the recorded cycle integrated the
  // worker's frame (run/perception.h, emulated on the control thread).
  virtual bool worker_result_due() { return false; }
  // The run ends when the goal (or the closest reachable point) is reached: the simulator's runs.
  // A replay of a real board's run goes on as the robot did.
  virtual bool ends_at_goal() const { return true; }
  // The boxes the frame just grabbed shows that may appear in the way (reaction time,
  // run/reaction.h), at most `max`; the simulator knows, a replay does not. Never allocates.
  virtual std::size_t shown_obstacles(ShownObstacle* /*out*/, std::size_t /*max*/) { return 0; }
  virtual std::uint32_t collisions() const = 0;
  virtual float min_clearance_m() const = 0;
  virtual Pose2 true_pose() const = 0;
  virtual double time_limit_s() const = 0;
  // Truth for the picture: the boxes now, as x_min, y_min, x_max, y_max (output time: allocates).
  virtual std::vector<float> truth_boxes_xyxy() const = 0;
  // Pushes so far, for the picture: x, y where each happened.
  virtual std::vector<float> push_points_xy() const = 0;
  // Map quality (summary.json map_quality): the map's lattice and the usable range once at init
  // (allocates), each perceived frame (no allocation), the score of the final map. Default: none.
  virtual void track_map(const map::GridGeometry& /*lattice*/, float /*usable_range_m*/) {}
  virtual void frame_perceived() {}
  virtual bool score_map(const map::StateGrid& /*map*/, MapQualityReport* /*out*/) const { return false; }
};

// The core pipeline (filter, voxels, floor, obstacles) as the loop calls it: the GPU's behind this
// interface (compute: cuda), or a test's. The CPU pipeline (algo's CorePipeline) is the fallback.
// A disparity image in pixels (float, `stride` elements between row starts), the left rectified
// optical frame: what the GPU's fused reprojection takes.
struct DisparityView {
  const float* pixels = nullptr;
  std::size_t stride = 0;
  std::uint32_t width = 0, height = 0;
};

class CoreCompute {
 public:
  virtual ~CoreCompute() = default;
  virtual Status process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot) = 0;
  // Optional: disparity straight in (reprojection fused on the device). When false the loop
  // reprojects on the CPU and calls process().
  virtual bool takes_disparity() const { return false; }
  virtual Status process_disparity(const DisparityView& /*d*/, const cloud::ReprojectParams& /*params*/,
                                   const cloud::RigidTransform& /*sensor_to_robot*/) {
    return Status::kInvalidArgument;
  }
  virtual const pipeline::CoreFrame& frame() const = 0;
  // False once the device failed for good (a CUDA fault): the loop switches to the CPU pipeline.
  virtual bool usable() const = 0;
  virtual const char* error() const = 0;  // why not usable; "" otherwise
};

inline stereo::StereoPipelineConfig default_stereo_config() {
  stereo::StereoPipelineConfig c;
  c.matcher.kind = stereo::MatcherKind::kFixedBm;
  c.min_depth_m = 0.1f;
  c.max_depth_m = 20.f;
  return c;
}

class CanTap;  // run/can_tap.h

struct RunPorts {
  hal::Clock* clock = nullptr;
  bool simulated_time = false;        // true: `clock` is the simulator's, moved only by `waiter`
  // How the cycle waits for its next deadline on `clock`. Null: sleep on CLOCK_MONOTONIC (a stop
  // signal ends the sleep); the sim board passes a FakeClockWaiter on its simulated clock.
  hal::Waiter* waiter = nullptr;
  hal::StereoCamera* camera = nullptr;
  hal::WheelDrive* drive = nullptr;
  hal::CanBus* bus = nullptr;         // for its state and counters; may be null
  CanTap* can_tap = nullptr;     // between bus and drive (the recording's /can); may be null
  hal::DigitalInput* estop = nullptr;  // null: no e-stop line
  hal::DigitalOutput* status_led = nullptr;  // null: no status LED (run_state.h status_led_on)
  PoseSource* pose = nullptr;          // null: wheel odometry from the drive's feedback
  SimHooks* sim = nullptr;
  // Tests: the core pipeline to run instead of the configured one (the CPU pipeline stays its
  // fallback). Null: `compute:` decides.
  CoreCompute* compute = nullptr;
  // Tests: the system calls of `realtime:` (null: the kernel's, run/realtime.h).
  class RealtimeOs* realtime_os = nullptr;
  // The map's extent when the config gives none (the scenario's; real boards: 40 m square at 0).
  float map_min_x_m = -20.f, map_min_y_m = -20.f, map_max_x_m = 20.f, map_max_y_m = 20.f;
  float start_x_m = 0.f, start_y_m = 0.f, start_yaw_rad = 0.f;  // odometry origin in the map frame
  bool has_goal = false;  // the scenario's goal (the config's and --goal's take precedence)
  float goal_x_m = 0.f, goal_y_m = 0.f;
  cloud::ReprojectParams reproject;  // the rectified camera model (disparity cameras: disparity -> cloud)
  // Stereo-pair cameras: their calibration; the stereo front end (rectify, match, reproject) runs.
  bool has_calibration = false;
  stereo::StereoCalibration calibration;
  // Its settings (matcher, depth limits); the composition root may change them. Default: fixed-bm,
  // the allocation-free matcher (OpenCV's bm/sgbm allocate in every compute(), docs/stereo.md).
  stereo::StereoPipelineConfig stereo = default_stereo_config();
  std::string board_name, scenario_name;
};

// Frames that reached the loop and why some were not used. A frame counts as perceived (fresh for
// the gate, map_ok) only when every step succeeded; each failure is counted by its step.
struct PerceptionCounters {
  std::uint64_t frames = 0;                 // grabbed complete (the summary's `frames`)
  std::uint64_t perceived = 0;              // perceived and integrated: the gate saw them
  std::uint64_t failed = 0;                 // the sum of the failures below
  std::uint64_t failed_stereo = 0;          // stereo front end (rectify / match / reproject)
  std::uint64_t failed_reprojection = 0;    // disparity -> cloud
  std::uint64_t failed_pipeline = 0;        // core pipeline: invalid argument / device fault
  std::uint64_t failed_integrate = 0;       // occupancy grid integrate / states
  std::uint64_t future_stamps = 0;          // stamped beyond the gate's future tolerance: ignored
  std::uint64_t compute_fallbacks = 0;      // the GPU pipeline died and the CPU took over
  std::uint64_t disparity_on_device = 0;    // disparity frames given to the compute's disparity entry
  std::uint64_t skipped = 0;                // worker mode: grabbed, then replaced by a newer frame before the worker was free
};

// Results of the control path that were refused or limited, counted (none stops the loop).
struct ControlCounters {
  std::uint64_t odometry_rejected = 0;   // encoder samples the odometry refused (non-finite, jump, time)
  std::uint64_t setpoints_refused = 0;   // a twist the kinematics could not convert: zero sent instead
  std::uint64_t setpoints_scaled = 0;    // axis speeds scaled down to the axis limit
  std::uint64_t goals_refused = 0;       // goal socket / file text that is no command
  std::uint64_t led_write_failures = 0;  // status LED writes the line refused (never a stop)
};

// What a test sees between cycles.
struct RunSnapshot {
  RunState state = RunState::kInit;
  control::StopReason gate_reason = control::StopReason::kStarting;
  control::GateInputs gate_inputs;          // the last cycle's
  Twist2d cmd;                   // the last setpoint sent
  bool estop_latched = false;
  bool on_cpu_fallback = false;             // the configured compute failed; the CPU runs
  PerceptionCounters perception;
  ControlCounters control;
  std::uint64_t cycles = 0, setpoints = 0;
};

struct RunResult {
  int exit_code = 0;
  bool reached = false;
  std::string reason;  // why the run ended (or why the goal was not reached)
};

class RunLoop {
 public:
  // Init: validates the combined settings (ConfigFileError), sizes every buffer, loads a recorded map.
  RunLoop(const BoardConfig& board, const RunConfig& config, const RunPorts& ports, const std::string& out_dir);
  ~RunLoop();

  // Runs until the goal is reached (sim), the time limit, FAULT (sim), or a stop signal (SIGINT,
  // SIGTERM, SIGHUP, SIGQUIT). Then stops the robot and writes the outputs (summary.json, map,
  // pictures). run() is begin(), step() until it returns false, end().
  RunResult run();

  // The same in pieces, for tests (simulated time: each step() advances the sim clock one period).
  void begin();
  bool step();  // one cycle and the end checks; false when the run is over (call end())
  RunResult end();
  RunSnapshot snapshot() const;
  // The state transitions so far, in order (a copy: tests and tools, never the loop).
  std::vector<StateChange> state_log() const;
  // Tests: returns once the perception worker has no frame in flight (at once inline).
  void wait_perception_idle();

  // Request a stop from a signal handler (async-signal-safe); 0 withdraws a request (tests).
  static void request_stop(int signal_number);
  // The signals that stop a run the controlled way (installed by begin()).
  static constexpr int kStopSignals[] = {SIGHUP, SIGINT, SIGQUIT, SIGTERM};

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::app
