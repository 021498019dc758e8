// WheelDrive on two CiA 402 drives (one node id per wheel) over CANopen.
//
// Start: NMT enter pre-operational, then per drive a table of SDO expedited transfers, each waiting
// for its reply (abort -> kFault; no reply within `sdo_timeout_ms` -> sent again; the start times
// out after `start_timeout_ms`): modes of operation 0x6060 = 3 (profile velocity), producer
// heartbeat 0x1017, heartbeat consumer 0x1016:1 watching OUR node id (so the drive faults when we
// fall silent), abort connection option 0x6007 (what the drive does then: quick stop), RPDO1 =
// controlword + target velocity, TPDO1 = statusword + velocity actual, TPDO2 = position actual
// (event-driven, event timer from config); last, 0x1016:1 and 0x6007 are read back (SDO upload)
// and must equal what was written, else kFault. `watchdog_enabled = false` (board `watchdog: off`)
// leaves 0x1016 / 0x6007 as the drive has them. Then NMT start, and controlword shutdown ->
// switch on -> enable operation, stepping on the TPDO1 statusword, until both read Operation
// Enabled. A drive in Fault at start is kFault, unless `clear_errors` (an operator's decision:
// `stereonav run --clear-errors`) allows the fault reset.
//
// Stop: entering kLost or kFault sends quick stop with target 0 to both drives (at once, or when
// the bus is usable again); a zero command when not ready is the same quick stop.
//
// Our heartbeat (0x700 + master_node_id, state operational) is the drive's watchdog feed: after
// start it is sent only from command(), so it stops when real setpoints stop.
#pragma once

#include <cstdint>

#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/motor/canopen_protocol.h"
#include "stereonav/hal/wheel_drive.h"

namespace stereonav::hal {

struct CanopenConfig {
  std::uint8_t node_id[2] = {1, 2};     // left, right drive
  std::uint8_t master_node_id = 0x7F;   // our own heartbeat id (0x700 + this)
  double vel_units_per_turn_s = 1.0;    // 0x60FF / 0x606C units for 1 axis turn/s (drive-specific)
  double pos_units_per_turn = 1.0;      // 0x6064 units per axis turn
  std::uint16_t producer_heartbeat_ms = 100;  // the drives' heartbeat period
  std::uint16_t master_heartbeat_ms = 50;     // our heartbeat period (sent from command())
  std::uint16_t consumer_timeout_ms = 250;    // the drives fault after this much silence from us
  std::int64_t heartbeat_timeout_ms = 300;    // we declare a drive lost after this much silence
  std::uint16_t tpdo_event_timer_ms = 10;     // TPDO1/2 sent at least this often (0x1800:5, 0x1801:5)
  std::int64_t sdo_timeout_ms = 100;
  std::int64_t start_timeout_ms = 3000;
  bool watchdog_enabled = true;               // set and read back 0x1016:1 and 0x6007 at start
  std::int16_t abort_connection_option = 3;   // 0x6007 on heartbeat-consumer loss: 3 = quick stop
  bool clear_errors = false;                  // fault reset at start (operator's action)
};

const char* validate(const CanopenConfig& c);

class CanopenDrive final : public WheelDrive {
 public:
  static constexpr int kMaxSetupSteps = 32;

  CanopenDrive(CanBus& bus, const CanopenConfig& config);

  void start(std::int64_t now_ns) override;
  void poll(std::int64_t now_ns) override;
  void command(const double vel_turns_s[2], std::int64_t now_ns) override;
  void stop(std::int64_t now_ns) override;
  DriveState state() const override { return state_; }
  WheelFeedback feedback() const override { return feedback_; }
  const char* fault_reason() const override { return reason_; }
  DriveCounters counters() const override { return counters_; }

  // The last EMCY error code of a drive (0 when none since start()).
  std::uint16_t last_emcy(int axis) const { return axis_[axis & 1].emcy_code; }
  canopen::Cia402State drive_state(int axis) const { return axis_[axis & 1].cia402; }

 private:
  struct SetupStep {
    std::uint16_t index;
    std::uint8_t subindex;
    std::uint8_t size;
    std::uint32_t value;
    bool verify;  // an upload that must read back `value`, not a download
  };
  struct Axis {
    SetupStep steps[kMaxSetupSteps];
    int step_count = 0;
    int step = 0;                 // next SDO to confirm
    bool sdo_pending = false;
    std::int64_t sdo_sent_ns = 0;
    canopen::Cia402State cia402 = canopen::Cia402State::kUnknown;
    bool heard = false;
    bool has_position = false;
    bool has_velocity = false;
    std::int64_t last_heartbeat_ns = 0;
    std::uint16_t controlword = 0;  // what we last asked for
    bool has_status = false;        // a TPDO1 statusword since start() / since the loss
    canopen::NmtState nmt = canopen::NmtState::kBootUp;
    std::uint16_t emcy_code = 0;
  };
  enum class Phase : std::uint8_t { kIdle, kSdoSetup, kEnable, kRunning };

  void build_setup(int axis);
  void send(const CanFrame& f);
  void on_frame(const CanFrame& f, std::int64_t now_ns);
  void step_enable(int axis, std::int64_t now_ns);
  void send_sdo(int axis, std::int64_t now_ns);
  void enter(DriveState s, const char* reason);
  void update_state(std::int64_t now_ns);
  void send_rpdo(int axis, std::uint16_t controlword, std::int32_t target);
  void send_stop();  // quick stop + target 0 to both drives when the bus is usable, else pending

  CanBus& bus_;
  CanopenConfig cfg_;
  DriveState state_ = DriveState::kDisabled;
  Phase phase_ = Phase::kIdle;
  const char* reason_ = "";
  Axis axis_[2];
  WheelFeedback feedback_{};
  DriveCounters counters_{};
  std::int64_t start_ns_ = 0;
  std::int64_t next_master_hb_ns_ = 0;  // when our next heartbeat is due
  bool stop_pending_ = false;           // a quick stop owed to the drives since the bus was unusable
  void master_heartbeat_if_due(std::int64_t now_ns);
};

}  // namespace stereonav::hal
