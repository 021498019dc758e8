// RunLoop in-process on the simulator board's parts: its FakeClock (the loop advances it one
// control period per step), the SimCamera, the real OdriveDrive on the fake CAN network. Wrappers
// let a test break frames (FaultyCamera), fail or kill the core pipeline (FakeCompute), press the
// e-stop (its own FakeDigitalInput) and record what the loop asks of the drive (RecordingDrive).
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "run/compose_sim.h"
#include "run/config.h"
#include "run/log_writer.h"
#include "run/loop.h"
#include "run/scenario_file.h"
#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/hal/fake/fake_gpio.h"

namespace stereonav::app::test {

// A long empty room: the robot drives to a goal 27 m away (about a minute) with nothing in the way.
inline constexpr const char* kLongRoom =
    "name: long-room\ntime_limit_s: 600\nworld:\n  room: [0, -2, 30, 2]\nrobot:\n  start: [1, 0, 0]\n  goal: [28, 0]\n";

class FaultyCamera final : public hal::StereoCamera {
 public:
  explicit FaultyCamera(hal::StereoCamera& inner) : inner_(inner) {}
  bool open(std::string* error) override {
    ++opens;
    if (fail_opens > 0) {  // a camera not there yet: the next fail_opens tries fail
      --fail_opens;
      *error = "no device (test)";
      return false;
    }
    return inner_.open(error);
  }
  const hal::CameraInfo& info() const override { return inner_.info(); }
  bool start(std::string* error) override {
    ++starts;
    if (fail_starts > 0) {
      --fail_starts;
      *error = "stream refused (test)";
      return false;
    }
    return inner_.start(error);
  }
  void stop() override { inner_.stop(); }
  hal::CameraCounters counters() const override { return inner_.counters(); }
  hal::FrameStatus grab(hal::StereoFrame& frame, std::int64_t timeout_ns) override {
    if (broken_) {  // the loop's own views back, as it sized them
      frame.left = saved_left_;
      frame.disparity = saved_disparity_;
      broken_ = false;
    }
    const hal::FrameStatus s = inner_.grab(frame, timeout_ns);
    if (s != hal::FrameStatus::kOk) return s;
    if (break_disparity) {  // a frame the reprojection / the stereo front end must refuse (no pixels)
      saved_left_ = frame.left;
      saved_disparity_ = frame.disparity;
      broken_ = true;
      frame.left.width = 0;
      frame.disparity.width = 0;
    }
    frame.timestamp_ns += stamp_shift_ns;
    return s;
  }

  bool break_disparity = false;
  std::int64_t stamp_shift_ns = 0;  // > 0: frames stamped in the future
  int fail_opens = 0, fail_starts = 0;  // how many of the next open() / start() calls fail
  int opens = 0, starts = 0;

 private:
  hal::StereoCamera& inner_;
  hal::ImageView saved_left_, saved_disparity_;
  bool broken_ = false;
};

// The CPU pipeline behind the CoreCompute port, as the GPU would be: it can fail a frame
// (kInvalidArgument, still usable) or die (a device fault: kInvalidArgument and unusable for good).
// With `disparity_entry` it takes disparity frames itself, as the CUDA build's GPU pipeline does
// (reprojecting here on the CPU into its own cloud).
class FakeCompute final : public CoreCompute {
 public:
  FakeCompute() : cpu_(config()), cloud_(320 * 240) {}
  Status process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot) override {
    {
      // hold(): this frame takes until release() (a matcher frame as slow as the test wants).
      std::unique_lock<std::mutex> lock(hold_mu_);
      if (hold_) {
        held_ = true;
        hold_cv_.notify_all();
        hold_cv_.wait(lock, [this] { return !hold_; });
        held_ = false;
      }
    }
    ++calls;
    if (die) dead_ = true;
    if (dead_ || fail) return Status::kInvalidArgument;
    return cpu_.process(in, sensor_to_robot);
  }
  bool takes_disparity() const override { return disparity_entry; }
  Status process_disparity(const DisparityView& d, const cloud::ReprojectParams& params,
                           const cloud::RigidTransform& sensor_to_robot) override {
    ++disparity_calls;
    if (die) dead_ = true;
    if (dead_ || fail) return Status::kInvalidArgument;
    const Status s = cloud::reproject_disparity(d.pixels, d.stride, d.width, d.height, params, cloud_);
    if (s != Status::kOk) return s;
    return cpu_.process(cloud_.view(), sensor_to_robot);
  }
  const pipeline::CoreFrame& frame() const override { return cpu_.frame(); }
  bool usable() const override { return !dead_; }
  const char* error() const override { return dead_ ? "fake device fault" : ""; }

  void hold() {
    std::lock_guard<std::mutex> lock(hold_mu_);
    hold_ = true;
  }
  void release() {
    {
      std::lock_guard<std::mutex> lock(hold_mu_);
      hold_ = false;
    }
    hold_cv_.notify_all();
  }
  // Until a frame is held in process() (false after 30 s: a hang guard, not a timing check).
  bool wait_held() {
    std::unique_lock<std::mutex> lock(hold_mu_);
    return hold_cv_.wait_for(lock, std::chrono::seconds(30), [this] { return held_; });
  }

  bool fail = false, die = false, disparity_entry = false;
  std::atomic<std::uint64_t> calls{0};
  std::uint64_t disparity_calls = 0;

 private:
  static pipeline::CoreConfig config() {
    pipeline::CoreConfig c;
    c.filter.max_range_m = 12.f;
    c.obstacle.ceiling_m = 0.8f;
    c.filter.ceiling_m = 0.8f;
    c.max_input_points = 320 * 240;
    return c;
  }
  bool dead_ = false;
  std::mutex hold_mu_;
  std::condition_variable hold_cv_;
  bool hold_ = false, held_ = false;
  pipeline::CorePipeline cpu_;
  cloud::PointCloud cloud_;
};

// What the loop asked of the drive, in order (capacity reserved: recording allocates nothing).
class RecordingDrive final : public hal::WheelDrive {
 public:
  struct Call {
    char what;  // 'c' command, 's' stop, 'S' start
    double v0, v1;
    hal::DriveState state;  // the drive's state when called
  };
  explicit RecordingDrive(hal::WheelDrive& inner) : inner_(inner) { calls.reserve(1 << 16); }
  void start(std::int64_t now_ns) override {
    note('S', 0.0, 0.0);
    inner_.start(now_ns);
  }
  void poll(std::int64_t now_ns) override { inner_.poll(now_ns); }
  void command(const double vel_turns_s[2], std::int64_t now_ns) override {
    note('c', vel_turns_s[0], vel_turns_s[1]);
    inner_.command(vel_turns_s, now_ns);
  }
  void stop(std::int64_t now_ns) override {
    note('s', 0.0, 0.0);
    inner_.stop(now_ns);
  }
  hal::DriveState state() const override { return inner_.state(); }
  hal::WheelFeedback feedback() const override { return inner_.feedback(); }
  const char* fault_reason() const override { return inner_.fault_reason(); }
  hal::DriveCounters counters() const override { return inner_.counters(); }

  std::vector<Call> calls;

 private:
  void note(char what, double v0, double v1) {
    if (calls.size() < calls.capacity()) calls.push_back({what, v0, v1, inner_.state()});
  }
  hal::WheelDrive& inner_;
};

struct RunRig {
  explicit RunRig(const std::string& scenario_text = kLongRoom) : scenario(parse_scenario(scenario_text, "rig.yaml")) {
    board = load_board("sim");
    config.progress = false;
    // Ideal depth unless a test asks for pairs: these tests are about the loop, and the matcher
    // would make each one several times slower (the scenario suite runs the default, pair mode).
    config.camera_mode = "disparity";
  }

  // Composes the board, swaps in the wrappers, builds the loop and begins the run.
  void start() {
    sim = compose_sim_board(board, config, scenario, &ports);
    camera = std::make_unique<FaultyCamera>(*ports.camera);
    camera->fail_opens = camera_fail_opens;
    camera->fail_starts = camera_fail_starts;
    ports.camera = camera.get();
    drive = std::make_unique<RecordingDrive>(*ports.drive);
    ports.drive = drive.get();
    ports.estop = &estop;
    if (use_led) ports.status_led = &led;
    if (use_fake_compute) ports.compute = &compute;
    loop = std::make_unique<RunLoop>(board, config, ports, out_dir);
    loop->begin();
  }

  // One cycle; false when the run ended.
  // The log thread has written the cycle's lines when it returns (tests read the captured stdout).
  // With the perception worker and sync_worker, it also waits until the worker is through the
  // frame handed to it at the cycle's end: frames are integrated one cycle after their grab.
  bool step() {
    const bool going = loop->step();
    if (sync_worker) loop->wait_perception_idle();
    run_log().flush();
    snap = loop->snapshot();
    return going;
  }
  // Steps until `done` holds (true) or `max_cycles` passed (false).
  bool step_until(const std::function<bool(const RunSnapshot&)>& done, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      if (!step()) return false;
      if (done(snap)) return true;
    }
    return false;
  }
  bool drive_to_running() {
    return step_until([](const RunSnapshot& s) { return s.state == RunState::kRunning && s.cmd.v_mps > 0.1; }, 300);
  }

  BoardConfig board;
  RunConfig config;
  sim::Scenario scenario;
  RunPorts ports;
  std::shared_ptr<SimBoard> sim;
  std::unique_ptr<FaultyCamera> camera;
  std::unique_ptr<RecordingDrive> drive;
  hal::FakeDigitalInput estop{false};
  hal::FakeDigitalOutput led;
  bool use_led = false;
  FakeCompute compute;
  bool use_fake_compute = false;
  bool sync_worker = true;
  int camera_fail_opens = 0, camera_fail_starts = 0;  // a camera not there yet at start
  std::string out_dir;
  std::unique_ptr<RunLoop> loop;
  RunSnapshot snap;
};

}  // namespace stereonav::app::test
