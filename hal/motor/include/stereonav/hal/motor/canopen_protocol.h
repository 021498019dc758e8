// CANopen (CiA 301 communication, CiA 402 drive profile) frames used by CanopenDrive: pure
// encode/decode, no state, no bus. Sources: CiA 301 v4.2 (NMT, heartbeat, SDO expedited, PDO,
// EMCY, SYNC) and CiA 402-2 (controlword 0x6040, statusword 0x6041, modes 0x6060, target velocity
// 0x60FF, velocity actual 0x606C, position actual 0x6064); see docs/can.md.
//
// Pre-defined connection set, node id 1..127: EMCY 0x080+id, TPDO1 0x180+id, TPDO2 0x280+id,
// RPDO1 0x200+id, SDO server->client 0x580+id, client->server 0x600+id, heartbeat 0x700+id.
// All multi-byte values are little-endian.
#pragma once

#include <cstdint>

#include "stereonav/hal/can_bus.h"

namespace stereonav::hal::canopen {

constexpr std::uint32_t kNmtId = 0x000;
constexpr std::uint32_t kSyncId = 0x080;
constexpr std::uint32_t kEmcyBase = 0x080;
constexpr std::uint32_t kTpdo1Base = 0x180;
constexpr std::uint32_t kRpdo1Base = 0x200;
constexpr std::uint32_t kTpdo2Base = 0x280;
constexpr std::uint32_t kSdoTxBase = 0x580;  // server (drive) -> client (us)
constexpr std::uint32_t kSdoRxBase = 0x600;  // client (us) -> server (drive)
constexpr std::uint32_t kHeartbeatBase = 0x700;

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t { kBootUp = 0x00, kStopped = 0x04, kOperational = 0x05, kPreOperational = 0x7F };

// CiA 402 controlword commands (bits 0..3 and 7).
constexpr std::uint16_t kCwDisableVoltage = 0x0000;
constexpr std::uint16_t kCwQuickStop = 0x0002;
constexpr std::uint16_t kCwShutdown = 0x0006;
constexpr std::uint16_t kCwSwitchOn = 0x0007;
constexpr std::uint16_t kCwEnableOperation = 0x000F;
constexpr std::uint16_t kCwFaultReset = 0x0080;

// CiA 402 power state machine states, decoded from statusword bits 0,1,2,3,5,6.
enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};
Cia402State decode_statusword(std::uint16_t statusword);
const char* to_string(Cia402State s);

// Objects written during setup.
constexpr std::uint16_t kObjControlword = 0x6040;
constexpr std::uint16_t kObjStatusword = 0x6041;
constexpr std::uint16_t kObjModesOfOperation = 0x6060;  // i8; 3 = profile velocity
constexpr std::int8_t kModeProfileVelocity = 3;
constexpr std::uint16_t kObjPositionActual = 0x6064;    // i32, position units
constexpr std::uint16_t kObjVelocityActual = 0x606C;    // i32, velocity units
constexpr std::uint16_t kObjTargetVelocity = 0x60FF;    // i32, velocity units
constexpr std::uint16_t kObjConsumerHeartbeatTime = 0x1016;  // sub n: u32 = node << 16 | time_ms
constexpr std::uint16_t kObjProducerHeartbeatTime = 0x1017;  // u16 ms
constexpr std::uint16_t kObjAbortConnectionOption = 0x6007;  // i16: 1 fault, 2 disable voltage, 3 quick stop

struct SdoReply {
  enum class Kind : std::uint8_t { kDownloadOk, kUploadOk, kAbort, kOther } kind = Kind::kOther;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t abort_code = 0;  // kAbort only
  std::uint32_t value = 0;       // kUploadOk only (expedited; bytes beyond the indicated size cleared)
};

struct Emcy {
  std::uint16_t error_code = 0;  // 0x0000 = error reset / no error
  std::uint8_t error_register = 0;
  std::uint8_t vendor[5] = {};
};

// RPDO1 as CanopenDrive maps it: controlword u16, target velocity i32 (6 bytes).
struct Rpdo1 {
  std::uint16_t controlword = 0;
  std::int32_t target_velocity = 0;
};
// TPDO1 as CanopenDrive maps it: statusword u16, velocity actual i32 (6 bytes).
struct Tpdo1 {
  std::uint16_t statusword = 0;
  std::int32_t velocity_actual = 0;
};

CanFrame encode_nmt(NmtCommand cmd, std::uint8_t node_id /* 0 = all nodes */);
CanFrame encode_sync();
CanFrame encode_heartbeat(std::uint8_t node_id, NmtState state);
// Expedited download (write) of 1, 2 or 4 bytes: command 0x2F / 0x2B / 0x23.
CanFrame encode_sdo_download(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex,
                             std::uint32_t value, std::uint8_t size_bytes);
CanFrame encode_rpdo1(std::uint8_t node_id, const Rpdo1& pdo);
CanFrame encode_tpdo1(std::uint8_t node_id, const Tpdo1& pdo);              // for simulators/tests
CanFrame encode_tpdo2(std::uint8_t node_id, std::int32_t position_actual);  // for simulators/tests
CanFrame encode_emcy(std::uint8_t node_id, const Emcy& e);                  // for simulators/tests
CanFrame encode_sdo_reply_ok(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex);
// Expedited upload (read) request: command 0x40; the answer is 0x4F / 0x4B / 0x47 / 0x43 + value.
CanFrame encode_sdo_upload(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex);
CanFrame encode_sdo_upload_reply(std::uint8_t node_id, std::uint16_t index, std::uint8_t subindex,
                                 std::uint32_t value, std::uint8_t size_bytes);  // for simulators/tests

bool decode_nmt(const CanFrame& f, NmtCommand* cmd, std::uint8_t* node_id);
bool decode_heartbeat(const CanFrame& f, std::uint8_t* node_id, NmtState* state);
bool decode_sdo_reply(const CanFrame& f, std::uint8_t* node_id, SdoReply* out);
bool decode_sdo_download(const CanFrame& f, std::uint8_t* node_id, std::uint16_t* index,
                         std::uint8_t* subindex, std::uint32_t* value, std::uint8_t* size_bytes);
bool decode_emcy(const CanFrame& f, std::uint8_t* node_id, Emcy* out);
bool decode_rpdo1(const CanFrame& f, std::uint8_t* node_id, Rpdo1* out);
bool decode_tpdo1(const CanFrame& f, std::uint8_t* node_id, Tpdo1* out);
bool decode_tpdo2(const CanFrame& f, std::uint8_t* node_id, std::int32_t* position_actual);

}  // namespace stereonav::hal::canopen
