// ODrive CAN Simple codec against byte vectors from ODrive's "CAN Protocol" documentation
// (message table: id = node_id << 5 | cmd_id, little-endian payloads; docs/can.md lists them).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stereonav/hal/motor/odrive_protocol.h"

namespace stereonav::hal::odrive {
namespace {

std::vector<int> bytes(const CanFrame& f) { return std::vector<int>(f.data, f.data + f.len); }

CanFrame make(std::uint32_t id, std::vector<std::uint8_t> d) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) f.data[i] = d[i];
  return f;
}

TEST(OdriveProtocol, IdIsNodeShiftedFiveOrCommand) {
  EXPECT_EQ(make_id(0, Cmd::kSetInputVel), 0x00Du);
  EXPECT_EQ(make_id(1, Cmd::kSetInputVel), 0x02Du);   // the docs' node 1 example
  EXPECT_EQ(make_id(3, Cmd::kHeartbeat), 0x061u);
  EXPECT_EQ(make_id(0x3F, Cmd::kClearErrors), 0x7F8u);
  EXPECT_EQ(node_of(0x061), 3);
  EXPECT_EQ(cmd_of(0x061), 0x01);
}

TEST(OdriveProtocol, SetAxisStateClosedLoopMatchesDocs) {
  // Docs: Set_Axis_State (0x07), Axis_Requested_State uint32 at byte 0; CLOSED_LOOP_CONTROL = 8.
  const CanFrame f = encode_set_axis_state(0, AxisState::kClosedLoopControl);
  EXPECT_EQ(f.id, 0x007u);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x08, 0x00, 0x00, 0x00}));
  EXPECT_FALSE(f.rtr);
  EXPECT_FALSE(f.extended);
}

TEST(OdriveProtocol, SetControllerModeVelocityRampMatchesDocs) {
  // Control_Mode uint32 @0 (VELOCITY_CONTROL = 2), Input_Mode uint32 @4 (VEL_RAMP = 2).
  const CanFrame f = encode_set_controller_mode(1, ControlMode::kVelocity, InputMode::kVelRamp);
  EXPECT_EQ(f.id, 0x02Bu);
  EXPECT_EQ(bytes(f), (std::vector<int>{2, 0, 0, 0, 2, 0, 0, 0}));
  const CanFrame p = encode_set_controller_mode(1, ControlMode::kVelocity, InputMode::kPassthrough);
  EXPECT_EQ(bytes(p), (std::vector<int>{2, 0, 0, 0, 1, 0, 0, 0}));
}

TEST(OdriveProtocol, SetInputVelIsTwoLittleEndianFloats) {
  // Input_Vel float32 @0, Input_Torque_FF float32 @4: 1.0f = 0x3F800000, -2.5f = 0xC0200000.
  const CanFrame f = encode_set_input_vel(0, 1.0f, 0.0f);
  EXPECT_EQ(f.id, 0x00Du);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x00, 0x00, 0x80, 0x3F, 0, 0, 0, 0}));
  const CanFrame g = encode_set_input_vel(1, -2.5f, 0.25f);  // 0.25f = 0x3E800000
  EXPECT_EQ(bytes(g), (std::vector<int>{0x00, 0x00, 0x20, 0xC0, 0x00, 0x00, 0x80, 0x3E}));
  std::uint8_t n;
  float v, t;
  ASSERT_TRUE(decode_set_input_vel(g, &n, &v, &t));
  EXPECT_EQ(n, 1);
  EXPECT_EQ(v, -2.5f);
  EXPECT_EQ(t, 0.25f);
}

TEST(OdriveProtocol, ClearErrorsIsOneZeroByte) {
  const CanFrame f = encode_clear_errors(2);
  EXPECT_EQ(f.id, (2u << 5) | 0x18u);
  EXPECT_EQ(bytes(f), (std::vector<int>{0}));
}

TEST(OdriveProtocol, RxSdoWriteLayout) {
  // 0.6.x RxSdo: opcode u8 (1 = write) @0, endpoint_id u16 @1, reserved @3, value @4.
  const CanFrame f = encode_sdo_write_f32(0, 0x0123, 0.5f);  // 0.5f = 0x3F000000
  EXPECT_EQ(f.id, 0x004u);
  EXPECT_EQ(bytes(f), (std::vector<int>{1, 0x23, 0x01, 0, 0x00, 0x00, 0x00, 0x3F}));
}

TEST(OdriveProtocol, HeartbeatV06DecodesErrorStateProcedureAndTrajectory) {
  // Axis_Error u32 @0 = WATCHDOG_TIMER_EXPIRED (0x01000000), Axis_State u8 @4 = IDLE,
  // Procedure_Result u8 @5 = 2, Trajectory_Done_Flag bit 0 of byte 6.
  const CanFrame f = make(0x021, {0x00, 0x00, 0x00, 0x01, 0x01, 0x02, 0x01, 0x00});
  std::uint8_t n;
  Heartbeat hb;
  ASSERT_TRUE(decode_heartbeat(f, FirmwareLine::kV06, &n, &hb));
  EXPECT_EQ(n, 1);
  EXPECT_EQ(hb.axis_error, kV06ErrorWatchdogTimerExpired);
  EXPECT_EQ(hb.axis_state, AxisState::kIdle);
  EXPECT_EQ(hb.procedure_result, 2);
  EXPECT_TRUE(hb.trajectory_done);
}

TEST(OdriveProtocol, HeartbeatV05DecodesErrorStateAndTrajectoryBit) {
  // 0.5.x: AXIS_ERROR_WATCHDOG_TIMER_EXPIRED = 0x800, state CLOSED_LOOP_CONTROL, byte 7 bit 7.
  const CanFrame f = make(0x001, {0x00, 0x08, 0x00, 0x00, 0x08, 0x00, 0x00, 0x80});
  std::uint8_t n;
  Heartbeat hb;
  ASSERT_TRUE(decode_heartbeat(f, FirmwareLine::kV05, &n, &hb));
  EXPECT_EQ(n, 0);
  EXPECT_EQ(hb.axis_error, kV05AxisErrorWatchdogTimerExpired);
  EXPECT_EQ(hb.axis_state, AxisState::kClosedLoopControl);
  EXPECT_TRUE(hb.trajectory_done);
  EXPECT_EQ(encode_heartbeat(0, FirmwareLine::kV05, hb), f);
}

TEST(OdriveProtocol, EncoderEstimatesDecodeTwoFloats) {
  // Pos_Estimate f32 @0 = 1.5 (0x3FC00000) turns, Vel_Estimate f32 @4 = -0.5 (0xBF000000) turns/s.
  const CanFrame f = make(0x009, {0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x00, 0xBF});
  std::uint8_t n;
  EncoderEstimates e;
  ASSERT_TRUE(decode_encoder_estimates(f, &n, &e));
  EXPECT_EQ(e.pos_turns, 1.5f);
  EXPECT_EQ(e.vel_turns_s, -0.5f);
  EXPECT_EQ(encode_encoder_estimates(0, e), f);
}

TEST(OdriveProtocol, DecodersRefuseWrongLengthRtrExtendedAndOtherCommands) {
  std::uint8_t n;
  Heartbeat hb;
  EncoderEstimates e;
  CanFrame f = make(0x001, {0, 0, 0, 0, 8, 0, 0});  // 7 bytes
  EXPECT_FALSE(decode_heartbeat(f, FirmwareLine::kV06, &n, &hb));
  f = make(0x001, {0, 0, 0, 0, 8, 0, 0, 0});
  f.rtr = true;
  EXPECT_FALSE(decode_heartbeat(f, FirmwareLine::kV06, &n, &hb));
  f.rtr = false;
  f.extended = true;
  EXPECT_FALSE(decode_heartbeat(f, FirmwareLine::kV06, &n, &hb));
  f.extended = false;
  EXPECT_FALSE(decode_encoder_estimates(f, &n, &e));  // a heartbeat is no encoder frame
  f.id = 0x801;  // beyond 11 bits
  EXPECT_FALSE(decode_heartbeat(f, FirmwareLine::kV06, &n, &hb));
}

}  // namespace
}  // namespace stereonav::hal::odrive
