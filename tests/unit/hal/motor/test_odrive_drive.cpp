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
  // The scripted heartbeats below answer no RxSdo: these tests run with the watchdog off (the
  // board's `watchdog: off`); the Watchdog* tests arm it against a FakeOdrivePair.
  static OdriveConfig cfg() {
    OdriveConfig c;
    c.node_id[0] = 3;
    c.node_id[1] = 4;
    c.watchdog_enabled = false;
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

TEST_F(OdriveDriveTest, StartSendsModeZeroAndClosedLoopPerAxisAndNoClearErrors) {
  drive.start(0);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 6u);
  for (int i = 0; i < 2; ++i) {
    const std::uint8_t n = static_cast<std::uint8_t>(3 + i);
    EXPECT_EQ(sent[3 * i + 0], odrive::encode_set_controller_mode(n, odrive::ControlMode::kVelocity, odrive::InputMode::kVelRamp));
    EXPECT_EQ(sent[3 * i + 1], odrive::encode_set_input_vel(n, 0.0f, 0.0f));
    EXPECT_EQ(sent[3 * i + 2], odrive::encode_set_axis_state(n, odrive::AxisState::kClosedLoopControl));
  }
  EXPECT_EQ(drive.state(), DriveState::kStarting);
}

TEST_F(OdriveDriveTest, ClearErrorsOnlyWhenTheOperatorAsked) {
  OdriveConfig c = cfg();
  c.clear_errors = true;
  OdriveDrive d(robot, c);
  d.start(0);
  const auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 8u);
  EXPECT_EQ(sent[0], odrive::encode_clear_errors(3));
  EXPECT_EQ(sent[4], odrive::encode_clear_errors(4));
}

TEST_F(OdriveDriveTest, ControllerErrorAtStartIsFaultAtOnceWithoutClearErrors) {
  drive.start(0);
  drain(odrive_side);
  heartbeat(3, odrive::AxisState::kIdle);
  heartbeat(4, odrive::AxisState::kIdle, odrive::kV06ErrorWatchdogTimerExpired);
  drive.poll(10 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "right axis: odrive reports an error at start (not cleared without --clear-errors)");
  // The fault stops both axes; no Clear_Errors ever went out.
  for (const CanFrame& f : drain(odrive_side)) EXPECT_NE(odrive::cmd_of(f.id), static_cast<std::uint8_t>(odrive::Cmd::kClearErrors));
}

TEST_F(OdriveDriveTest, ControllerErrorAtStartIsRetriedWithClearErrors) {
  OdriveConfig c = cfg();
  c.clear_errors = true;
  OdriveDrive d(robot, c);
  d.start(0);
  heartbeat(4, odrive::AxisState::kIdle, odrive::kV06ErrorWatchdogTimerExpired);
  d.poll(10 * kMs);
  EXPECT_EQ(d.state(), DriveState::kStarting);
  both_closed_loop();
  d.poll(20 * kMs);
  EXPECT_EQ(d.state(), DriveState::kReady);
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
  EXPECT_EQ(drain(odrive_side).size(), 6u);  // the sequence again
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
  // The loss itself stopped both axes (zero, then IDLE); the non-zero command is refused.
  auto sent = drain(odrive_side);
  ASSERT_EQ(sent.size(), 4u);
  EXPECT_EQ(sent[0], odrive::encode_set_input_vel(3, 0.0f, 0.0f));
  EXPECT_EQ(sent[1], odrive::encode_set_input_vel(4, 0.0f, 0.0f));
  EXPECT_EQ(sent[2], odrive::encode_set_axis_state(3, odrive::AxisState::kIdle));
  EXPECT_EQ(sent[3], odrive::encode_set_axis_state(4, odrive::AxisState::kIdle));
  drive.command(v, 302 * kMs);
  EXPECT_TRUE(drain(odrive_side).empty());
}

TEST_F(OdriveDriveTest, LostRestartsWhenBothAxesAreHeardAgainWithoutError) {
  bring_up(0);
  drive.poll(400 * kMs);
  ASSERT_EQ(drive.state(), DriveState::kLost);
  drain(odrive_side);  // the stop
  heartbeat(3, odrive::AxisState::kIdle);  // idle: we asked for it
  drive.poll(410 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kLost);  // both axes must be heard again
  heartbeat(4, odrive::AxisState::kIdle);
  drive.poll(420 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kStarting);
  EXPECT_EQ(drain(odrive_side).size(), 6u);  // the start sequence again, no Clear_Errors
  both_closed_loop();
  drive.poll(430 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST_F(OdriveDriveTest, AxisErrorIsFaultWithReasonAndNeedsStartToRearm) {
  bring_up(0);
  heartbeat(4, odrive::AxisState::kIdle, odrive::kV06ErrorWatchdogTimerExpired);
  drive.poll(10 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "right axis: odrive watchdog expired");
  const double v[2] = {1.0, 1.0};
  EXPECT_EQ(drain(odrive_side).size(), 4u);  // the fault's own stop: zero + IDLE, both axes
  drive.command(v, 11 * kMs);
  EXPECT_TRUE(drain(odrive_side).empty());
  // The cause goes away on its own: still a fault until start().
  both_closed_loop();
  drive.poll(20 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  drive.start(30 * kMs);
  EXPECT_EQ(drain(odrive_side).size(), 6u);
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
  EXPECT_TRUE(drain(odrive_side).empty());
  EXPECT_EQ(robot.counters().dropped, 0u);  // nothing was even attempted while bus-off
  robot.set_state(CanBusState::kActive);
  drive.poll(20 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kLost);  // needs the controllers heard again
  both_closed_loop();
  drive.poll(30 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kStarting);
  both_closed_loop();
  drive.poll(40 * kMs);
  EXPECT_EQ(drive.state(), DriveState::kReady);
  // On recovery: the owed stop, then the start sequence; no old setpoint, every velocity zero.
  const auto sent = drain(odrive_side);
  ASSERT_GE(sent.size(), 4u);
  EXPECT_EQ(sent[2], odrive::encode_set_axis_state(3, odrive::AxisState::kIdle));
  for (const CanFrame& f : sent) {
    std::uint8_t n = 0;
    float vel = 1.0f, ff = 1.0f;
    if (odrive::decode_set_input_vel(f, &n, &vel, &ff)) {
      EXPECT_EQ(vel, 0.0f);
    }
  }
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

// The watchdog, armed and read back against a FakeOdrivePair (raw CAN Simple, its own codec).
class OdriveWatchdogTest : public ::testing::Test {
 protected:
  OdriveWatchdogTest() : robot(net.endpoint()), peer_ep(net.endpoint()), peer(peer_ep, 3, 4) {}
  static OdriveConfig cfg() {
    OdriveConfig c;
    c.node_id[0] = 3;
    c.node_id[1] = 4;
    return c;
  }
  // 10 ms cycles until ready or `ms` passed.
  void run(OdriveDrive& d, int ms) {
    for (int i = 0; i < ms / 10 && d.state() != DriveState::kReady; ++i) {
      t += 10 * kMs;
      peer.step();
      peer.heartbeats();
      d.poll(t);
    }
    peer.step();
  }
  FakeCanNetwork net;
  FakeCanEndpoint& robot;
  FakeCanEndpoint& peer_ep;
  test::FakeOdrivePair peer;
  std::int64_t t = 0;
};

TEST_F(OdriveWatchdogTest, ArmsAndReadsBackTheWatchdogBeforeClosedLoop) {
  OdriveDrive d(robot, cfg());
  d.start(t);
  run(d, 500);
  ASSERT_EQ(d.state(), DriveState::kReady) << d.fault_reason();
  for (int i = 0; i < 2; ++i) {
    auto& a = peer.axis(i);
    float timeout = 0.0f;
    std::memcpy(&timeout, &a.endpoints[200], 4);
    EXPECT_EQ(timeout, 0.3f);
    EXPECT_EQ(a.endpoints[201], 1u);
  }
  // On the bus: the reads come before the closed-loop request of each axis.
  for (std::uint8_t node : {std::uint8_t{3}, std::uint8_t{4}}) {
    std::size_t read_at = 0, closed_loop_at = 0;
    for (std::size_t k = 0; k < peer.received.size(); ++k) {
      const CanFrame& f = peer.received[k];
      if (odrive::node_of(f.id) != node) continue;
      if (f == odrive::encode_sdo_read(node, 201) && read_at == 0) read_at = k + 1;
      if (f == odrive::encode_set_axis_state(node, odrive::AxisState::kClosedLoopControl) && closed_loop_at == 0) closed_loop_at = k + 1;
    }
    EXPECT_GT(read_at, 0u);
    EXPECT_GT(closed_loop_at, read_at);
  }
}

TEST_F(OdriveWatchdogTest, NoAnswerRefusesToArm) {
  peer.answer_sdo = false;
  OdriveDrive d(robot, cfg());
  d.start(t);
  run(d, 3100);
  EXPECT_EQ(d.state(), DriveState::kFault);
  EXPECT_STREQ(d.fault_reason(), "left axis: odrive watchdog not confirmed (no TxSdo answer)");
  EXPECT_TRUE(peer.sent_to(3, static_cast<std::uint8_t>(odrive::Cmd::kSetAxisState)).size() > 0);
  for (const CanFrame& f : peer.sent_to(3, static_cast<std::uint8_t>(odrive::Cmd::kSetAxisState))) {
    EXPECT_NE(test::FakeOdrivePair::u32_of(f, 0), 8u) << "closed loop requested without a watchdog";
  }
}

TEST_F(OdriveWatchdogTest, WrongReadBackRefusesToArm) {
  peer.sdo_override[201] = 0;  // enable_watchdog reads back false
  OdriveDrive d(robot, cfg());
  d.start(t);
  run(d, 3100);
  EXPECT_EQ(d.state(), DriveState::kFault);
  EXPECT_STREQ(d.fault_reason(), "left axis: odrive watchdog read back differs from what was written");
}

TEST_F(OdriveWatchdogTest, WatchdogOffSendsNoSdoAndGetsReady) {
  OdriveConfig c = cfg();
  c.watchdog_enabled = false;
  OdriveDrive d(robot, c);
  d.start(t);
  run(d, 500);
  EXPECT_EQ(d.state(), DriveState::kReady);
  EXPECT_TRUE(peer.sent_to(3, static_cast<std::uint8_t>(odrive::Cmd::kRxSdo)).empty());
}

TEST_F(OdriveWatchdogTest, ConfiguredEndpointsAndTimeoutAreUsed) {
  OdriveConfig c = cfg();
  c.sdo_watchdog_timeout_endpoint = 0x0101;
  c.sdo_enable_watchdog_endpoint = 0x0102;
  c.watchdog_timeout_s = 0.25f;
  OdriveDrive d(robot, c);
  d.start(t);
  peer.step();
  EXPECT_EQ(peer.received[1], odrive::encode_sdo_write_f32(3, 0x0101, 0.25f));
  EXPECT_EQ(peer.received[2], odrive::encode_sdo_write_u32(3, 0x0102, 1));
  run(d, 500);
  EXPECT_EQ(d.state(), DriveState::kReady);
}

TEST(OdriveConfigTest, ValidateNamesTheField) {
  OdriveConfig c;
  EXPECT_EQ(validate(c), nullptr);
  c.node_id[1] = c.node_id[0];
  EXPECT_NE(validate(c), nullptr);
  c = OdriveConfig{};
  c.node_id[0] = 64;
  EXPECT_NE(validate(c), nullptr);
  c = OdriveConfig{};
  c.firmware = odrive::FirmwareLine::kV05;  // no CAN access to the watchdog: watchdog off needed
  EXPECT_NE(validate(c), nullptr);
  c.watchdog_enabled = false;
  EXPECT_EQ(validate(c), nullptr);
}

}  // namespace
}  // namespace stereonav::hal
