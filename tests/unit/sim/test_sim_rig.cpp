// SimRig: the real OdriveDrive on the rig's in-process CAN network drives the simulated body through
// the SimOdrive to the time advance_to() names; the scenario's events fire at their times (pushes,
// e-stop assert / release / scripted re-arm, goals); on a real bus the wheels follow the driver's
// feedback and the simulated time is paced to the real clock through the injected Waiter (a
// FakeClock + FakeClockWaiter here, so the waits are exact and instant).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/sim/sim_rig.h"

namespace stereonav {
namespace {

constexpr std::int64_t kMs = 1000000;
constexpr double kTwoPi = 6.283185307179586;

sim::SimRigConfig rig_config() {
  sim::SimRigConfig c;
  c.robot.wheel_accel_turns_s2 = 1000.f;  // the SimOdrive's lag is the motor model (as the sim board)
  c.odrive.velocity_time_constant_s = 0.05;
  c.control_period_ns = 100 * kMs;
  return c;
}

// An empty world, start at the origin facing +x.
sim::Scenario open_floor() {
  sim::Scenario s;
  s.name = "open";
  return s;
}

sim::ScenarioEvent event(sim::EventKind kind, double at_s, double until_s = 0.0) {
  sim::ScenarioEvent e;
  e.kind = kind;
  e.at_s = at_s;
  e.until_s = until_s;
  return e;
}

bool estop_asserted(sim::SimRig& rig) {
  bool a = false;
  EXPECT_TRUE(rig.estop().read(&a));
  return a;
}

// A WheelDrive whose feedback the test sets: stands for the driver on a real bus.
class FeedbackDrive final : public hal::WheelDrive {
 public:
  void start(std::int64_t) override {}
  void poll(std::int64_t) override {}
  void command(const double*, std::int64_t) override {}
  void stop(std::int64_t) override {}
  hal::DriveState state() const override { return hal::DriveState::kReady; }
  hal::WheelFeedback feedback() const override { return fb; }
  const char* fault_reason() const override { return ""; }
  hal::DriveCounters counters() const override { return {}; }
  hal::WheelFeedback fb;
};

TEST(SimRig, DriverOnTheFakeBusDrivesTheBodyToTheGivenTime) {
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(rig_config(), open_floor(), real, real_waiter);
  ASSERT_NE(rig.controllers(), nullptr);
  hal::OdriveDrive drive(rig.app_bus(), hal::OdriveConfig{});
  const double zero[2] = {0.0, 0.0}, cmd[2] = {1.0, 1.0};  // turns/s, both wheels forward
  std::int64_t t = 0;
  drive.start(t);
  auto cycle = [&](const double* v) {  // one 20 ms loop cycle, as RunLoop drives the sim board
    t += 20 * kMs;
    rig.clock().set_ns(t);
    rig.advance_to(t);
    drive.poll(t);
    drive.command(v, t);
  };
  for (int i = 0; i < 10; ++i) cycle(zero);
  ASSERT_EQ(drive.state(), hal::DriveState::kReady) << drive.fault_reason();
  EXPECT_FLOAT_EQ(rig.pose().x_m, 0.f);  // zero setpoints: the body stands

  for (int i = 0; i < 100; ++i) cycle(cmd);  // 2 s at 1 turn/s
  EXPECT_NEAR(rig.controllers()->axis(0).vel, 1.0, 1e-3);
  EXPECT_NEAR(rig.controllers()->axis(1).vel, 1.0, 1e-3);
  // 2 s at 2*pi*r per turn, less the controllers' 50 ms lag and the first cycle's wait.
  const double full = 2.0 * kTwoPi * 0.08;
  EXPECT_GT(rig.pose().x_m, full - kTwoPi * 0.08 * 0.1);
  EXPECT_LT(rig.pose().x_m, full);
  EXPECT_NEAR(rig.pose().y_m, 0.f, 1e-4);
  EXPECT_NEAR(rig.twist().v_mps, kTwoPi * 0.08, 1e-3);
  // advance_to() reaches the time it is given, not only whole physics steps: the world stays.
  const float x = rig.pose().x_m;
  rig.advance_to(t + 3 * kMs);
  EXPECT_GT(rig.pose().x_m, x);
  EXPECT_EQ(real.now_ns(), 0);  // the in-process bus is not paced
  EXPECT_EQ(rig.collisions(), 0u);
}

TEST(SimRig, ScriptedEventsFireAtTheirTimes) {
  sim::Scenario s = open_floor();
  sim::ScenarioEvent push = event(sim::EventKind::kPush, 0.5);
  push.dx_m = 0.3f;
  push.dyaw_rad = 0.2f;
  sim::ScenarioEvent goal = event(sim::EventKind::kGoal, 0.25);
  goal.x_m = 4.f;
  goal.y_m = -2.f;
  s.events = {event(sim::EventKind::kEstop, 1.0, 1.5), push, goal};  // out of order: the rig sorts them
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(rig_config(), s, real, real_waiter);
  float gx = 0.f, gy = 0.f;

  rig.advance_to(240 * kMs);
  EXPECT_FALSE(rig.take_goal(&gx, &gy));
  rig.advance_to(250 * kMs);
  ASSERT_TRUE(rig.take_goal(&gx, &gy));
  EXPECT_EQ(gx, 4.f);
  EXPECT_EQ(gy, -2.f);
  EXPECT_FALSE(rig.take_goal(&gx, &gy));  // taken once

  rig.advance_to(490 * kMs);
  EXPECT_FLOAT_EQ(rig.pose().x_m, 0.f);
  EXPECT_TRUE(rig.push_points_xy().empty());
  rig.advance_to(500 * kMs);
  EXPECT_FLOAT_EQ(rig.pose().x_m, 0.3f);
  EXPECT_FLOAT_EQ(rig.pose().yaw_rad, 0.2f);
  ASSERT_EQ(rig.push_points_xy().size(), 2u);  // where it happened
  EXPECT_EQ(rig.push_points_xy()[0], 0.f);

  rig.advance_to(990 * kMs);
  EXPECT_FALSE(estop_asserted(rig));
  rig.advance_to(1000 * kMs);
  EXPECT_TRUE(estop_asserted(rig));
  rig.advance_to(1490 * kMs);
  EXPECT_TRUE(estop_asserted(rig));
  rig.advance_to(1500 * kMs);
  EXPECT_FALSE(estop_asserted(rig));
  EXPECT_FALSE(rig.take_rearm());
  rig.advance_to(1990 * kMs);
  EXPECT_FALSE(rig.take_rearm());
  rig.advance_to(2000 * kMs);  // kRearmDelayS after the release
  EXPECT_TRUE(rig.take_rearm());
  EXPECT_FALSE(rig.take_rearm());
  rig.advance_to(5000 * kMs);
  EXPECT_FALSE(estop_asserted(rig));  // each event fires once
  EXPECT_FALSE(rig.take_rearm());
  EXPECT_EQ(rig.push_points_xy().size(), 2u);
}

// add_box_ahead (the sudden_obstacle scenario): the box is placed across the heading the robot has
// when the event fires, and the camera shows it from that frame on, not before.
TEST(SimRig, ABoxAheadIsPlacedAcrossTheHeadingAndTheCameraShowsItFromThen) {
  sim::Scenario s = open_floor();
  sim::WorldBox placeholder;
  placeholder.box.max_m = {0.f, 0.f, 0.8f};
  placeholder.appear_s = 1.0;
  s.boxes.push_back(placeholder);
  sim::ScenarioEvent turn = event(sim::EventKind::kPush, 0.5);
  turn.dyaw_rad = static_cast<float>(kTwoPi / 4);  // facing +y
  sim::ScenarioEvent ahead = event(sim::EventKind::kBoxAhead, 1.0);
  ahead.box_index = 0;
  ahead.ahead_m = 1.2f;
  ahead.width_m = 2.f;
  ahead.depth_m = 0.4f;
  s.events = {turn, ahead};
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(rig_config(), s, real, real_waiter);
  std::string err;
  ASSERT_TRUE(rig.camera().open(&err) && rig.camera().start(&err)) << err;
  hal::StereoFrame frame;
  auto grab_at = [&](std::int64_t t) {
    rig.clock().set_ns(t);
    rig.advance_to(t);
    return rig.camera().grab(frame, 0);
  };
  ASSERT_EQ(grab_at(900 * kMs), hal::FrameStatus::kOk);
  EXPECT_EQ(rig.world().box_count(), 0u);
  EXPECT_EQ(rig.camera().shown_count(), 0u);
  ASSERT_EQ(grab_at(1000 * kMs), hal::FrameStatus::kOk);
  ASSERT_EQ(rig.world().box_count(), 1u);
  const sim::Box& b = rig.world().boxes()[0].box;
  EXPECT_NEAR(b.min_m.x(), -1.f, 1e-5);
  EXPECT_NEAR(b.max_m.x(), 1.f, 1e-5);
  EXPECT_NEAR(b.min_m.y(), 1.2f, 1e-5);
  EXPECT_NEAR(b.max_m.y(), 1.6f, 1e-5);
  EXPECT_FLOAT_EQ(b.max_m.z(), 0.8f);
  ASSERT_EQ(rig.camera().shown_count(), 1u);
  const sim::ShownBox& shown = rig.camera().shown()[0];
  EXPECT_EQ(shown.box_id, 0u);
  EXPECT_FALSE(shown.moving);
  EXPECT_NEAR(shown.min_y_m, 1.2f, 1e-5);
  // Beyond the visibility range (what perception keeps) the frame does not show it.
  rig.camera().set_visibility_range(1.0f);
  ASSERT_EQ(grab_at(1100 * kMs), hal::FrameStatus::kOk);
  EXPECT_EQ(rig.camera().shown_count(), 0u);
}

// A box ahead with something in the line of sight to it (here a wall 0.8 m ahead) would appear
// hidden: it is put out of the world instead, and counted.
TEST(SimRig, ABoxAheadBehindAWallIsSkipped) {
  sim::Scenario s = open_floor();
  sim::WorldBox wall;
  wall.box.min_m = {0.8f, -2.f, 0.f};
  wall.box.max_m = {0.9f, 2.f, 1.f};
  s.boxes.push_back(wall);
  sim::WorldBox placeholder;
  placeholder.box.max_m = {0.f, 0.f, 0.8f};
  placeholder.appear_s = 0.5;
  s.boxes.push_back(placeholder);
  sim::ScenarioEvent ahead = event(sim::EventKind::kBoxAhead, 0.5);
  ahead.box_index = 1;
  ahead.ahead_m = 1.2f;
  ahead.width_m = 1.f;
  ahead.depth_m = 0.3f;
  s.events = {ahead};
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(rig_config(), s, real, real_waiter);
  rig.advance_to(600 * kMs);
  EXPECT_EQ(rig.boxes_skipped(), 1u);
  ASSERT_EQ(rig.world().box_count(), 2u);
  EXPECT_LT(rig.world().boxes()[1].box.max_m.x(), -100.f);  // out of the world
  EXPECT_GT(rig.world().clearance_m(0.f, 0.f, 0.25f, 0.6f), 0.5f);
}

TEST(SimRig, CameraDropoutEventsBecomeTheCamerasWindows) {
  sim::Scenario s = open_floor();
  s.events = {event(sim::EventKind::kCameraDropout, 0.5, 1.0)};
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(rig_config(), s, real, real_waiter);
  std::string err;
  ASSERT_TRUE(rig.camera().open(&err) && rig.camera().start(&err)) << err;
  hal::StereoFrame frame;
  auto grab_at = [&](std::int64_t t) {
    rig.clock().set_ns(t);
    rig.advance_to(t);
    return rig.camera().grab(frame, 0);
  };
  EXPECT_EQ(grab_at(400 * kMs), hal::FrameStatus::kOk);
  EXPECT_NE(grab_at(700 * kMs), hal::FrameStatus::kOk);
  EXPECT_EQ(grab_at(1100 * kMs), hal::FrameStatus::kOk);
}

TEST(SimRig, RealBusCameraLogsTheLastFrameBeforeEachDropoutOnce) {
  sim::Scenario s = open_floor();
  s.events = {event(sim::EventKind::kCameraDropout, 0.5, 1.0)};
  sim::SimRigConfig c = rig_config();
  c.real_bus = "vcan-test";
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(c, s, real, real_waiter);
  std::string err;
  ASSERT_TRUE(rig.camera().open(&err) && rig.camera().start(&err)) << err;
  hal::StereoFrame frame;
  int frames = 0;
  testing::internal::CaptureStdout();
  for (std::int64_t ms = 0; ms <= 1200; ms += 50) {
    rig.clock().set_ns(ms * kMs);
    rig.advance_to(ms * kMs);
    if (rig.camera().grab(frame, 0) == hal::FrameStatus::kOk) ++frames;
  }
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(frames, 8);  // 10 fps, none in [0.5 s, 1.0 s)
  const std::string mark = "sim camera: dropout at t=0.500s; last frame seq 4 at t=0.400s realtime=";
  const std::size_t at = out.find(mark);
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_EQ(out.find("sim camera:", at + 1), std::string::npos) << out;  // once per window
}

TEST(SimRig, RealBusPacesSimulatedTimeToTheRealClockThroughTheWaiter) {
  sim::SimRigConfig c = rig_config();
  c.real_bus = "vcan-test";
  hal::FakeClock real(7000 * kMs);
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(c, open_floor(), real, real_waiter);
  EXPECT_EQ(rig.controllers(), nullptr);  // the controllers are another process on that bus

  rig.advance_to(0);  // t=0 is now on the real clock
  EXPECT_EQ(real.now_ns(), 7000 * kMs);
  rig.advance_to(100 * kMs);
  EXPECT_EQ(real.now_ns(), 7100 * kMs);  // waited for the cycle's deadline
  rig.advance_to(200 * kMs);
  EXPECT_EQ(real.now_ns(), 7200 * kMs);
  EXPECT_EQ(rig.late_cycles(), 0u);

  real.advance_ns(250 * kMs);  // the loop overran: 7450 ms real at the 300 ms cycle
  rig.advance_to(300 * kMs);
  EXPECT_EQ(real.now_ns(), 7450 * kMs);  // a late cycle is not waited for
  EXPECT_EQ(rig.late_cycles(), 1u);
  EXPECT_EQ(rig.worst_lag_ns(), 150 * kMs);
  rig.advance_to(400 * kMs);  // still 50 ms behind
  EXPECT_EQ(real.now_ns(), 7450 * kMs);
  EXPECT_EQ(rig.late_cycles(), 2u);
  EXPECT_EQ(rig.worst_lag_ns(), 150 * kMs);
  rig.advance_to(500 * kMs);  // caught up: waits again
  EXPECT_EQ(real.now_ns(), 7500 * kMs);
  EXPECT_EQ(rig.late_cycles(), 2u);
}

TEST(SimRig, RealBusWheelsFollowTheDriversFeedbackUntilItGoesStale) {
  sim::SimRigConfig c = rig_config();
  c.real_bus = "vcan-test";
  hal::FakeClock real;
  hal::FakeClockWaiter real_waiter(real);
  sim::SimRig rig(c, open_floor(), real, real_waiter);
  FeedbackDrive drive;
  rig.follow(drive);

  rig.advance_to(100 * kMs);
  EXPECT_FLOAT_EQ(rig.pose().x_m, 0.f);  // no feedback yet: the wheels stand
  drive.fb.valid = true;
  drive.fb.vel_turns_s[0] = drive.fb.vel_turns_s[1] = 2.0;
  drive.fb.stamp_ns = 100 * kMs;
  rig.advance_to(300 * kMs);  // within two control periods of the stamp
  const float moved = rig.pose().x_m;
  EXPECT_NEAR(moved, 0.2 * 2.0 * kTwoPi * 0.08, 0.01);
  rig.advance_to(600 * kMs);  // stale (silent controllers): the wheels stop at once
  EXPECT_NEAR(rig.pose().x_m, moved, 0.01);
  EXPECT_NEAR(rig.twist().v_mps, 0.f, 1e-6);
}

}  // namespace
}  // namespace stereonav
