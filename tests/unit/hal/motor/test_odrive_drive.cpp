// OdriveDrive's WheelDrive contract on the fake bus, with the ODrive side scripted frame by frame
// and time injected (no sleeps).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "can_test_peer.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/motor/odrive_drive.h"

namespace stereonav::hal {
namespace {

using test::drain;
constexpr std::int64_t kMs = 1000000;

class OdriveDriveTest : public ::testing::Test {
 protected:
  OdriveDriveTest() : robot(net.endpoint()), odrive_side(net.endpoint()), drive(robot, cfg()) {}
  static OdriveConfig cfg() {
    OdriveConfig c;
    c.node_id[0] = 3;
    c.node_id[1] = 4;
    return c;
  }
  void heartbeat(std::uint8_t node, odrive::AxisState s, std::uint32_t error = 0) {
    odrive::Heartbeat hb;
    hb.axis_state = s;
    hb.axis_error = error;
    odrive_side.send(odrive::encode_heartbeat(node, odrive::FirmwareLine::kV06, hb));
  }
  void both_closed_loop() {
    heartbeat(3, odrive::AxisState::kClosedLoopControl);
    heartbeat(4, odrive::AxisState::kClosedLoopControl);
  }
  void bring_up(std::int64_t t) {
    drive.start(t);
    both_closed_loop();
    drive.poll(t + kMs);
    ASSERT_EQ(drive.state(), DriveState::kReady);
    drain(odrive_side);
  }

  FakeCanNetwork net;
  FakeCanEndpoint& robot;
  FakeCanEndpoint& odrive_side;
  OdriveDrive drive;
};

TEST_F(OdriveDriveTest, NothingIsSentBeforeStart) {
  both_closed_loop();
  for (int i = 0; i < 100; ++i) drive.poll(i * 10 * kMs);
  const double v[2] = {1.0, 1.0};
  drive.command(v, 0);
  EXPECT_EQ(drive.state(), DriveState::kDisabled);
  EXPECT_TRUE(drain(odrive_side).empty());
  EXPECT_EQ(drive.counters().commands_refused, 1u);
}

TEST_F(OdriveDriveTest, StartSendsClearModeZeroAndClosedLoopPerAxis) {
  drive.start(0);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 8u);
  for (int i = 0; i < 2; ++i) {
    const std::uint8_t n = static_cast<std::uint8_t>(3 + i);
    EXPECT_EQ(sent[4 * i + 0], odrive::encode_clear_errors(n));
    EXPECT_EQ(sent[4 * i + 1], odrive::encode_set_controller_mode(n, odrive::ControlMode::kVelocity, odrive::InputMode::kVelRamp));
    EXPECT_EQ(sent[4 * i + 2], odrive::encode_set_input_vel(n, 0.0f, 0.0f));
    EXPECT_EQ(sent[4 * i + 3], odrive::encode_set_axis_state(n, odrive::AxisState::kClosedLoopControl));
  }
  EXPECT_EQ(drive.state(), DriveState::kStarting);
}

TEST_F(OdriveDriveTest, WatchdogConfigGoesOutBySdoWhenEndpointsAreConfigured) {
  OdriveConfig c = cfg();
  c.sdo_watchdog_timeout_endpoint = 0x0101;
  c.sdo_enable_watchdog_endpoint = 0x0102;
  c.watchdog_timeout_s = 0.25f;
  OdriveDrive d(robot, c);
  d.start(0);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 12u);
  EXPECT_EQ(sent[2], odrive::encode_sdo_write_f32(3, 0x0101, 0.25f));
  EXPECT_EQ(sent[3], odrive::encode_sdo_write_u32(3, 0x0102, 1));
}

TEST_F(OdriveDriveTest, ReadyOnlyWhenBothAxesReportClosedLoopWithoutError) {
  drive.start(0);
  heartbeat(3, odrive::AxisState::kClosedLoopControl);
  heartbeat(4, odrive::AxisState::kIdle);
  drive.poll(10 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kStarting);
  heartbeat(4, odrive::AxisState::kClosedLoopControl);
  drive.poll(20 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);
  EXPECT_STREQ(drive.fault_reason(), "");
}

TEST_F(OdriveDriveTest, StartIsRetriedThenTimesOutToFault) {
  drive.start(0);
  drain(odrive_side);
  drive.poll(499 * kMs);
  EXPECT_TRUE(drain(odrive_side).empty());
  drive.poll(500 * kMs);
  EXPECT_EQ(drain(odrive_side).size(), 8u);  // the sequence again
  drive.poll(3001 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "start timed out");
}

TEST_F(OdriveDriveTest, CommandSendsBothSetpointsAtOnce) {
  bring_up(0);
  const double v[2] = {1.0, -2.5};
  drive.command(v, 2 * kMs);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0], odrive::encode_set_input_vel(3, 1.0f, 0.0f));
  EXPECT_EQ(sent[1], odrive::encode_set_input_vel(4, -2.5f, 0.0f));
  EXPECT_EQ(drive.counters().setpoints_sent, 1u);
}

TEST_F(OdriveDriveTest, NonFiniteCommandSendsZero) {
  bring_up(0);
  const double v[2] = {std::numeric_limits<double>::quiet_NaN(), 1.0};
  drive.command(v, 2 * kMs);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(sent[0], odrive::encode_set_input_vel(3, 0.0f, 0.0f));
  EXPECT_EQ(sent[1], odrive::encode_set_input_vel(4, 0.0f, 0.0f));
}

TEST_F(OdriveDriveTest, PollNeverSendsOnceReadySoOnlyCommandsFeedTheWatchdog) {
  bring_up(0);
  for (int i = 1; i <= 200; ++i) {
    if (i % 10 == 0) both_closed_loop();
    drive.poll(i * 10 * kMs);
    ASSERT_EQ(drive.state(), DriveState::kReady);
  }
  EXPECT_TRUE(drain(odrive_side).empty());
}

TEST_F(OdriveDriveTest, HeartbeatSilenceBeyondTimeoutIsLost) {
  bring_up(0);  // heartbeats seen at 1 ms
  drive.poll(301 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);  // exactly the timeout: still alive
  drive.poll(301 * kMs + 1);
  EXPECT_EQ(drive.state(), DriveState::kLost);
  EXPECT_STREQ(drive.fault_reason(), "left axis heartbeat lost");
  EXPECT_EQ(drive.counters().heartbeat_timeouts, 1u);
  const double v[2] = {1.0, 1.0};
  drive.command(v, 302 * kMs);
  EXPECT_TRUE(drain(odrive_side).empty());
}

TEST_F(OdriveDriveTest, LostReturnsToReadyWhenHeardAgainInClosedLoop) {
  bring_up(0);
  drive.poll(400 * kMs);
  ASSERT_EQ(drive.state(), DriveState::kLost);
  heartbeat(3, odrive::AxisState::kClosedLoopControl);
  drive.poll(410 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kLost);  // both axes must be heard again
  heartbeat(4, odrive::AxisState::kClosedLoopControl);
  drive.poll(420 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST_F(OdriveDriveTest, AxisErrorIsFaultWithReasonAndNeedsStartToRearm) {
  bring_up(0);
  heartbeat(4, odrive::AxisState::kIdle, odrive::kV06ErrorWatchdogTimerExpired);
  drive.poll(10 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "right axis: odrive watchdog expired");
  const double v[2] = {1.0, 1.0};
  drive.command(v, 11 * kMs);
  EXPECT_TRUE(drain(odrive_side).empty());
  // The cause goes away on its own: still a fault until start().
  both_closed_loop();
  drive.poll(20 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  drive.start(30 * kMs);
  EXPECT_EQ(drain(odrive_side).size(), 8u);
  both_closed_loop();
  drive.poll(40 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST_F(OdriveDriveTest, AxisDroppingOutOfClosedLoopIsFault) {
  bring_up(0);
  heartbeat(3, odrive::AxisState::kIdle);
  drive.poll(10 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "left axis left closed-loop control");
}

TEST_F(OdriveDriveTest, BusOffIsLostSendsNothingAndNothingStaleAfterRecovery) {
  bring_up(0);
  robot.set_state(CanBusState::kBusOff);
  drive.poll(10 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kLost);
  EXPECT_STREQ(drive.fault_reason(), "bus_off");
  const double v[2] = {2.0, 2.0};
  drive.command(v, 11 * kMs);  // refused: nothing queued for later
  robot.set_state(CanBusState::kActive);
  drive.poll(20 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kLost);  // needs the controllers heard again
  both_closed_loop();
  drive.poll(30 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);
  EXPECT_TRUE(drain(odrive_side).empty());  // no old setpoint went out on recovery
  EXPECT_EQ(robot.counters().dropped, 0u);  // and none was even attempted while bus-off
}

TEST_F(OdriveDriveTest, EncoderEstimatesBecomeFeedback) {
  bring_up(0);
  odrive_side.send(odrive::encode_encoder_estimates(3, {1.5f, 0.5f}));
  drive.poll(5 * kMs);
  EXPECT_FALSE(drive.feedback().valid);
  odrive_side.send(odrive::encode_encoder_estimates(4, {-2.0f, -0.25f}));
  drive.poll(6 * kMs);
  const WheelFeedback fb = drive.feedback();
  EXPECT_TRUE(fb.valid);
  EXPECT_EQ(fb.pos_turns[0], 1.5);
  EXPECT_EQ(fb.vel_turns_s[1], -0.25);
  EXPECT_EQ(fb.stamp_ns, 6 * kMs);
}

TEST_F(OdriveDriveTest, StopSendsZeroThenIdle) {
  bring_up(0);
  drive.stop(5 * kMs);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 4u);
  EXPECT_EQ(sent[0], odrive::encode_set_input_vel(3, 0.0f, 0.0f));
  EXPECT_EQ(sent[2], odrive::encode_set_axis_state(3, odrive::AxisState::kIdle));
  EXPECT_EQ(drive.state(), DriveState::kDisabled);
}

TEST_F(OdriveDriveTest, ControlCycleDoesNotAllocate) {
  bring_up(0);
  const double v[2] = {0.5, 0.5};
  alloc_guard::Scope scope;
  for (int i = 1; i <= 500; ++i) {
    if (i % 10 == 0) both_closed_loop();
    drive.poll(i * 10 * kMs);
    drive.command(v, i * 10 * kMs);
    CanFrame f;
    while (odrive_side.receive(f) == CanStatus::kOk) {
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST(OdriveConfigTest, ValidateNamesTheField) {
  OdriveConfig c;
  EXPECT_EQ(validate(c), nullptr);
  c.node_id[1] = c.node_id[0];
  EXPECT_NE(validate(c), nullptr);
  c = OdriveConfig{};
  c.node_id[0] = 64;
  EXPECT_NE(validate(c), nullptr);
}

}  // namespace
}  // namespace stereonav::hal
