// WheelDrive on an ODrive (two axes, each its own CAN node id) over the CAN Simple protocol.
//
// Start: Clear_Errors, Set_Controller_Mode(VELOCITY_CONTROL, input_mode), optionally the watchdog
// config via RxSdo (0.6.x; endpoint ids from config), Set_Input_Vel(0), Set_Axis_State
// (CLOSED_LOOP_CONTROL); then wait for both heartbeats to show CLOSED_LOOP_CONTROL without error
// (re-requesting every `start_retry_ms`, giving up after `start_timeout_ms` -> kFault).
//
// Watchdog: the ODrive's own watchdog (axis.config.enable_watchdog, watchdog_timeout) must be
// armed so a dead computer stops the wheels. Firmware 0.5.x feeds it on ANY frame addressed to the
// axis node (can_simple handle_can_message), so this driver sends nothing to the nodes outside
// start() and command(): no RTR polling; feedback comes from the cyclic heartbeat and encoder
// messages. See docs/can.md.
#pragma once

#include <cstdint>

#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/motor/odrive_protocol.h"
#include "stereonav/hal/motor/wheel_drive.h"

namespace stereonav::hal {

struct OdriveConfig {
  std::uint8_t node_id[2] = {0, 1};  // axis0.config.can.node_id of the left and right axis
  odrive::FirmwareLine firmware = odrive::FirmwareLine::kV06;
  odrive::InputMode input_mode = odrive::InputMode::kVelRamp;  // kPassthrough or kVelRamp
  std::int64_t heartbeat_timeout_ms = 300;  // > 2 heartbeat periods (default rate 100 ms)
  std::int64_t start_timeout_ms = 3000;
  std::int64_t start_retry_ms = 500;
  // 0.6.x only: write watchdog_timeout (f32 s) and enable_watchdog (bool) via RxSdo at start when
  // both endpoint ids are non-zero. 0.5.x has no CAN access to them: configure with odrivetool.
  std::uint16_t sdo_watchdog_timeout_endpoint = 0;
  std::uint16_t sdo_enable_watchdog_endpoint = 0;
  float watchdog_timeout_s = 0.2f;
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

  // The last heartbeat of an axis (for status output).
  const odrive::Heartbeat& last_heartbeat(int axis) const { return axis_[axis & 1].hb; }

 private:
  struct Axis {
    odrive::Heartbeat hb{};
    bool heard = false;       // a heartbeat since start()
    bool has_estimate = false;
    std::int64_t last_heartbeat_ns = 0;
  };
  void send(const CanFrame& f);
  void send_start_sequence();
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
};

}  // namespace stereonav::hal
