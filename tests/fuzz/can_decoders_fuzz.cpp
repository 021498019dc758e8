// libFuzzer entry point: arbitrary bytes as a stream of CAN frames through every ODrive and CANopen
// decoder and into both drivers (OdriveDrive already ready, CanopenDrive starting). Any crash or
// sanitizer report is a bug, and so is a driver sending a frame outside its own set of ids, or
// OdriveDrive sending anything from poll() once ready (that would feed the ODrive watchdog).
// Run: ./can_decoders_fuzz -max_len=4096 (input: records of 11 bytes: id lo, id hi|flags, len, 8 data).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/motor/canopen_drive.h"
#include "stereonav/hal/motor/canopen_protocol.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/hal/motor/odrive_protocol.h"

namespace {

using namespace stereonav::hal;

// A bus that hands out the fuzz input's frames and checks every frame sent.
class FuzzBus final : public CanBus {
 public:
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  bool (*allowed)(const CanFrame&) = nullptr;
  bool only_stop_frames = false;  // while set, only a stop (zero Set_Input_Vel, IDLE) may go out
  CanStatus send(const CanFrame& f) override {
    if (!allowed(f)) std::abort();
    if (only_stop_frames && !is_odrive_stop(f)) std::abort();
    return CanStatus::kOk;
  }
  static bool is_odrive_stop(const CanFrame& f) {
    const std::uint8_t n = odrive::node_of(f.id);
    return f == odrive::encode_set_input_vel(n, 0.0f, 0.0f) || f == odrive::encode_set_axis_state(n, odrive::AxisState::kIdle);
  }
  CanStatus receive(CanFrame& f) override {
    if (size < 11) return CanStatus::kWouldBlock;
    f = CanFrame{};
    f.id = static_cast<std::uint32_t>(data[0] | ((data[1] & 0x07) << 8));
    f.extended = (data[1] & 0x80) != 0;
    f.rtr = (data[1] & 0x40) != 0;
    if (f.extended) f.id |= static_cast<std::uint32_t>(data[1] & 0x38) << 8;
    f.len = data[2] % 9;
    std::memcpy(f.data, data + 3, 8);
    data += 11;
    size -= 11;
    return CanStatus::kOk;
  }
  CanBusState state() const override { return CanBusState::kActive; }
  CanCounters counters() const override { return {}; }
};

bool odrive_allowed(const CanFrame& f) {
  if (f.extended || f.rtr) return false;
  const std::uint8_t n = odrive::node_of(f.id), c = odrive::cmd_of(f.id);
  if (n != 0 && n != 1) return false;
  return c == 0x18 || c == 0x0B || c == 0x04 || c == 0x0D || c == 0x07;
}

bool canopen_allowed(const CanFrame& f) {
  if (f.extended || f.rtr) return false;
  return f.id == 0x000 || f.id == 0x601 || f.id == 0x602 || f.id == 0x201 || f.id == 0x202 || f.id == 0x77F;
}

void decode_all(const CanFrame& f) {
  std::uint8_t n = 0, sub = 0, size = 0;
  std::uint16_t idx = 0;
  std::uint32_t u = 0, u2 = 0;
  float a = 0, b = 0;
  std::int32_t pos = 0;
  odrive::Heartbeat hb;
  odrive::EncoderEstimates est;
  odrive::decode_heartbeat(f, odrive::FirmwareLine::kV05, &n, &hb);
  odrive::decode_heartbeat(f, odrive::FirmwareLine::kV06, &n, &hb);
  odrive::decode_encoder_estimates(f, &n, &est);
  odrive::decode_set_axis_state(f, &n, &u);
  odrive::decode_set_controller_mode(f, &n, &u, &u2);
  odrive::decode_set_input_vel(f, &n, &a, &b);
  canopen::NmtCommand cmd;
  canopen::NmtState st;
  canopen::SdoReply r;
  canopen::Emcy e;
  canopen::Rpdo1 r1;
  canopen::Tpdo1 t1;
  canopen::decode_nmt(f, &cmd, &n);
  canopen::decode_heartbeat(f, &n, &st);
  canopen::decode_sdo_reply(f, &n, &r);
  canopen::decode_sdo_download(f, &n, &idx, &sub, &u, &size);
  canopen::decode_emcy(f, &n, &e);
  canopen::decode_rpdo1(f, &n, &r1);
  if (canopen::decode_tpdo1(f, &n, &t1)) (void)canopen::decode_statusword(t1.statusword);
  canopen::decode_tpdo2(f, &n, &pos);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // 1. Every decoder on every frame.
  {
    FuzzBus bus;
    bus.data = data;
    bus.size = size;
    CanFrame f;
    while (bus.receive(f) == CanStatus::kOk) decode_all(f);
  }
  // 2. OdriveDrive, brought to ready by two good heartbeats, then fed the input 1 ms apart.
  {
    FuzzBus bus;
    bus.allowed = odrive_allowed;
    OdriveConfig cfg;
    cfg.watchdog_enabled = false;  // two heartbeats bring it up: no TxSdo answers here
    OdriveDrive drive(bus, cfg);
    drive.start(0);
    std::uint8_t hb[22] = {};
    for (int i = 0; i < 2; ++i) {
      hb[11 * i] = static_cast<std::uint8_t>((i << 5) | 0x01);
      hb[11 * i + 2] = 8;
      hb[11 * i + 3 + 4] = 8;  // CLOSED_LOOP_CONTROL
    }
    bus.data = hb;
    bus.size = sizeof hb;
    drive.poll(1);
    if (drive.state() != DriveState::kReady) std::abort();
    bus.data = data;
    bus.size = size;
    for (std::int64_t t = 2; bus.size >= 11; ++t) {
      // poll must not feed the watchdog: from ready, only the stop of a drive leaving ready.
      bus.only_stop_frames = drive.state() == DriveState::kReady;
      drive.poll(t * 1000000);
      bus.only_stop_frames = false;
      const double v[2] = {0.5, -0.5};
      drive.command(v, t * 1000000);
    }
  }
  // 3. CanopenDrive from its start sequence.
  {
    FuzzBus bus;
    bus.allowed = canopen_allowed;
    CanopenConfig cfg;
    CanopenDrive drive(bus, cfg);
    drive.start(0);
    bus.data = data;
    bus.size = size;
    for (std::int64_t t = 1; bus.size >= 11; ++t) {
      drive.poll(t * 1000000);
      const double v[2] = {0.5, -0.5};
      drive.command(v, t * 1000000);
    }
  }
  return 0;
}
