// OdriveDrive: the start sequence, heartbeat/error supervision and setpoints of two ODrive axes.
#include "stereonav/hal/motor/odrive_drive.h"

#include <cmath>
#include <cstring>

namespace stereonav::hal {
namespace {

constexpr std::int64_t kNsPerMs = 1000000;
constexpr int kMaxFramesPerPoll = 256;  // bounds one poll(); the rest waits for the next cycle

bool bus_usable(CanBusState s) { return s != CanBusState::kBusOff && s != CanBusState::kDown; }

const char* bus_reason(CanBusState s) { return s == CanBusState::kDown ? "bus_down" : "bus_off"; }

const char* error_reason(int axis, std::uint32_t error, odrive::FirmwareLine fw) {
  const bool watchdog = (error & odrive::watchdog_error_bit(fw)) != 0;
  if (axis == 0) return watchdog ? "left axis: odrive watchdog expired" : "left axis: odrive axis error";
  return watchdog ? "right axis: odrive watchdog expired" : "right axis: odrive axis error";
}

}  // namespace

const char* validate(const OdriveConfig& c) {
  for (int i = 0; i < 2; ++i) {
    if (c.node_id[i] > odrive::kMaxNodeId) return "odrive.node_id: 0..63";
  }
  if (c.node_id[0] == c.node_id[1]) return "odrive.node_id: left and right must differ";
  if (c.input_mode != odrive::InputMode::kPassthrough && c.input_mode != odrive::InputMode::kVelRamp) {
    return "odrive.input_mode: passthrough (1) or vel_ramp (2)";
  }
  if (c.heartbeat_timeout_ms <= 0) return "odrive.heartbeat_timeout_ms: > 0";
  if (c.start_timeout_ms <= 0 || c.start_retry_ms <= 0) return "odrive.start_timeout_ms / start_retry_ms: > 0";
  if (!(c.watchdog_timeout_s > 0.0f) || !std::isfinite(c.watchdog_timeout_s)) return "odrive.watchdog_timeout_s: > 0";
  if (c.watchdog_enabled && c.firmware == odrive::FirmwareLine::kV05) {
    return "odrive watchdog: 0.5.x has no CAN access to it (set it with odrivetool, then watchdog: off)";
  }
  if (c.watchdog_enabled && (c.sdo_watchdog_timeout_endpoint == 0 || c.sdo_enable_watchdog_endpoint == 0 ||
                             c.sdo_watchdog_timeout_endpoint == c.sdo_enable_watchdog_endpoint)) {
    return "odrive watchdog endpoints: two different non-zero ids";
  }
  return nullptr;
}

OdriveDrive::OdriveDrive(CanBus& bus, const OdriveConfig& config) : bus_(bus), cfg_(config) {}

void OdriveDrive::send(const CanFrame& f) {
  if (bus_.send(f) != CanStatus::kOk) ++counters_.send_failures;
}

bool OdriveDrive::watchdog_ok(int i) const {
  return !cfg_.watchdog_enabled || (axis_[i].timeout_confirmed && axis_[i].enable_confirmed);
}

// One axis' share of the start sequence: the watchdog until it reads back right, then closed loop.
void OdriveDrive::send_axis_start(int i) {
  const std::uint8_t n = cfg_.node_id[i];
  if (cfg_.clear_errors) send(odrive::encode_clear_errors(n));
  send(odrive::encode_set_controller_mode(n, odrive::ControlMode::kVelocity, cfg_.input_mode));
  if (!watchdog_ok(i)) {
    send(odrive::encode_sdo_write_f32(n, cfg_.sdo_watchdog_timeout_endpoint, cfg_.watchdog_timeout_s));
    send(odrive::encode_sdo_write_u32(n, cfg_.sdo_enable_watchdog_endpoint, 1));
    send(odrive::encode_sdo_read(n, cfg_.sdo_watchdog_timeout_endpoint));
    send(odrive::encode_sdo_read(n, cfg_.sdo_enable_watchdog_endpoint));
    return;
  }
  send(odrive::encode_set_input_vel(n, 0.0f, 0.0f));
  send(odrive::encode_set_axis_state(n, odrive::AxisState::kClosedLoopControl));
  axis_[i].closed_loop_requested = true;
}

void OdriveDrive::send_start_sequence() {
  for (int i = 0; i < 2; ++i) send_axis_start(i);
}

void OdriveDrive::send_stop() {
  if (!bus_usable(bus_.state())) {
    stop_pending_ = true;
    return;
  }
  for (int i = 0; i < 2; ++i) send(odrive::encode_set_input_vel(cfg_.node_id[i], 0.0f, 0.0f));
  for (int i = 0; i < 2; ++i) send(odrive::encode_set_axis_state(cfg_.node_id[i], odrive::AxisState::kIdle));
  stop_pending_ = false;
}

void OdriveDrive::enter(DriveState s, const char* reason) {
  if (s == state_) return;
  if (s == DriveState::kFault) ++counters_.faults;
  if (s == DriveState::kLost || s == DriveState::kFault) {
    // Only heartbeats that arrive from now on count for leaving this state.
    for (auto& a : axis_) a.heard = false;
  }
  state_ = s;
  reason_ = reason;
  // The stop never depends on the caller: both axes get zero and IDLE now (or once the bus is back).
  if (s == DriveState::kLost || s == DriveState::kFault) send_stop();
}

void OdriveDrive::begin_start(std::int64_t now_ns) {
  for (auto& a : axis_) {
    const bool estimate = a.has_estimate;
    a = Axis{};
    a.has_estimate = estimate;
  }
  state_ = DriveState::kStarting;
  reason_ = "";
  start_ns_ = now_ns;
  last_request_ns_ = now_ns;
  if (bus_usable(bus_.state())) send_start_sequence();
}

void OdriveDrive::start(std::int64_t now_ns) {
  for (auto& a : axis_) a = Axis{};
  feedback_ = WheelFeedback{};
  stop_pending_ = false;
  begin_start(now_ns);
}

void OdriveDrive::on_tx_sdo(int i, std::uint16_t endpoint, std::uint32_t value) {
  Axis& a = axis_[i];
  if (state_ != DriveState::kStarting || !cfg_.watchdog_enabled || watchdog_ok(i)) {
    ++counters_.frames_ignored;
    return;
  }
  float want_timeout = cfg_.watchdog_timeout_s;
  std::uint32_t want_bits = 0;
  std::memcpy(&want_bits, &want_timeout, sizeof want_bits);
  if (endpoint == cfg_.sdo_watchdog_timeout_endpoint) {
    a.timeout_confirmed = value == want_bits;
    a.readback_differs = a.readback_differs || !a.timeout_confirmed;
  } else if (endpoint == cfg_.sdo_enable_watchdog_endpoint) {
    a.enable_confirmed = (value & 0xFF) == 1;  // a bool: byte 4
    a.readback_differs = a.readback_differs || !a.enable_confirmed;
  } else {
    ++counters_.frames_ignored;
    return;
  }
  // Confirmed: closed loop may be requested now, not only at the next retry.
  if (watchdog_ok(i) && !a.closed_loop_requested && bus_usable(bus_.state())) send_axis_start(i);
}

void OdriveDrive::on_frame(const CanFrame& f, std::int64_t now_ns) {
  if (f.extended || f.rtr || f.id > 0x7FF) {
    ++counters_.frames_ignored;
    return;
  }
  const std::uint8_t node = odrive::node_of(f.id);
  int i = -1;
  if (node == cfg_.node_id[0]) i = 0;
  if (node == cfg_.node_id[1]) i = 1;
  if (i < 0) {
    ++counters_.frames_ignored;
    return;
  }
  std::uint8_t n = 0;
  odrive::Heartbeat hb;
  odrive::EncoderEstimates est;
  std::uint16_t endpoint = 0;
  std::uint32_t value = 0;
  if (odrive::decode_heartbeat(f, cfg_.firmware, &n, &hb)) {
    axis_[i].hb = hb;
    axis_[i].heard = true;
    axis_[i].last_heartbeat_ns = now_ns;
  } else if (odrive::decode_encoder_estimates(f, &n, &est) && std::isfinite(est.pos_turns) &&
             std::isfinite(est.vel_turns_s)) {
    feedback_.pos_turns[i] = est.pos_turns;
    feedback_.vel_turns_s[i] = est.vel_turns_s;
    feedback_.stamp_ns = now_ns;
    axis_[i].has_estimate = true;
    feedback_.valid = axis_[0].has_estimate && axis_[1].has_estimate;
  } else if (odrive::decode_tx_sdo(f, &n, &endpoint, &value)) {
    on_tx_sdo(i, endpoint, value);
  } else {
    ++counters_.frames_ignored;  // our own commands from another host, other messages, bad lengths
  }
}

void OdriveDrive::poll(std::int64_t now_ns) {
  CanFrame f;
  for (int k = 0; k < kMaxFramesPerPoll && bus_.receive(f) == CanStatus::kOk; ++k) on_frame(f, now_ns);
  if (stop_pending_) send_stop();
  update_state(now_ns);
}

void OdriveDrive::update_state(std::int64_t now_ns) {
  if (state_ == DriveState::kDisabled || state_ == DriveState::kFault) return;
  const CanBusState bus = bus_.state();
  if (!bus_usable(bus)) {
    enter(DriveState::kLost, bus_reason(bus));
    return;
  }
  const std::int64_t hb_timeout_ns = cfg_.heartbeat_timeout_ms * kNsPerMs;
  auto fresh = [&](const Axis& a) { return a.heard && now_ns - a.last_heartbeat_ns <= hb_timeout_ns; };

  if (state_ == DriveState::kStarting) {
    bool both_ready = true;
    for (int i = 0; i < 2; ++i) {
      const Axis& a = axis_[i];
      if (a.heard && a.hb.axis_error != 0 && !cfg_.clear_errors) {
        // Nobody cleared it: the error is the operator's to look at, not ours to erase.
        enter(DriveState::kFault, i == 0 ? "left axis: odrive reports an error at start (not cleared without --clear-errors)"
                                         : "right axis: odrive reports an error at start (not cleared without --clear-errors)");
        return;
      }
      both_ready = both_ready && watchdog_ok(i) && fresh(a) && a.hb.axis_error == 0 &&
                   a.hb.axis_state == odrive::AxisState::kClosedLoopControl;
    }
    if (both_ready) {
      enter(DriveState::kReady, "");
    } else if (now_ns - start_ns_ > cfg_.start_timeout_ms * kNsPerMs) {
      const char* why = "start timed out";
      for (int i = 1; i >= 0; --i) {
        const Axis& a = axis_[i];
        if (!watchdog_ok(i)) {
          why = a.readback_differs ? (i == 0 ? "left axis: odrive watchdog read back differs from what was written"
                                             : "right axis: odrive watchdog read back differs from what was written")
                                   : (i == 0 ? "left axis: odrive watchdog not confirmed (no TxSdo answer)"
                                             : "right axis: odrive watchdog not confirmed (no TxSdo answer)");
        } else if (a.heard && a.hb.axis_error != 0) {
          why = error_reason(i, a.hb.axis_error, cfg_.firmware);
        }
      }
      enter(DriveState::kFault, why);
    } else if (now_ns - last_request_ns_ >= cfg_.start_retry_ms * kNsPerMs) {
      last_request_ns_ = now_ns;
      send_start_sequence();
    }
    return;
  }

  // kReady or kLost: an error is a fault (needs start() again).
  for (int i = 0; i < 2; ++i) {
    const Axis& a = axis_[i];
    if (!a.heard) continue;
    if (a.hb.axis_error != 0) {
      enter(DriveState::kFault, error_reason(i, a.hb.axis_error, cfg_.firmware));
      return;
    }
    // In kLost we idled the axes ourselves; in kReady nobody else may have.
    if (state_ == DriveState::kReady && a.hb.axis_state != odrive::AxisState::kClosedLoopControl) {
      enter(DriveState::kFault, i == 0 ? "left axis left closed-loop control" : "right axis left closed-loop control");
      return;
    }
  }
  if (state_ == DriveState::kReady) {
    for (int i = 0; i < 2; ++i) {
      if (now_ns - axis_[i].last_heartbeat_ns > hb_timeout_ns) {
        ++counters_.heartbeat_timeouts;
        enter(DriveState::kLost, i == 0 ? "left axis heartbeat lost" : "right axis heartbeat lost");
        return;
      }
    }
  } else if (fresh(axis_[0]) && fresh(axis_[1]) && !stop_pending_) {
    // kLost, both heard again without error: the axes are idle (we sent it); start them afresh.
    begin_start(now_ns);
  }
}

void OdriveDrive::command(const double vel_turns_s[2], std::int64_t now_ns) {
  (void)now_ns;
  float v[2] = {0.0f, 0.0f};
  const bool finite = std::isfinite(vel_turns_s[0]) && std::isfinite(vel_turns_s[1]);
  if (finite) {
    v[0] = static_cast<float>(vel_turns_s[0]);
    v[1] = static_cast<float>(vel_turns_s[1]);
  }
  const bool zero = v[0] == 0.0f && v[1] == 0.0f;
  // A zero (a stop) goes out in any state while the bus is usable; motion only when ready.
  if (!bus_usable(bus_.state()) || (state_ != DriveState::kReady && !zero)) {
    ++counters_.commands_refused;
    return;
  }
  if (!finite) ++counters_.commands_refused;  // zero goes out instead
  bool ok = true;
  for (int i = 0; i < 2; ++i) {
    const CanStatus s = bus_.send(odrive::encode_set_input_vel(cfg_.node_id[i], v[i], 0.0f));
    if (s != CanStatus::kOk) {
      ok = false;
      ++counters_.send_failures;
    }
  }
  if (ok) ++counters_.setpoints_sent;
}

void OdriveDrive::stop(std::int64_t now_ns) {
  (void)now_ns;
  send_stop();
  state_ = DriveState::kDisabled;
  reason_ = "";
}

}  // namespace stereonav::hal
