// ODrive "CAN Simple" frames: pure encode/decode, no state, no bus. Facts from ODrive's
// documentation "CAN Protocol" (docs.odriverobotics.com, v0.5.6 can-protocol and v/latest
// manual/can-protocol) and the firmware's DBC files; see docs/can.md for the table and sources.
//
// 11-bit id = node_id << 5 | cmd_id (node 0..63). Payloads are little-endian; floats are IEEE-754
// float32. Decoders take any frame and return false unless id, length and flags match exactly.
#pragma once

#include <cstdint>

#include "stereonav/hal/can_bus.h"

namespace stereonav::hal::odrive {

constexpr std::uint8_t kMaxNodeId = 0x3F;

enum class Cmd : std::uint8_t {
  kGetVersion = 0x00,
  kHeartbeat = 0x01,           // ODrive -> host, cyclic (heartbeat_msg_rate_ms, default 100 ms)
  kEstop = 0x02,
  kRxSdo = 0x04,               // 0.6.x: host writes/reads an endpoint by id
  kTxSdo = 0x05,               // 0.6.x: ODrive's reply to kRxSdo
  kSetAxisState = 0x07,        // requested_state u32
  kGetEncoderEstimates = 0x09, // ODrive -> host, cyclic (encoder_msg_rate_ms, default 10 ms): pos f32, vel f32
  kSetControllerMode = 0x0B,   // control_mode u32, input_mode u32
  kSetInputVel = 0x0D,         // vel f32 (turns/s), torque_ff f32 (Nm)
  kClearErrors = 0x18,
};

enum class AxisState : std::uint8_t {
  kUndefined = 0,
  kIdle = 1,
  kStartupSequence = 2,
  kFullCalibrationSequence = 3,
  kMotorCalibration = 4,
  kEncoderIndexSearch = 6,
  kEncoderOffsetCalibration = 7,
  kClosedLoopControl = 8,
};

enum class ControlMode : std::uint32_t { kVoltage = 0, kTorque = 1, kVelocity = 2, kPosition = 3 };
enum class InputMode : std::uint32_t { kInactive = 0, kPassthrough = 1, kVelRamp = 2 };

// Which firmware family's heartbeat layout bytes 5..7 follow (bytes 0..4 are the same).
enum class FirmwareLine : std::uint8_t {
  kV05,  // 0.5.x: byte 5 motor error flag, 6 encoder error flag, 7 controller error flag | trajectory_done << 7
  kV06,  // 0.6.x: byte 5 procedure_result, byte 6 bit 0 trajectory_done, byte 7 reserved
};

// The axis error bit that the watchdog sets when it expires (it also drops the axis to IDLE).
constexpr std::uint32_t kV05AxisErrorWatchdogTimerExpired = 0x00000800;  // AXIS_ERROR_WATCHDOG_TIMER_EXPIRED
constexpr std::uint32_t kV06ErrorWatchdogTimerExpired = 0x01000000;      // ODriveError.WATCHDOG_TIMER_EXPIRED
constexpr std::uint32_t watchdog_error_bit(FirmwareLine fw) {
  return fw == FirmwareLine::kV05 ? kV05AxisErrorWatchdogTimerExpired : kV06ErrorWatchdogTimerExpired;
}

constexpr std::uint32_t make_id(std::uint8_t node_id, Cmd cmd) {
  return (static_cast<std::uint32_t>(node_id & kMaxNodeId) << 5) | static_cast<std::uint32_t>(cmd);
}
constexpr std::uint8_t node_of(std::uint32_t id) { return static_cast<std::uint8_t>((id >> 5) & kMaxNodeId); }
constexpr std::uint8_t cmd_of(std::uint32_t id) { return static_cast<std::uint8_t>(id & 0x1F); }

struct Heartbeat {
  std::uint32_t axis_error = 0;
  AxisState axis_state = AxisState::kUndefined;  // raw byte kept as is (unknown values stay unknown)
  std::uint8_t byte5 = 0, byte6 = 0, byte7 = 0;  // raw: meaning depends on FirmwareLine
  bool trajectory_done = false;                  // decoded per FirmwareLine
  std::uint8_t procedure_result = 0;             // 0.6.x only (0 on 0.5.x)
};

struct EncoderEstimates {
  float pos_turns = 0.0f;
  float vel_turns_s = 0.0f;
};

// --- host -> ODrive ---
CanFrame encode_set_axis_state(std::uint8_t node_id, AxisState state);
CanFrame encode_set_controller_mode(std::uint8_t node_id, ControlMode control, InputMode input);
CanFrame encode_set_input_vel(std::uint8_t node_id, float vel_turns_s, float torque_ff_nm);
// One byte, 0: 0.6.x reads it as `identify` (0 = off); 0.5.x ignores the payload.
CanFrame encode_clear_errors(std::uint8_t node_id);
// 0.6.x RxSdo write: opcode 1, endpoint_id u16, reserved u8, value (4 bytes LE). Endpoint ids are
// firmware-build specific (flat_endpoints.json of the exact firmware): they come from config.
CanFrame encode_sdo_write_u32(std::uint8_t node_id, std::uint16_t endpoint_id, std::uint32_t value);
CanFrame encode_sdo_write_f32(std::uint8_t node_id, std::uint16_t endpoint_id, float value);
// 0.6.x RxSdo read: opcode 0, endpoint_id u16, reserved, 4 zero bytes; answered by a TxSdo.
CanFrame encode_sdo_read(std::uint8_t node_id, std::uint16_t endpoint_id);

// --- ODrive -> host (and the simulator's view of host -> ODrive) ---
bool decode_heartbeat(const CanFrame& f, FirmwareLine fw, std::uint8_t* node_id, Heartbeat* out);
bool decode_encoder_estimates(const CanFrame& f, std::uint8_t* node_id, EncoderEstimates* out);
bool decode_set_axis_state(const CanFrame& f, std::uint8_t* node_id, std::uint32_t* requested_state);
bool decode_set_controller_mode(const CanFrame& f, std::uint8_t* node_id, std::uint32_t* control,
                                std::uint32_t* input);
bool decode_set_input_vel(const CanFrame& f, std::uint8_t* node_id, float* vel_turns_s, float* torque_ff_nm);
// 0.6.x TxSdo (the ODrive's answer to an RxSdo read): reserved u8, endpoint_id u16 @1, reserved
// u8 @3, value @4 (4 raw bytes, little-endian; a bool is byte 4). 8 bytes exactly.
bool decode_tx_sdo(const CanFrame& f, std::uint8_t* node_id, std::uint16_t* endpoint_id, std::uint32_t* value);
CanFrame encode_heartbeat(std::uint8_t node_id, FirmwareLine fw, const Heartbeat& hb);
CanFrame encode_encoder_estimates(std::uint8_t node_id, const EncoderEstimates& e);

}  // namespace stereonav::hal::odrive
