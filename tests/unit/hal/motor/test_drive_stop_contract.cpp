// The stop half of the WheelDrive contract, for both drivers on the fake bus and injected time:
// whatever path leads to kLost or kFault (heartbeat loss, an error on either axis, bus-off), the
// drive itself sends zero velocity and IDLE (ODrive) or quick stop (CiA 402) to EVERY axis while
// the bus is usable, so the last velocity frame of each axis on the bus is a zero; a zero command
// is sent in any state, a non-zero one only when ready.
#include <gtest/gtest.h>

#include "can_test_peer.h"
#include "stereonav/hal/motor/canopen_drive.h"
#include "stereonav/hal/motor/odrive_drive.h"

namespace stereonav::hal {
namespace {

using test::drain;
using test::FakeCia402Pair;
using test::FakeOdrivePair;
constexpr std::int64_t kMs = 1000000;
constexpr std::uint8_t kSetAxisState = 0x07, kSetInputVel = 0x0D;

class OdriveStopTest : public ::testing::Test {
 protected:
  OdriveStopTest() : robot(net.endpoint()), peer_ep(net.endpoint()), drive(robot, cfg()), peer(peer_ep, 3, 4) {}
  static OdriveConfig cfg() {
    OdriveConfig c;
    c.node_id[0] = 3;
    c.node_id[1] = 4;
    return c;
  }
  // 10 ms cycles: the peer answers, both axes send a heartbeat, the drive polls (and commands).
  void cycle(const double* cmd = nullptr, bool heartbeats = true) {
    t += 10 * kMs;
    peer.step();
    if (heartbeats) peer.heartbeats();
    drive.poll(t);
    if (cmd != nullptr) drive.command(cmd, t);
    peer.step();
  }
  void drive_at(double v, int cycles) {
    const double cmd[2] = {v, v};
    for (int i = 0; i < cycles; ++i) cycle(cmd);
  }
  void bring_up() {
    drive.start(t);
    for (int i = 0; i < 50 && drive.state() != DriveState::kReady; ++i) cycle();
    ASSERT_EQ(drive.state(), DriveState::kReady) << drive.fault_reason();
  }
  // Every axis: the last Set_Input_Vel is zero and an IDLE request came after the last non-zero one.
  void expect_stopped_since(std::size_t from) {
    for (std::uint8_t node : {std::uint8_t{3}, std::uint8_t{4}}) {
      bool zero = false, idle = false;
      float last_vel = -1.0f;
      for (std::size_t k = from; k < peer.received.size(); ++k) {
        const CanFrame& f = peer.received[k];
        if ((f.id >> 5) != node) continue;
        if ((f.id & 0x1F) == kSetInputVel) {
          last_vel = FakeOdrivePair::vel_of(f);
          zero = zero || last_vel == 0.0f;
        }
        if ((f.id & 0x1F) == kSetAxisState && FakeOdrivePair::u32_of(f, 0) == 1) idle = true;
      }
      EXPECT_TRUE(zero) << "no zero Set_Input_Vel to node " << int(node);
      EXPECT_TRUE(idle) << "no IDLE request to node " << int(node);
      const auto vels = peer.sent_to(node, kSetInputVel);
      ASSERT_FALSE(vels.empty());
      EXPECT_EQ(FakeOdrivePair::vel_of(vels.back()), 0.0f) << "last Set_Input_Vel to node " << int(node);
    }
  }

  FakeCanNetwork net;
  FakeCanEndpoint& robot;
  FakeCanEndpoint& peer_ep;
  OdriveDrive drive;
  FakeOdrivePair peer;
  std::int64_t t = 0;
};

TEST_F(OdriveStopTest, HeartbeatLossSendsZeroAndIdleToBothAxes) {
  bring_up();
  drive_at(0.8, 20);
  const std::size_t before = peer.received.size();
  const double cmd[2] = {0.8, 0.8};
  for (int i = 0; i < 40 && drive.state() == DriveState::kReady; ++i) cycle(cmd, /*heartbeats=*/false);
  ASSERT_EQ(drive.state(), DriveState::kLost);
  for (int i = 0; i < 10; ++i) cycle(cmd, false);  // the caller goes on asking: refused
  expect_stopped_since(before);
}

TEST_F(OdriveStopTest, FaultOnTheRightAxisStopsTheLeftAxisToo) {
  bring_up();
  drive_at(1.0, 10);
  const std::size_t before = peer.received.size();
  peer.axis(1).error = 0x01000000;  // right axis: an error (the axis idles itself)
  peer.axis(1).state = 1;
  cycle();
  ASSERT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "right axis: odrive watchdog expired");
  expect_stopped_since(before);
}

TEST_F(OdriveStopTest, AxisLeavingClosedLoopStopsBothAxes) {
  bring_up();
  drive_at(1.0, 10);
  const std::size_t before = peer.received.size();
  peer.axis(0).state = 1;
  cycle();
  ASSERT_EQ(drive.state(), DriveState::kFault);
  expect_stopped_since(before);
}

TEST_F(OdriveStopTest, ZeroCommandGoesOutInAnyStateNonZeroOnlyWhenReady) {
  bring_up();
  drive_at(1.0, 5);
  for (int i = 0; i < 40 && drive.state() == DriveState::kReady; ++i) cycle(nullptr, false);
  ASSERT_EQ(drive.state(), DriveState::kLost);
  peer.step();
  peer.received.clear();
  const double zero[2] = {0.0, 0.0}, fwd[2] = {0.5, 0.5};
  drive.command(fwd, t);
  peer.step();
  EXPECT_TRUE(peer.received.empty());
  drive.command(zero, t);
  peer.step();
  ASSERT_EQ(peer.sent_to(3, kSetInputVel).size(), 1u);
  ASSERT_EQ(peer.sent_to(4, kSetInputVel).size(), 1u);
  EXPECT_EQ(FakeOdrivePair::vel_of(peer.sent_to(4, kSetInputVel)[0]), 0.0f);
}

TEST_F(OdriveStopTest, StopWhileStartingSendsZeroAndIdle) {
  drive.start(t);
  cycle();
  const std::size_t before = peer.received.size();
  drive.stop(t);
  peer.step();
  expect_stopped_since(before);
  EXPECT_EQ(drive.state(), DriveState::kDisabled);
}

TEST_F(OdriveStopTest, BusOffStopGoesOutAsSoonAsTheBusIsBack) {
  bring_up();
  drive_at(1.0, 5);
  const std::size_t before = peer.received.size();
  robot.set_state(CanBusState::kBusOff);
  cycle();
  ASSERT_EQ(drive.state(), DriveState::kLost);
  peer.step();
  EXPECT_EQ(peer.received.size(), before);  // nothing while bus-off
  robot.set_state(CanBusState::kActive);
  cycle(nullptr, false);
  expect_stopped_since(before);
}

class CanopenStopTest : public ::testing::Test {
 protected:
  CanopenStopTest() : robot(net.endpoint()), drives_ep(net.endpoint()), drive(robot, CanopenConfig{}), drives(drives_ep, 1, 2) {}
  void run(int ms, const double* cmd = nullptr) {
    for (int i = 0; i < ms; ++i) {
      t += kMs;
      drives.step(t);
      drive.poll(t);
      if (cmd != nullptr && i % 20 == 0) drive.command(cmd, t);
    }
    drives.step(t);
  }
  void bring_up() {
    drive.start(t);
    run(200);
    ASSERT_EQ(drive.state(), DriveState::kReady) << drive.fault_reason();
  }
  // Both drives: the last RPDO received is quick stop with target 0.
  void expect_quick_stopped() {
    for (int i = 0; i < 2; ++i) {
      const auto& d = drives.drive(i);
      ASSERT_FALSE(d.controlwords.empty());
      EXPECT_EQ(d.controlwords.back(), canopen::kCwQuickStop) << "drive " << i;
      EXPECT_EQ(d.targets.back(), 0) << "drive " << i;
    }
  }
  FakeCanNetwork net;
  FakeCanEndpoint& robot;
  FakeCanEndpoint& drives_ep;
  CanopenDrive drive;
  FakeCia402Pair drives;
  std::int64_t t = 0;
};

TEST_F(CanopenStopTest, HeartbeatLossQuickStopsBothDrivesWithZero) {
  bring_up();
  const double cmd[2] = {1.0, 1.0};
  run(100, cmd);
  drives.silent = true;  // they still receive, they no longer send
  run(400, cmd);
  ASSERT_EQ(drive.state(), DriveState::kLost);
  expect_quick_stopped();
}

TEST_F(CanopenStopTest, EmcyOnTheRightDriveQuickStopsTheLeftToo) {
  bring_up();
  const double cmd[2] = {1.0, 1.0};
  run(100, cmd);
  drives_ep.send(canopen::encode_emcy(2, canopen::Emcy{0x2310, 0x03, {}}));
  run(1);
  ASSERT_EQ(drive.state(), DriveState::kFault);
  expect_quick_stopped();
}

TEST_F(CanopenStopTest, ZeroCommandWhileNotReadyIsAQuickStopNonZeroIsRefused) {
  bring_up();
  drives.silent = true;
  run(400);
  ASSERT_EQ(drive.state(), DriveState::kLost);
  for (int i = 0; i < 2; ++i) drives.drive(i).controlwords.clear(), drives.drive(i).targets.clear();
  const double fwd[2] = {0.5, 0.5}, zero[2] = {0.0, 0.0};
  drive.command(fwd, t);
  drives.step(t);
  EXPECT_TRUE(drives.drive(0).controlwords.empty());
  drive.command(zero, t);
  drives.step(t);
  expect_quick_stopped();
}

}  // namespace
}  // namespace stereonav::hal
