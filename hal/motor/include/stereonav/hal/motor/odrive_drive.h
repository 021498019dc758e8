// WheelDrive on an ODrive (two axes, each its own CAN node id) over the CAN Simple protocol.
//
// Start, per axis: [Clear_Errors, only with `clear_errors`: an operator's decision],
// Set_Controller_Mode(VELOCITY_CONTROL, input_mode); then the watchdog: RxSdo writes of
// watchdog_timeout and enable_watchdog and RxSdo reads of both, until the TxSdo answers show the
// values written; only then Set_Input_Vel(0), Set_Axis_State(CLOSED_LOOP_CONTROL). Ready when both
// axes have the watchdog confirmed and heartbeats show CLOSED_LOOP_CONTROL without error. The
// sequence is repeated every `start_retry_ms`; after `start_timeout_ms` -> kFault naming what was
// missing. Without `clear_errors`, a controller that reports an error while starting is kFault at
// once (the error is the operator's to look at). `watchdog_enabled = false` (board `watchdog:
// off`) skips the watchdog steps: the controllers' own watchdog is then not checked at all.
//
// Stop: entering kLost or kFault sends zero velocity and IDLE to both axes (when the bus is down,
// as soon as it is usable again); stop() does the same in any state. kLost recovers by itself:
// when both axes are heard again without error the whole start sequence (watchdog included: a
// rebooted ODrive has lost it) runs again, without Clear_Errors unless configured.
//
// Watchdog: the ODrive's own watchdog (axis.config.enable_watchdog, watchdog_timeout) stops the
// wheels when the computer dies. Firmware 0.5.x feeds it on ANY frame addressed to the axis node
// (can_simple handle_can_message), so once ready this driver sends to the nodes only from
// command() and the stop paths: no RTR polling; feedback comes from the cyclic heartbeat and
// encoder messages. See docs/can.md.
#pragma once

#include <cstdint>

#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/motor/odrive_protocol.h"
#include "stereonav/hal/wheel_drive.h"

namespace stereonav::hal {

struct OdriveConfig {
  std::uint8_t node_id[2] = {0, 1};  // axis0.config.can.node_id of the left and right axis
  odrive::FirmwareLine firmware = odrive::FirmwareLine::kV06;
  odrive::InputMode input_mode = odrive::InputMode::kVelRamp;  // kPassthrough or kVelRamp
  std::int64_t heartbeat_timeout_ms = 300;  // > 2 heartbeat periods (default rate 100 ms)
  std::int64_t start_timeout_ms = 3000;
  std::int64_t start_retry_ms = 500;
  // The controllers' watchdog, armed and read back at start over RxSdo/TxSdo (0.6.x only; 0.5.x
  // has no CAN access to it: configure it with odrivetool and set watchdog_enabled = false).
  // Endpoint ids are those of axis0.config.watchdog_timeout / enable_watchdog in the
  // flat_endpoints.json of firmware 0.6.10 (hw 6.2.0); other builds may differ (docs/can.md).
  bool watchdog_enabled = true;
  std::uint16_t sdo_watchdog_timeout_endpoint = 200;
  std::uint16_t sdo_enable_watchdog_endpoint = 201;
  float watchdog_timeout_s = 0.3f;  // three control periods at the default 10 Hz
  // Send Clear_Errors at start (an operator's action: `stereonav run --clear-errors`). Off: a
  // controller reporting an error at start makes the drive kFault.
  bool clear_errors = false;
};

// Checks a config: returns nullptr when valid, else a static message naming the field.
const char* validate(const OdriveConfig& c);

class OdriveDrive final : public WheelDrive {
 public:
  OdriveDrive(CanBus& bus, const OdriveConfig& config);

  void start(std::int64_t now_ns) override;
  void poll(std::int64_t now_ns) override;
  void command(const double vel_turns_s[2], std::int64_t now_ns) override;
  void stop(std::int64_t now_ns) override;
  DriveState state() const override { return state_; }
  WheelFeedback feedback() const override { return feedback_; }
  const char* fault_reason() const override { return reason_; }
  DriveCounters counters() const override { return counters_; }

 private:
  struct Axis {
    odrive::Heartbeat hb{};
    bool heard = false;       // a heartbeat since start()
    bool has_estimate = false;
    std::int64_t last_heartbeat_ns = 0;
    bool timeout_confirmed = false;  // TxSdo read back the watchdog timeout we wrote
    bool enable_confirmed = false;   // TxSdo read back enable_watchdog = true
    bool readback_differs = false;   // a TxSdo answer showed another value
    bool closed_loop_requested = false;
  };
  void send(const CanFrame& f);
  void begin_start(std::int64_t now_ns);
  void send_start_sequence();
  void send_axis_start(int axis);
  bool watchdog_ok(int axis) const;
  void send_stop();  // zero + IDLE to both axes when the bus is usable, else pending
  void on_tx_sdo(int axis, std::uint16_t endpoint, std::uint32_t value);
  void on_frame(const CanFrame& f, std::int64_t now_ns);
  void enter(DriveState s, const char* reason);
  void update_state(std::int64_t now_ns);

  CanBus& bus_;
  OdriveConfig cfg_;
  DriveState state_ = DriveState::kDisabled;
  const char* reason_ = "";
  Axis axis_[2];
  WheelFeedback feedback_{};
  DriveCounters counters_{};
  std::int64_t start_ns_ = 0;
  std::int64_t last_request_ns_ = 0;
  bool stop_pending_ = false;  // a zero + IDLE owed to the axes since the bus was unusable
};

}  // namespace stereonav::hal
