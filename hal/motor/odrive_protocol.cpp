// ODrive CAN Simple codec. Layouts: docs/can.md (ODrive "CAN Protocol", v0.5.6 and v0.6.x).
#include "stereonav/hal/motor/odrive_protocol.h"

#include "le_bytes.h"

namespace stereonav::hal::odrive {
namespace {

CanFrame frame(std::uint8_t node, Cmd cmd, std::uint8_t len) {
  CanFrame f;
  f.id = make_id(node, cmd);
  f.len = len;
  return f;
}

// A data frame with a standard id of this command and exactly `len` bytes.
bool matches(const CanFrame& f, Cmd cmd, std::uint8_t len) {
  return !f.extended && !f.rtr && f.id <= 0x7FF && cmd_of(f.id) == static_cast<std::uint8_t>(cmd) &&
         f.len == len;
}

}  // namespace

CanFrame encode_set_axis_state(std::uint8_t node_id, AxisState state) {
  CanFrame f = frame(node_id, Cmd::kSetAxisState, 4);
  le::put_u32(f.data, static_cast<std::uint32_t>(state));
  return f;
}

CanFrame encode_set_controller_mode(std::uint8_t node_id, ControlMode control, InputMode input) {
  CanFrame f = frame(node_id, Cmd::kSetControllerMode, 8);
  le::put_u32(f.data, static_cast<std::uint32_t>(control));
  le::put_u32(f.data + 4, static_cast<std::uint32_t>(input));
  return f;
}

CanFrame encode_set_input_vel(std::uint8_t node_id, float vel_turns_s, float torque_ff_nm) {
  CanFrame f = frame(node_id, Cmd::kSetInputVel, 8);
  le::put_f32(f.data, vel_turns_s);
  le::put_f32(f.data + 4, torque_ff_nm);
  return f;
}

CanFrame encode_clear_errors(std::uint8_t node_id) {
  CanFrame f = frame(node_id, Cmd::kClearErrors, 1);
  f.data[0] = 0;  // 0.6.x: identify = 0; 0.5.x ignores the payload
  return f;
}

CanFrame encode_sdo_write_u32(std::uint8_t node_id, std::uint16_t endpoint_id, std::uint32_t value) {
  CanFrame f = frame(node_id, Cmd::kRxSdo, 8);
  f.data[0] = 1;  // opcode: write
  le::put_u16(f.data + 1, endpoint_id);
  f.data[3] = 0;
  le::put_u32(f.data + 4, value);
  return f;
}

CanFrame encode_sdo_write_f32(std::uint8_t node_id, std::uint16_t endpoint_id, float value) {
  CanFrame f = encode_sdo_write_u32(node_id, endpoint_id, 0);
  le::put_f32(f.data + 4, value);
  return f;
}

CanFrame encode_sdo_read(std::uint8_t node_id, std::uint16_t endpoint_id) {
  CanFrame f = encode_sdo_write_u32(node_id, endpoint_id, 0);
  f.data[0] = 0;  // opcode: read
  return f;
}

bool decode_tx_sdo(const CanFrame& f, std::uint8_t* node_id, std::uint16_t* endpoint_id, std::uint32_t* value) {
  if (!matches(f, Cmd::kTxSdo, 8)) return false;
  *node_id = node_of(f.id);
  *endpoint_id = le::get_u16(f.data + 1);
  *value = le::get_u32(f.data + 4);
  return true;
}

bool decode_heartbeat(const CanFrame& f, FirmwareLine fw, std::uint8_t* node_id, Heartbeat* out) {
  if (!matches(f, Cmd::kHeartbeat, 8)) return false;
  Heartbeat hb;
  hb.axis_error = le::get_u32(f.data);
  hb.axis_state = static_cast<AxisState>(f.data[4]);
  hb.byte5 = f.data[5];
  hb.byte6 = f.data[6];
  hb.byte7 = f.data[7];
  if (fw == FirmwareLine::kV05) {
    hb.trajectory_done = (f.data[7] & 0x80) != 0;
    hb.procedure_result = 0;
  } else {
    hb.procedure_result = f.data[5];
    hb.trajectory_done = (f.data[6] & 0x01) != 0;
  }
  *node_id = node_of(f.id);
  *out = hb;
  return true;
}

bool decode_encoder_estimates(const CanFrame& f, std::uint8_t* node_id, EncoderEstimates* out) {
  if (!matches(f, Cmd::kGetEncoderEstimates, 8)) return false;
  *node_id = node_of(f.id);
  out->pos_turns = le::get_f32(f.data);
  out->vel_turns_s = le::get_f32(f.data + 4);
  return true;
}

bool decode_set_axis_state(const CanFrame& f, std::uint8_t* node_id, std::uint32_t* requested_state) {
  if (!matches(f, Cmd::kSetAxisState, 4) && !matches(f, Cmd::kSetAxisState, 8)) return false;
  *node_id = node_of(f.id);
  *requested_state = le::get_u32(f.data);
  return true;
}

bool decode_set_controller_mode(const CanFrame& f, std::uint8_t* node_id, std::uint32_t* control,
                                std::uint32_t* input) {
  if (!matches(f, Cmd::kSetControllerMode, 8)) return false;
  *node_id = node_of(f.id);
  *control = le::get_u32(f.data);
  *input = le::get_u32(f.data + 4);
  return true;
}

bool decode_set_input_vel(const CanFrame& f, std::uint8_t* node_id, float* vel_turns_s, float* torque_ff_nm) {
  if (!matches(f, Cmd::kSetInputVel, 8)) return false;
  *node_id = node_of(f.id);
  *vel_turns_s = le::get_f32(f.data);
  *torque_ff_nm = le::get_f32(f.data + 4);
  return true;
}

CanFrame encode_heartbeat(std::uint8_t node_id, FirmwareLine fw, const Heartbeat& hb) {
  CanFrame f = frame(node_id, Cmd::kHeartbeat, 8);
  le::put_u32(f.data, hb.axis_error);
  f.data[4] = static_cast<std::uint8_t>(hb.axis_state);
  if (fw == FirmwareLine::kV05) {
    f.data[5] = hb.byte5;
    f.data[6] = hb.byte6;
    f.data[7] = static_cast<std::uint8_t>((hb.byte7 & 0x7F) | (hb.trajectory_done ? 0x80 : 0));
  } else {
    f.data[5] = hb.procedure_result;
    f.data[6] = hb.trajectory_done ? 1 : 0;
    f.data[7] = 0;
  }
  return f;
}

CanFrame encode_encoder_estimates(std::uint8_t node_id, const EncoderEstimates& e) {
  CanFrame f = frame(node_id, Cmd::kGetEncoderEstimates, 8);
  le::put_f32(f.data, e.pos_turns);
  le::put_f32(f.data + 4, e.vel_turns_s);
  return f;
}

}  // namespace stereonav::hal::odrive
