// OdriveDrive against SimOdrive over the fake bus, closed loop on injected time: start -> ready,
// commanded speeds show up in the encoder estimates, and when the commands stop the ODrive's own
// watchdog trips and the driver reports it.
#include <gtest/gtest.h>

#include <cmath>

#include "stereonav/hal/fake/fake_can_bus.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/sim/sim_odrive.h"

namespace stereonav {
namespace {

constexpr std::int64_t kMs = 1000000;

struct Rig {
  explicit Rig(bool v05 = false, double lag_s = 0.0)
      : robot(net.endpoint()), odrive_ep(net.endpoint()), drive(robot, drive_cfg(v05)), sim(odrive_ep, sim_cfg(v05, lag_s)) {}
  explicit Rig(const sim::SimOdriveConfig& sc)
      : robot(net.endpoint()), odrive_ep(net.endpoint()), drive(robot, drive_cfg(false)), sim(odrive_ep, sc) {}
  static hal::OdriveConfig drive_cfg(bool v05) {
    hal::OdriveConfig c;
    c.firmware = v05 ? hal::odrive::FirmwareLine::kV05 : hal::odrive::FirmwareLine::kV06;
    c.watchdog_enabled = !v05;  // 0.5.x: no CAN access to the watchdog (set with odrivetool)
    return c;
  }
  static sim::SimOdriveConfig sim_cfg(bool v05, double lag_s) {
    sim::SimOdriveConfig c;
    c.firmware_v05 = v05;
    c.watchdog_fed_by_any_frame = v05;
    c.velocity_time_constant_s = lag_s;
    return c;
  }
  // 1 ms simulator steps; the drive polls (and commands, when `cmd` is set) every 20 ms.
  void run(int ms, const double* cmd) {
    for (int i = 0; i < ms; ++i) {
      t += kMs;
      sim.step(t);
      if (t % (20 * kMs) == 0) {
        drive.poll(t);
        if (cmd != nullptr) drive.command(cmd, t);
      }
    }
  }
  hal::FakeCanNetwork net;
  hal::FakeCanEndpoint& robot;
  hal::FakeCanEndpoint& odrive_ep;
  hal::OdriveDrive drive;
  sim::SimOdrive sim;
  std::int64_t t = 0;
};

TEST(OdriveSimClosedLoop, StartsCommandsAndFollowsThenWatchdogTrips) {
  Rig rig;
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady) << rig.drive.fault_reason();
  EXPECT_EQ(rig.sim.axis(0).state, 8);
  EXPECT_EQ(rig.sim.axis(0).control_mode, 2u);  // velocity control
  EXPECT_EQ(rig.sim.axis(0).input_mode, 2u);    // velocity ramp

  const double cmd[2] = {2.0, -1.5};
  rig.run(500, cmd);
  const hal::WheelFeedback fb = rig.drive.feedback();
  ASSERT_TRUE(fb.valid);
  EXPECT_NEAR(fb.vel_turns_s[0], 2.0, 1e-6);
  EXPECT_NEAR(fb.vel_turns_s[1], -1.5, 1e-6);
  // ~0.5 s at 2 turns/s, less the first command's wait for the 20 ms cycle and the 10 ms encoder period.
  EXPECT_GT(fb.pos_turns[0], 2.0 * (0.5 - 0.040));
  EXPECT_LE(fb.pos_turns[0], 2.0 * 0.5 + 1e-6);
  EXPECT_EQ(rig.drive.state(), hal::DriveState::kReady);

  // The driver armed the watchdog with its own timeout (0.3 s), read back before closed loop.
  EXPECT_EQ(rig.sim.axis(0).watchdog_timeout_s, static_cast<double>(0.3f));
  EXPECT_TRUE(rig.sim.axis(1).watchdog_enabled);
  EXPECT_GE(rig.sim.axis(1).sdo_reads, 2u);
  // The computer "dies": poll goes on, no more setpoints. The ODrive's watchdog (0.3 s) trips and
  // its next heartbeat (100 ms period) reports it.
  rig.run(420, nullptr);
  EXPECT_EQ(rig.sim.axis(0).state, 1);
  EXPECT_NE(rig.sim.axis(0).error & rig.sim.watchdog_error_bit(), 0u);
  EXPECT_EQ(rig.drive.state(), hal::DriveState::kFault);
  EXPECT_STREQ(rig.drive.fault_reason(), "left axis: odrive watchdog expired");
  EXPECT_EQ(rig.sim.axis(0).vel, 0.0);
}

TEST(OdriveSimClosedLoop, TheTimeoutTheDriverWritesIsTheOneThatTrips) {
  sim::SimOdriveConfig sc;
  sc.watchdog_enabled = false;  // powers up without a watchdog: the driver must arm it
  sc.watchdog_timeout_s = 5.0;
  Rig rig(sc);
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady) << rig.drive.fault_reason();
  EXPECT_TRUE(rig.sim.axis(0).watchdog_enabled);
  rig.run(290, nullptr);
  EXPECT_EQ(rig.sim.axis(0).state, 8);  // 0.29 s since the last setpoint: still armed
  rig.run(40, nullptr);
  EXPECT_EQ(rig.sim.axis(0).state, 1);  // past 0.3 s: expired
  EXPECT_NE(rig.sim.axis(0).error & rig.sim.watchdog_error_bit(), 0u);
}

TEST(OdriveSimClosedLoop, V05WatchdogFedByAnyFrameStillTripsBecausePollSendsNothing) {
  Rig rig(/*v05=*/true);
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady) << rig.drive.fault_reason();
  rig.run(400, nullptr);
  EXPECT_EQ(rig.drive.state(), hal::DriveState::kFault);
  EXPECT_NE(rig.sim.axis(1).error & 0x800u, 0u);
}

TEST(OdriveSimClosedLoop, FirstOrderLagIsFollowed) {
  Rig rig(false, 0.1);
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady);
  const double cmd[2] = {1.0, 1.0};
  rig.run(100, cmd);  // one time constant (from the first command at +20 ms: ~0.08 s)
  const double v1 = rig.drive.feedback().vel_turns_s[0];
  EXPECT_GT(v1, 0.4);
  EXPECT_LT(v1, 0.7);
  rig.run(900, cmd);
  EXPECT_NEAR(rig.drive.feedback().vel_turns_s[0], 1.0, 1e-3);
}

// Issue 15: after heartbeat loss the last non-zero setpoint stayed in force until the controller's
// own watchdog expired (or for ever, unarmed). Now the loss itself idles both axes at once.
TEST(OdriveSimClosedLoop, HeartbeatLossIdlesBothAxesAtOnce) {
  Rig rig;
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0}, cmd[2] = {0.8, 0.8};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady) << rig.drive.fault_reason();
  rig.run(200, cmd);
  rig.sim.set_silent(true);  // no more heartbeats or estimates; it still hears the bus
  for (int i = 0; i < 600 && rig.drive.state() == hal::DriveState::kReady; ++i) rig.run(1, cmd);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kLost);
  rig.run(20, cmd);  // well inside the 0.3 s watchdog: only the driver's stop can act this soon
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(rig.sim.axis(i).state, 1) << "axis " << i;
    EXPECT_EQ(rig.sim.axis(i).input_vel, 0.0) << "axis " << i;
    EXPECT_EQ(rig.sim.axis(i).error, 0u) << "axis " << i << ": stopped by us, not by its watchdog";
  }
}

TEST(OdriveSimClosedLoop, ErrorOnTheRightAxisIdlesTheLeftAxisToo) {
  Rig rig;
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0}, cmd[2] = {1.0, 1.0};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady) << rig.drive.fault_reason();
  rig.run(200, cmd);
  rig.sim.inject_error(1, 0x1u);
  rig.run(120, cmd);  // the next heartbeat (100 ms) reports it
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kFault);
  EXPECT_EQ(rig.sim.axis(0).state, 1);
  EXPECT_EQ(rig.sim.axis(0).input_vel, 0.0);
  EXPECT_EQ(rig.sim.axis(0).error, 0u);
}

TEST(OdriveSimClosedLoop, SilentControllerIsLost) {
  Rig rig;
  rig.drive.start(rig.t);
  const double zero[2] = {0.0, 0.0};
  rig.run(200, zero);
  ASSERT_EQ(rig.drive.state(), hal::DriveState::kReady);
  rig.sim.set_silent(true);
  rig.run(420, zero);
  EXPECT_EQ(rig.drive.state(), hal::DriveState::kLost);
}

}  // namespace
}  // namespace stereonav
