// Every 11-bit id, with random lengths, payloads and flags, thrown at both drivers while they are
// ready: nothing crashes (ASan/UBSan build), poll() sends nothing while the drive stays ready and
// only the stop (zero + IDLE / quick stop, to the configured nodes) when a frame makes it leave
// ready, and command() sends exactly the setpoint frames of the configured nodes (plus, for
// CANopen, our heartbeat) or nothing.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "can_test_peer.h"
#include "stereonav/hal/motor/canopen_drive.h"
#include "stereonav/hal/motor/odrive_drive.h"

namespace stereonav::hal {
namespace {

using test::drain;
constexpr std::int64_t kMs = 1000000;
constexpr int kFramesPerId = 4;

CanFrame random_frame(std::mt19937& rng, std::uint32_t id) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(rng() % 9);
  f.rtr = rng() % 16 == 0;
  f.extended = rng() % 16 == 0;
  for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
  return f;
}

TEST(DriveRandomFrames, OdriveDriveSendsNothingUnexpected) {
  FakeCanNetwork net;
  auto& robot = net.endpoint();
  auto& peer = net.endpoint();
  OdriveConfig cfg;
  cfg.node_id[0] = 5;
  cfg.node_id[1] = 6;
  cfg.watchdog_enabled = false;  // its arming is tested in test_odrive_drive (here: frames only)
  OdriveDrive drive(robot, cfg);
  std::mt19937 rng(12345);
  std::int64_t t = 0;
  int restarts = 0;
  std::uint64_t setpoint_frames = 0;
  auto bring_up = [&] {
    drive.start(t);
    for (std::uint8_t n : cfg.node_id) {
      odrive::Heartbeat hb;
      hb.axis_state = odrive::AxisState::kClosedLoopControl;
      peer.send(odrive::encode_heartbeat(n, odrive::FirmwareLine::kV06, hb));
    }
    drive.poll(t);
    ASSERT_EQ(drive.state(), DriveState::kReady);
    drain(peer);
  };
  bring_up();
  for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
    for (int k = 0; k < kFramesPerId; ++k) {
      t += kMs;
      peer.send(random_frame(rng, id));
      drive.poll(t);
      const auto polled = drain(peer);
      if (drive.state() == DriveState::kReady) {
        ASSERT_TRUE(polled.empty()) << "poll() sent something after id 0x" << std::hex << id;
      }
      for (const CanFrame& f : polled) {  // the stop of a drive that left ready, nothing else
        const bool zero = f == odrive::encode_set_input_vel(5, 0.0f, 0.0f) || f == odrive::encode_set_input_vel(6, 0.0f, 0.0f);
        const bool idle = f == odrive::encode_set_axis_state(5, odrive::AxisState::kIdle) ||
                          f == odrive::encode_set_axis_state(6, odrive::AxisState::kIdle);
        ASSERT_TRUE(zero || idle) << "poll() sent id 0x" << std::hex << f.id << " after id 0x" << id;
      }
      const double v[2] = {0.25, -0.5};
      const bool ready = drive.state() == DriveState::kReady;
      drive.command(v, t);
      const auto sent = drain(peer);
      if (ready) {
        ASSERT_EQ(sent.size(), 2u);
        EXPECT_EQ(sent[0], odrive::encode_set_input_vel(5, 0.25f, 0.0f));
        EXPECT_EQ(sent[1], odrive::encode_set_input_vel(6, -0.5f, 0.0f));
        setpoint_frames += 2;
      } else {
        ASSERT_TRUE(sent.empty());
        ++restarts;
        bring_up();  // random heartbeats may carry errors: a fault is the right answer; go on
      }
    }
  }
  EXPECT_GT(setpoint_frames, 0u);
  RecordProperty("restarts", restarts);
}

TEST(DriveRandomFrames, CanopenDriveSendsNothingUnexpected) {
  FakeCanNetwork net;
  auto& robot = net.endpoint();
  auto& drives_ep = net.endpoint();
  auto& monitor = net.endpoint();
  CanopenConfig cfg;
  CanopenDrive drive(robot, cfg);
  test::FakeCia402Pair drives(drives_ep, cfg.node_id[0], cfg.node_id[1]);
  std::mt19937 rng(6789);
  std::int64_t t = 0;
  auto bring_up = [&] {
    for (int i = 0; i < 2; ++i) drives.drive(i).statusword = 0x0250;
    drive.start(t);
    for (int i = 0; i < 300 && drive.state() != DriveState::kReady; ++i) {
      t += kMs;
      drives.step(t);
      drive.poll(t);
    }
    ASSERT_EQ(drive.state(), DriveState::kReady) << drive.fault_reason();
    drain(monitor);
  };
  bring_up();
  for (std::uint32_t id = 0; id <= 0x7FF; ++id) {
    for (int k = 0; k < kFramesPerId; ++k) {
      t += kMs;
      drives_ep.send(random_frame(rng, id));
      drain(monitor);  // the random frame itself
      const std::uint64_t sent_before = robot.counters().sent;
      drive.poll(t);
      if (drive.state() == DriveState::kReady) {
        ASSERT_EQ(robot.counters().sent, sent_before) << "poll() sent after id 0x" << std::hex << id;
      }
      for (const CanFrame& f : drain(monitor)) {  // the stop of a drive that left ready, nothing else
        std::uint8_t n = 0;
        canopen::Rpdo1 r;
        ASSERT_TRUE(canopen::decode_rpdo1(f, &n, &r)) << "poll() sent id 0x" << std::hex << f.id;
        EXPECT_EQ(r.controlword, canopen::kCwQuickStop);
        EXPECT_EQ(r.target_velocity, 0);
      }
      const double v[2] = {0.25, -0.5};
      const bool ready = drive.state() == DriveState::kReady;
      drive.command(v, t);
      const auto sent = drain(monitor);
      if (ready) {
        ASSERT_GE(sent.size(), 2u);
        ASSERT_LE(sent.size(), 3u);
        EXPECT_EQ(sent[0].id, 0x200u + cfg.node_id[0]);
        EXPECT_EQ(sent[1].id, 0x200u + cfg.node_id[1]);
        if (sent.size() == 3) {
          EXPECT_EQ(sent[2].id, 0x700u + cfg.master_node_id);
        }
      } else {
        ASSERT_TRUE(sent.empty());
        drain(drives_ep);
        bring_up();
      }
    }
    // Keep the scripted drives' heartbeats and TPDOs flowing between ids.
    drives.step(t);
  }
}

}  // namespace
}  // namespace stereonav::hal
