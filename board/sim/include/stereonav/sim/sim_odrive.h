// A simulated two-axis ODrive on a hal::CanBus (the fake bus in-process, SocketCAN for HIL), speaking
// CAN Simple as the firmware does: axis states (IDLE -> CLOSED_LOOP_CONTROL on request), controller
// mode, the watchdog (no Set_Input_Vel within watchdog_timeout -> WATCHDOG_TIMER_EXPIRED and IDLE;
// timeout and enable written and read over RxSdo/TxSdo at the endpoint ids of the config, as
// firmware 0.6.x does: a write is not answered, a read is answered by a TxSdo),
// heartbeat every heartbeat_period_ms, encoder estimates every encoder_period_ms integrating the
// commanded speed through an optional first-order lag. Driven only by step(now_ns).
// Its frame codec is written separately from hal/motor's on purpose: the closed-loop test then
// checks the driver against an independent reading of the protocol.
#pragma once

#include <cstdint>

#include "stereonav/hal/can_bus.h"

namespace stereonav::sim {

struct SimOdriveConfig {
  std::uint8_t node_id[2] = {0, 1};
  bool firmware_v05 = false;               // heartbeat layout and watchdog error bit of 0.5.x
  bool watchdog_enabled = true;            // at power-up; RxSdo may change it
  double watchdog_timeout_s = 0.2;         // at power-up; RxSdo may change it
  // axis0.config.watchdog_timeout (float) / enable_watchdog (bool) endpoint ids: those of
  // hal::OdriveConfig's defaults (firmware 0.6.10 flat_endpoints.json, see docs/can.md).
  std::uint16_t watchdog_timeout_endpoint = 200;
  std::uint16_t enable_watchdog_endpoint = 201;
  bool watchdog_fed_by_any_frame = false;  // 0.5.x behaviour: any frame to the node feeds it
  std::int64_t heartbeat_period_ms = 100;
  std::int64_t encoder_period_ms = 10;
  double velocity_time_constant_s = 0.0;   // first-order lag of the axis speed; 0 = instant
  double vel_limit_turns_s = 50.0;         // larger requests are clamped (as controller.vel_limit)
};

struct SimAxis {
  std::uint8_t state = 1;        // AxisState: 1 IDLE, 8 CLOSED_LOOP_CONTROL
  std::uint32_t error = 0;
  std::uint32_t control_mode = 3;  // firmware default: position control
  std::uint32_t input_mode = 1;
  double input_vel = 0.0;        // turns/s commanded
  double vel = 0.0;              // turns/s actual
  double pos = 0.0;              // turns
  std::int64_t last_feed_ns = 0;
  std::uint64_t setpoints = 0;   // Set_Input_Vel received
  bool watchdog_enabled = true;  // axis.config.enable_watchdog (from the config, then RxSdo)
  double watchdog_timeout_s = 0.2;
  std::uint64_t sdo_writes = 0, sdo_reads = 0;
};

class SimOdrive {
 public:
  SimOdrive(hal::CanBus& bus, const SimOdriveConfig& config, std::int64_t now_ns = 0);
  // Handles every pending frame, advances the physics and timers to now_ns, sends cyclic frames.
  void step(std::int64_t now_ns);
  const SimAxis& axis(int i) const { return axis_[i & 1]; }
  // Test hooks: raise an axis error (the axis goes IDLE), silence the node (no frames sent).
  void inject_error(int i, std::uint32_t error_bits);
  void set_silent(bool silent) { silent_ = silent; }
  std::uint64_t frames_ignored() const { return ignored_; }
  std::uint32_t watchdog_error_bit() const;

 private:
  void handle(const hal::CanFrame& f, std::int64_t now_ns);
  void handle_sdo(int axis, const hal::CanFrame& f);
  void send_heartbeat(int i);
  void send_encoder(int i);

  hal::CanBus& bus_;
  SimOdriveConfig cfg_;
  SimAxis axis_[2];
  std::int64_t now_ns_;
  std::int64_t next_hb_ns_;
  std::int64_t next_enc_ns_;
  bool silent_ = false;
  std::uint64_t ignored_ = 0;
};

}  // namespace stereonav::sim
