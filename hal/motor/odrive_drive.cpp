// OdriveDrive: the start sequence, heartbeat/error supervision and setpoints of two ODrive axes.
#include "stereonav/hal/motor/odrive_drive.h"

#include <cmath>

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
  return nullptr;
}

OdriveDrive::OdriveDrive(CanBus& bus, const OdriveConfig& config) : bus_(bus), cfg_(config) {}

void OdriveDrive::send(const CanFrame& f) {
  if (bus_.send(f) != CanStatus::kOk) ++counters_.send_failures;
}

void OdriveDrive::send_start_sequence() {
  const bool sdo = cfg_.sdo_watchdog_timeout_endpoint != 0 && cfg_.sdo_enable_watchdog_endpoint != 0;
  for (int i = 0; i < 2; ++i) {
    const std::uint8_t n = cfg_.node_id[i];
    send(odrive::encode_clear_errors(n));
    send(odrive::encode_set_controller_mode(n, odrive::ControlMode::kVelocity, cfg_.input_mode));
    if (sdo) {
      send(odrive::encode_sdo_write_f32(n, cfg_.sdo_watchdog_timeout_endpoint, cfg_.watchdog_timeout_s));
      send(odrive::encode_sdo_write_u32(n, cfg_.sdo_enable_watchdog_endpoint, 1));
    }
    send(odrive::encode_set_input_vel(n, 0.0f, 0.0f));
    send(odrive::encode_set_axis_state(n, odrive::AxisState::kClosedLoopControl));
  }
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
}

void OdriveDrive::start(std::int64_t now_ns) {
  for (auto& a : axis_) a = Axis{};
  feedback_ = WheelFeedback{};
  state_ = DriveState::kStarting;
  reason_ = "";
  start_ns_ = now_ns;
  last_request_ns_ = now_ns;
  if (bus_usable(bus_.state())) send_start_sequence();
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
  } else {
    ++counters_.frames_ignored;  // our own commands from another host, other messages, bad lengths
  }
}

void OdriveDrive::poll(std::int64_t now_ns) {
  CanFrame f;
  for (int k = 0; k < kMaxFramesPerPoll && bus_.receive(f) == CanStatus::kOk; ++k) on_frame(f, now_ns);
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
  bool both_closed_loop = true;
  for (int i = 0; i < 2; ++i) {
    const Axis& a = axis_[i];
    both_closed_loop = both_closed_loop && a.heard && a.hb.axis_error == 0 &&
                       a.hb.axis_state == odrive::AxisState::kClosedLoopControl &&
                       now_ns - a.last_heartbeat_ns <= hb_timeout_ns;
  }

  if (state_ == DriveState::kStarting) {
    // Errors seen while starting may predate our Clear_Errors: retry until the start times out.
    if (both_closed_loop) {
      enter(DriveState::kReady, "");
    } else if (now_ns - start_ns_ > cfg_.start_timeout_ms * kNsPerMs) {
      const char* why = "start timed out";
      for (int i = 0; i < 2; ++i) {
        if (axis_[i].heard && axis_[i].hb.axis_error != 0) why = error_reason(i, axis_[i].hb.axis_error, cfg_.firmware);
      }
      enter(DriveState::kFault, why);
    } else if (now_ns - last_request_ns_ >= cfg_.start_retry_ms * kNsPerMs) {
      last_request_ns_ = now_ns;
      send_start_sequence();
    }
    return;
  }

  // kReady or kLost: an error or a dropped axis is a fault (needs start() again).
  for (int i = 0; i < 2; ++i) {
    const Axis& a = axis_[i];
    if (!a.heard) continue;
    if (a.hb.axis_error != 0) {
      enter(DriveState::kFault, error_reason(i, a.hb.axis_error, cfg_.firmware));
      return;
    }
    if (a.hb.axis_state != odrive::AxisState::kClosedLoopControl) {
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
  } else if (both_closed_loop) {  // kLost, heard again in closed loop without error
    enter(DriveState::kReady, "");
  }
}

void OdriveDrive::command(const double vel_turns_s[2], std::int64_t now_ns) {
  (void)now_ns;
  if (state_ != DriveState::kReady || !bus_usable(bus_.state())) {
    ++counters_.commands_refused;
    return;
  }
  float v[2] = {0.0f, 0.0f};
  if (std::isfinite(vel_turns_s[0]) && std::isfinite(vel_turns_s[1])) {
    v[0] = static_cast<float>(vel_turns_s[0]);
    v[1] = static_cast<float>(vel_turns_s[1]);
  } else {
    ++counters_.commands_refused;  // zero goes out instead
  }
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
  if (bus_usable(bus_.state())) {
    for (int i = 0; i < 2; ++i) send(odrive::encode_set_input_vel(cfg_.node_id[i], 0.0f, 0.0f));
    for (int i = 0; i < 2; ++i) send(odrive::encode_set_axis_state(cfg_.node_id[i], odrive::AxisState::kIdle));
  }
  state_ = DriveState::kDisabled;
  reason_ = "";
}

}  // namespace stereonav::hal
