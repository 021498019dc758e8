// CanopenDrive's WheelDrive contract on the fake bus against a scripted CiA 402 drive pair, on
// injected time.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "can_test_peer.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/motor/canopen_drive.h"

namespace stereonav::hal {
namespace {

using test::drain;
using test::FakeCia402Pair;
constexpr std::int64_t kMs = 1000000;

class CanopenDriveTest : public ::testing::Test {
 protected:
  CanopenDriveTest() : robot(net.endpoint()), drives_ep(net.endpoint()), monitor(net.endpoint()),
                       drive(robot, cfg()), drives(drives_ep, 1, 2) {}
  static CanopenConfig cfg() {
    CanopenConfig c;
    c.vel_units_per_turn_s = 1000.0;
    c.pos_units_per_turn = 100.0;
    return c;
  }
  // Runs drive + drives for `ms` milliseconds in 1 ms steps from t_; returns the end time.
  void run(int ms) {
    for (int i = 0; i < ms; ++i) {
      t_ += kMs;
      drives.step(t_);
      drive.poll(t_);
    }
  }
  void bring_up() {
    drive.start(t_);
    run(200);
    ASSERT_EQ(drive.state(), DriveState::kReady) << drive.fault_reason();
    drain(monitor);
  }

  FakeCanNetwork net;
  FakeCanEndpoint& robot;
  FakeCanEndpoint& drives_ep;
  FakeCanEndpoint& monitor;
  CanopenDrive drive;
  FakeCia402Pair drives;
  std::int64_t t_ = 0;
};

TEST_F(CanopenDriveTest, StartConfiguresProfileVelocityWatchdogAndPdosThenEnables) {
  bring_up();
  for (int i = 0; i < 2; ++i) {
    const auto& d = drives.drive(i);
    ASSERT_FALSE(d.sdo_writes.empty());
    EXPECT_EQ(d.sdo_writes.front(), 0x606000u);  // modes of operation first
    EXPECT_NE(std::find(d.sdo_writes.begin(), d.sdo_writes.end(), 0x101601u), d.sdo_writes.end());
    EXPECT_EQ(d.consumer_heartbeat, (0x7Fu << 16) | 250u);  // watching us, 250 ms
    EXPECT_EQ(d.nmt, canopen::NmtState::kOperational);
    // shutdown -> switch on -> enable operation, in that order.
    ASSERT_GE(d.controlwords.size(), 3u);
    EXPECT_EQ(d.controlwords[0], canopen::kCwShutdown);
    EXPECT_EQ(d.controlwords[1], canopen::kCwSwitchOn);
    EXPECT_EQ(d.controlwords[2], canopen::kCwEnableOperation);
    EXPECT_EQ(d.statusword & 0x6F, 0x27);
  }
}

TEST_F(CanopenDriveTest, WatchdogObjectsAreWrittenThenReadBack) {
  bring_up();
  for (int i = 0; i < 2; ++i) {
    const auto& d = drives.drive(i);
    EXPECT_EQ(d.objects.at(0x600700u), 3u);  // abort connection option: quick stop
    ASSERT_EQ(d.sdo_reads.size(), 2u);
    EXPECT_EQ(d.sdo_reads[0], 0x101601u);
    EXPECT_EQ(d.sdo_reads[1], 0x600700u);
  }
}

TEST_F(CanopenDriveTest, ConsumerHeartbeatReadBackDifferentRefusesToArm) {
  drives.upload_override[0x101601u] = 0;  // the drive kept no consumer entry
  drive.start(0);
  run(200);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "left drive: heartbeat consumer 0x1016:1 read back differs");
  EXPECT_TRUE(drives.drive(0).controlwords.empty());  // never enabled
}

TEST_F(CanopenDriveTest, AbortOptionReadBackDifferentRefusesToArm) {
  drives.upload_override[0x600700u] = 0;  // "no action"
  drive.start(0);
  run(200);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "left drive: abort connection option 0x6007 read back differs");
}

TEST_F(CanopenDriveTest, WatchdogOffLeavesTheObjectsAlone) {
  CanopenConfig c = cfg();
  c.watchdog_enabled = false;
  CanopenDrive d(robot, c);
  d.start(t_);
  for (int i = 0; i < 200; ++i) {
    t_ += kMs;
    drives.step(t_);
    d.poll(t_);
  }
  EXPECT_EQ(d.state(), DriveState::kReady) << d.fault_reason();
  EXPECT_EQ(drives.drive(0).objects.count(0x101601u), 0u);
  EXPECT_EQ(drives.drive(0).objects.count(0x600700u), 0u);
  EXPECT_TRUE(drives.drive(0).sdo_reads.empty());
}

TEST_F(CanopenDriveTest, DriveInFaultAtStartIsFaultWithoutClearErrors) {
  drives.drive(1).statusword = 0x0218;  // Fault
  drive.start(0);
  run(300);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "right drive: CiA 402 fault at start (not reset without --clear-errors)");
  const auto& cws = drives.drive(1).controlwords;
  EXPECT_EQ(std::find(cws.begin(), cws.end(), canopen::kCwFaultReset), cws.end());
}

TEST_F(CanopenDriveTest, SdoAbortIsFault) {
  drives.abort_sdo = true;
  drive.start(0);
  run(50);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "left drive: SDO setup write refused");
}

TEST_F(CanopenDriveTest, SilentDrivesTimeOutTheStart) {
  drives.silent = true;
  drive.start(0);
  run(3001);
  EXPECT_EQ(drive.state(), DriveState::kFault);
}

TEST_F(CanopenDriveTest, CommandSendsScaledTargetVelocityWithEnableOperation) {
  bring_up();
  const double v[2] = {1.5, -0.25};
  drive.command(v, t_);
  const auto sent = drain(monitor);
  ASSERT_GE(sent.size(), 2u);
  EXPECT_EQ(sent[0], canopen::encode_rpdo1(1, canopen::Rpdo1{0x000F, 1500}));
  EXPECT_EQ(sent[1], canopen::encode_rpdo1(2, canopen::Rpdo1{0x000F, -250}));
  run(20);
  EXPECT_NEAR(drive.feedback().vel_turns_s[0], 1.5, 1e-9);
  EXPECT_TRUE(drive.feedback().valid);
}

TEST_F(CanopenDriveTest, OurHeartbeatGoesOutOnlyFromCommand) {
  bring_up();
  const auto is_master_hb = [](const CanFrame& f) { return f.id == 0x77F; };
  const auto is_rpdo = [](const CanFrame& f) { return f.id == 0x201 || f.id == 0x202; };
  for (int i = 0; i < 50; ++i) {  // 1 s of polling only (drained often: the monitor queue is finite)
    run(20);
    const auto sent = drain(monitor);
    EXPECT_EQ(std::count_if(sent.begin(), sent.end(), is_master_hb), 0);
    EXPECT_EQ(std::count_if(sent.begin(), sent.end(), is_rpdo), 0);
  }
  const double v[2] = {0.0, 0.0};
  long heartbeats = 0;
  for (int i = 0; i < 50; ++i) {  // 1 s of commands at 50 Hz
    drive.command(v, t_);
    run(20);
    const auto sent = drain(monitor);
    heartbeats += std::count_if(sent.begin(), sent.end(), is_master_hb);
  }
  EXPECT_EQ(heartbeats, 20);  // every 50 ms on average
}

TEST_F(CanopenDriveTest, HeartbeatLossIsLostAndRecovers) {
  bring_up();
  drives.silent = true;
  run(410);
  EXPECT_EQ(drive.state(), DriveState::kLost);
  drives.silent = false;
  run(110);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST_F(CanopenDriveTest, EmcyIsFaultAndStartWithClearErrorsResetsTheFault) {
  CanopenConfig c = cfg();
  c.clear_errors = true;  // the operator's `--clear-errors`
  CanopenDrive d(robot, c);
  auto run_d = [&](int ms) {
    for (int i = 0; i < ms; ++i) {
      t_ += kMs;
      drives.step(t_);
      d.poll(t_);
    }
  };
  d.start(t_);
  run_d(200);
  ASSERT_EQ(d.state(), DriveState::kReady) << d.fault_reason();
  drives_ep.send(canopen::encode_emcy(2, canopen::Emcy{0x8130, 0x11, {}}));
  run_d(1);
  EXPECT_EQ(d.state(), DriveState::kFault);
  EXPECT_STREQ(d.fault_reason(), "right drive: EMCY");
  EXPECT_EQ(d.last_emcy(1), 0x8130);
  drives.drive(1).statusword = 0x0218;  // the drive sits in Fault
  d.start(t_);
  run_d(300);
  EXPECT_EQ(d.state(), DriveState::kReady) << d.fault_reason();
  const auto& cws = drives.drive(1).controlwords;
  EXPECT_NE(std::find(cws.begin(), cws.end(), canopen::kCwFaultReset), cws.end());
}

TEST_F(CanopenDriveTest, EmcyErrorResetIsNotAFault) {
  bring_up();
  drives_ep.send(canopen::encode_emcy(1, canopen::Emcy{0x0000, 0, {}}));
  run(1);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST_F(CanopenDriveTest, LeavingOperationEnabledIsFault) {
  bring_up();
  drives.drive(0).statusword = 0x0218;
  run(20);
  EXPECT_EQ(drive.state(), DriveState::kFault);
  EXPECT_STREQ(drive.fault_reason(), "left drive: CiA 402 fault");
}

TEST_F(CanopenDriveTest, BusOffIsLostNothingIsSentAndNothingStaleAfterRecovery) {
  bring_up();
  robot.set_state(CanBusState::kBusOff);
  run(1);
  EXPECT_EQ(drive.state(), DriveState::kLost);
  const double v[2] = {1.0, 1.0};
  drive.command(v, t_);
  const auto off = drain(monitor);
  EXPECT_TRUE(std::none_of(off.begin(), off.end(), [](const CanFrame& f) { return f.id == 0x201 || f.id == 0x202; }));
  robot.set_state(CanBusState::kActive);
  run(300);
  EXPECT_EQ(drive.state(), DriveState::kReady) << drive.fault_reason();
  // On recovery: the owed quick stop first, then the enable walk; every target zero.
  const auto sent = drain(monitor);
  std::vector<canopen::Rpdo1> rpdos;
  for (const CanFrame& f : sent) {
    std::uint8_t n = 0;
    canopen::Rpdo1 r;
    if (canopen::decode_rpdo1(f, &n, &r)) rpdos.push_back(r);
  }
  ASSERT_GE(rpdos.size(), 2u);
  EXPECT_EQ(rpdos[0].controlword, canopen::kCwQuickStop);
  for (const auto& r : rpdos) EXPECT_EQ(r.target_velocity, 0);
}

TEST_F(CanopenDriveTest, ControlCycleDoesNotAllocate) {
  bring_up();
  const double v[2] = {0.5, 0.5};
  // The scripted drives record into vectors: reserve so only the driver is measured.
  for (int i = 0; i < 2; ++i) {
    drives.drive(i).controlwords.reserve(4096);
    drives.drive(i).targets.reserve(4096);
  }
  alloc_guard::Scope scope;
  for (int i = 0; i < 200; ++i) {
    drive.command(v, t_);
    for (int k = 0; k < 10; ++k) {
      t_ += kMs;
      drives.step(t_);
      drive.poll(t_);
    }
    CanFrame f;
    while (monitor.receive(f) == CanStatus::kOk) {
    }
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(drive.state(), DriveState::kReady);
}

TEST(CanopenConfigTest, ValidateNamesTheField) {
  CanopenConfig c;
  EXPECT_EQ(validate(c), nullptr);
  c.master_node_id = c.node_id[0];
  EXPECT_NE(validate(c), nullptr);
  c = CanopenConfig{};
  c.consumer_timeout_ms = c.master_heartbeat_ms;
  EXPECT_NE(validate(c), nullptr);
}

}  // namespace
}  // namespace stereonav::hal
