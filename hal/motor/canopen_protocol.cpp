// CANopen CiA 301 / 402 codec. Layouts: docs/can.md (CiA 301 v4.2, CiA 402-2).
#include "stereonav/hal/motor/canopen_protocol.h"

#include "le_bytes.h"

namespace stereonav::hal::canopen {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t len) {
  CanFrame f;
  f.id = id;
  f.len = len;
  return f;
}

// A standard data frame whose id is base + a valid node id; returns the node id or 0.
std::uint8_t node_in(const CanFrame& f, std::uint32_t base) {
  if (f.extended || f.rtr || f.id < base + 1 || f.id > base + 127) return 0;
  return static_cast<std::uint8_t>(f.id - base);
}

}  // namespace

Cia402State decode_statusword(std::uint16_t sw) {
  // CiA 402-2, statusword bits 0..3, 5 (quick stop), 6 (switch on disabled).
  if ((sw & 0x004F) == 0x0000) return Cia402State::kNotReadyToSwitchOn;
  if ((sw & 0x004F) == 0x0040) return Cia402State::kSwitchOnDisabled;
  if ((sw & 0x006F) == 0x0021) return Cia402State::kReadyToSwitchOn;
  if ((sw & 0x006F) == 0x0023) return Cia402State::kSwitchedOn;
  if ((sw & 0x006F) == 0x0027) return Cia402State::kOperationEnabled;
  if ((sw & 0x006F) == 0x0007) return Cia402State::kQuickStopActive;
  if ((sw & 0x004F) == 0x000F) return Cia402State::kFaultReactionActive;
  if ((sw & 0x004F) == 0x0008) return Cia402State::kFault;
  return Cia402State::kUnknown;
}

const char* to_string(Cia402State s) {
  switch (s) {
    case Cia402State::kNotReadyToSwitchOn: return "not_ready_to_switch_on";
    case Cia402State::kSwitchOnDisabled: return "switch_on_disabled";
    case Cia402State::kReadyToSwitchOn: return "ready_to_switch_on";
    case Cia402State::kSwitchedOn: return "switched_on";
    case Cia402State::kOperationEnabled: return "operation_enabled";
    case Cia402State::kQuickStopActive: return "quick_stop_active";
    case Cia402State::kFaultReactionActive: return "fault_reaction_active";
    case Cia402State::kFault: return "fault";
    case Cia402State::kUnknown: return "unknown";
  }
  return "unknown";
}

CanFrame encode_nmt(NmtCommand cmd, std::uint8_t node_id) {
  CanFrame f = frame(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node_id;
  return f;
}

CanFrame encode_sync() { return frame(kSyncId, 0); }

CanFrame encode_heartbeat(std::uint8_t node_id, NmtState state) {
  CanFrame f = frame(kHeartbeatBase + node_id, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

CanFrame encode_sdo_download(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex,
                             std::uint32_t value, std::uint8_t size_bytes) {
  CanFrame f = frame(kSdoRxBase + node_id, 8);
  // Expedited, size indicated: 0x23 | (4 - size) << 2  ->  4: 0x23, 3: 0x27, 2: 0x2B, 1: 0x2F.
  const std::uint8_t size = (size_bytes >= 1 && size_bytes <= 4) ? size_bytes : 4;
  f.data[0] = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
  le::put_u16(f.data + 1, index);
  f.data[3] = subindex;
  le::put_u32(f.data + 4, value);
  // Bytes beyond `size` must not carry data.
  for (int i = 4 + size; i < 8; ++i) f.data[i] = 0;
  return f;
}

CanFrame encode_rpdo1(std::uint8_t node_id, const Rpdo1& pdo) {
  CanFrame f = frame(kRpdo1Base + node_id, 6);
  le::put_u16(f.data, pdo.controlword);
  le::put_u32(f.data + 2, static_cast<std::uint32_t>(pdo.target_velocity));
  return f;
}

CanFrame encode_tpdo1(std::uint8_t node_id, const Tpdo1& pdo) {
  CanFrame f = frame(kTpdo1Base + node_id, 6);
  le::put_u16(f.data, pdo.statusword);
  le::put_u32(f.data + 2, static_cast<std::uint32_t>(pdo.velocity_actual));
  return f;
}

CanFrame encode_tpdo2(std::uint8_t node_id, std::int32_t position_actual) {
  CanFrame f = frame(kTpdo2Base + node_id, 4);
  le::put_u32(f.data, static_cast<std::uint32_t>(position_actual));
  return f;
}

CanFrame encode_emcy(std::uint8_t node_id, const Emcy& e) {
  CanFrame f = frame(kEmcyBase + node_id, 8);
  le::put_u16(f.data, e.error_code);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i) f.data[3 + i] = e.vendor[i];
  return f;
}

CanFrame encode_sdo_reply_ok(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex) {
  CanFrame f = frame(kSdoTxBase + node_id, 8);
  f.data[0] = 0x60;  // download response
  le::put_u16(f.data + 1, index);
  f.data[3] = subindex;
  return f;
}

CanFrame encode_sdo_upload(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex) {
  CanFrame f = frame(kSdoRxBase + node_id, 8);
  f.data[0] = 0x40;  // initiate upload
  le::put_u16(f.data + 1, index);
  f.data[3] = subindex;
  return f;
}

CanFrame encode_sdo_upload_reply(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex,
                                 std::uint32_t value, std::uint8_t size_bytes) {
  CanFrame f = encode_sdo_download(node_id, index, subindex, value, size_bytes);
  f.id = kSdoTxBase + node_id;
  f.data[0] = static_cast<std::uint8_t>(f.data[0] + 0x20);  // 0x23.. -> 0x43..: upload response
  return f;
}

bool decode_nmt(const CanFrame& f, NmtCommand* cmd, std::uint8_t* node_id) {
  if (f.extended || f.rtr || f.id != kNmtId || f.len != 2) return false;
  const std::uint8_t c = f.data[0];
  if (c != 0x01 && c != 0x02 && c != 0x80 && c != 0x81 && c != 0x82) return false;
  if (f.data[1] > 127) return false;
  *cmd = static_cast<NmtCommand>(c);
  *node_id = f.data[1];
  return true;
}

bool decode_heartbeat(const CanFrame& f, std::uint8_t* node_id, NmtState* state) {
  const std::uint8_t n = node_in(f, kHeartbeatBase);
  if (n == 0 || f.len != 1) return false;
  const std::uint8_t s = f.data[0] & 0x7F;  // bit 7 is the toggle bit of node guarding
  if (s != 0x00 && s != 0x04 && s != 0x05 && s != 0x7F) return false;
  *node_id = n;
  *state = static_cast<NmtState>(s);
  return true;
}

bool decode_sdo_reply(const CanFrame& f, std::uint8_t* node_id, SdoReply* out) {
  const std::uint8_t n = node_in(f, kSdoTxBase);
  if (n == 0 || f.len != 8) return false;
  SdoReply r;
  r.index = le::get_u16(f.data + 1);
  r.subindex = f.data[3];
  if (f.data[0] == 0x60) {
    r.kind = SdoReply::Kind::kDownloadOk;
  } else if ((f.data[0] & 0xF3) == 0x43) {  // expedited upload, size indicated
    r.kind = SdoReply::Kind::kUploadOk;
    const int size = 4 - ((f.data[0] >> 2) & 0x3);
    r.value = le::get_u32(f.data + 4);
    if (size < 4) r.value &= (1u << (8 * size)) - 1u;
  } else if (f.data[0] == 0x80) {
    r.kind = SdoReply::Kind::kAbort;
    r.abort_code = le::get_u32(f.data + 4);
  } else {
    r.kind = SdoReply::Kind::kOther;
  }
  *node_id = n;
  *out = r;
  return true;
}

bool decode_sdo_download(const CanFrame& f, std::uint8_t* node_id, std::uint16_t* index,
                         std::uint8_t* subindex, std::uint32_t* value, std::uint8_t* size_bytes) {
  const std::uint8_t n = node_in(f, kSdoRxBase);
  if (n == 0 || f.len != 8) return false;
  const std::uint8_t c = f.data[0];
  if ((c & 0xF3) != 0x23) return false;  // expedited download with size indicated
  const std::uint8_t size = static_cast<std::uint8_t>(4 - ((c >> 2) & 0x3));
  std::uint32_t v = le::get_u32(f.data + 4);
  if (size < 4) v &= (1u << (8 * size)) - 1u;
  *node_id = n;
  *index = le::get_u16(f.data + 1);
  *subindex = f.data[3];
  *value = v;
  *size_bytes = size;
  return true;
}

bool decode_emcy(const CanFrame& f, std::uint8_t* node_id, Emcy* out) {
  const std::uint8_t n = node_in(f, kEmcyBase);
  if (n == 0 || f.len != 8) return false;
  out->error_code = le::get_u16(f.data);
  out->error_register = f.data[2];
  for (int i = 0; i < 5; ++i) out->vendor[i] = f.data[3 + i];
  *node_id = n;
  return true;
}

bool decode_rpdo1(const CanFrame& f, std::uint8_t* node_id, Rpdo1* out) {
  const std::uint8_t n = node_in(f, kRpdo1Base);
  if (n == 0 || f.len != 6) return false;
  out->controlword = le::get_u16(f.data);
  out->target_velocity = static_cast<std::int32_t>(le::get_u32(f.data + 2));
  *node_id = n;
  return true;
}

bool decode_tpdo1(const CanFrame& f, std::uint8_t* node_id, Tpdo1* out) {
  const std::uint8_t n = node_in(f, kTpdo1Base);
  if (n == 0 || f.len != 6) return false;
  out->statusword = le::get_u16(f.data);
  out->velocity_actual = static_cast<std::int32_t>(le::get_u32(f.data + 2));
  *node_id = n;
  return true;
}

bool decode_tpdo2(const CanFrame& f, std::uint8_t* node_id, std::int32_t* position_actual) {
  const std::uint8_t n = node_in(f, kTpdo2Base);
  if (n == 0 || f.len != 4) return false;
  *position_actual = static_cast<std::int32_t>(le::get_u32(f.data));
  *node_id = n;
  return true;
}

}  // namespace stereonav::hal::canopen
