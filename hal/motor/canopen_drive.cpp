// CanopenDrive: SDO setup, NMT start, the CiA 402 enable sequence and supervision of two drives.
#include "stereonav/hal/motor/canopen_drive.h"

#include <cmath>

namespace stereonav::hal {
namespace {

constexpr std::int64_t kNsPerMs = 1000000;
constexpr int kMaxFramesPerPoll = 256;

bool bus_usable(CanBusState s) { return s != CanBusState::kBusOff && s != CanBusState::kDown; }
const char* bus_reason(CanBusState s) { return s == CanBusState::kDown ? "bus_down" : "bus_off"; }

const char* side(int axis, const char* left, const char* right) { return axis == 0 ? left : right; }

}  // namespace

const char* validate(const CanopenConfig& c) {
  for (int i = 0; i < 2; ++i) {
    if (c.node_id[i] < 1 || c.node_id[i] > 127) return "canopen.node_id: 1..127";
  }
  if (c.node_id[0] == c.node_id[1]) return "canopen.node_id: left and right must differ";
  if (c.master_node_id < 1 || c.master_node_id > 127 || c.master_node_id == c.node_id[0] ||
      c.master_node_id == c.node_id[1]) {
    return "canopen.master_node_id: 1..127, not a drive's id";
  }
  if (!(c.vel_units_per_turn_s > 0.0) || !std::isfinite(c.vel_units_per_turn_s)) return "canopen.vel_units_per_turn_s: > 0";
  if (!(c.pos_units_per_turn > 0.0) || !std::isfinite(c.pos_units_per_turn)) return "canopen.pos_units_per_turn: > 0";
  if (c.master_heartbeat_ms == 0 || c.consumer_timeout_ms <= c.master_heartbeat_ms) {
    return "canopen.consumer_timeout_ms: > master_heartbeat_ms > 0";
  }
  if (c.producer_heartbeat_ms == 0 || c.heartbeat_timeout_ms <= c.producer_heartbeat_ms) {
    return "canopen.heartbeat_timeout_ms: > producer_heartbeat_ms > 0";
  }
  if (c.sdo_timeout_ms <= 0 || c.start_timeout_ms <= 0) return "canopen.sdo_timeout_ms / start_timeout_ms: > 0";
  if (c.watchdog_enabled && (c.abort_connection_option < 1 || c.abort_connection_option > 3)) {
    return "canopen.abort_connection_option (0x6007): 1 fault, 2 disable voltage or 3 quick stop";
  }
  return nullptr;
}

CanopenDrive::CanopenDrive(CanBus& bus, const CanopenConfig& config) : bus_(bus), cfg_(config) {
  build_setup(0);
  build_setup(1);
}

void CanopenDrive::build_setup(int i) {
  Axis& a = axis_[i];
  const std::uint32_t n = cfg_.node_id[i];
  a.step_count = 0;
  auto add = [&a](std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value, bool verify = false) {
    if (a.step_count < kMaxSetupSteps) a.steps[a.step_count++] = SetupStep{index, sub, size, value, verify};
  };
  constexpr std::uint32_t kPdoDisabled = 0x80000000u;  // COB-ID bit 31: PDO not valid
  const std::uint32_t consumer = (static_cast<std::uint32_t>(cfg_.master_node_id) << 16) | cfg_.consumer_timeout_ms;
  const std::uint32_t abort_option = static_cast<std::uint16_t>(cfg_.abort_connection_option);
  add(canopen::kObjModesOfOperation, 0, 1, static_cast<std::uint32_t>(canopen::kModeProfileVelocity));
  add(canopen::kObjProducerHeartbeatTime, 0, 2, cfg_.producer_heartbeat_ms);
  if (cfg_.watchdog_enabled) {
    add(canopen::kObjConsumerHeartbeatTime, 1, 4, consumer);
    add(canopen::kObjAbortConnectionOption, 0, 2, abort_option);
  }
  // RPDO1: controlword + target velocity, applied on receipt (transmission type 255).
  add(0x1400, 1, 4, kPdoDisabled | (canopen::kRpdo1Base + n));
  add(0x1600, 0, 1, 0);
  add(0x1600, 1, 4, 0x60400010u);
  add(0x1600, 2, 4, 0x60FF0020u);
  add(0x1600, 0, 1, 2);
  add(0x1400, 2, 1, 255);
  add(0x1400, 1, 4, canopen::kRpdo1Base + n);
  // TPDO1: statusword + velocity actual; TPDO2: position actual; event-driven with an event timer.
  add(0x1800, 1, 4, kPdoDisabled | (canopen::kTpdo1Base + n));
  add(0x1A00, 0, 1, 0);
  add(0x1A00, 1, 4, 0x60410010u);
  add(0x1A00, 2, 4, 0x606C0020u);
  add(0x1A00, 0, 1, 2);
  add(0x1800, 2, 1, 255);
  add(0x1800, 5, 2, cfg_.tpdo_event_timer_ms);
  add(0x1800, 1, 4, canopen::kTpdo1Base + n);
  add(0x1801, 1, 4, kPdoDisabled | (canopen::kTpdo2Base + n));
  add(0x1A01, 0, 1, 0);
  add(0x1A01, 1, 4, 0x60640020u);
  add(0x1A01, 0, 1, 1);
  add(0x1801, 2, 1, 255);
  add(0x1801, 5, 2, cfg_.tpdo_event_timer_ms);
  add(0x1801, 1, 4, canopen::kTpdo2Base + n);
  if (cfg_.watchdog_enabled) {  // the drive's side of the watchdog, read back
    add(canopen::kObjConsumerHeartbeatTime, 1, 4, consumer, true);
    add(canopen::kObjAbortConnectionOption, 0, 2, abort_option, true);
  }
}

void CanopenDrive::send(const CanFrame& f) {
  if (bus_.send(f) != CanStatus::kOk) ++counters_.send_failures;
}

void CanopenDrive::send_rpdo(int i, std::uint16_t controlword, std::int32_t target) {
  axis_[i].controlword = controlword;
  send(canopen::encode_rpdo1(cfg_.node_id[i], canopen::Rpdo1{controlword, target}));
}

void CanopenDrive::send_sdo(int i, std::int64_t now_ns) {
  Axis& a = axis_[i];
  const SetupStep& s = a.steps[a.step];
  send(s.verify ? canopen::encode_sdo_upload(cfg_.node_id[i], s.index, s.subindex)
                : canopen::encode_sdo_download(cfg_.node_id[i], s.index, s.subindex, s.value, s.size));
  a.sdo_pending = true;
  a.sdo_sent_ns = now_ns;
}

void CanopenDrive::send_stop() {
  if (!bus_usable(bus_.state())) {
    stop_pending_ = true;
    return;
  }
  for (int i = 0; i < 2; ++i) send_rpdo(i, canopen::kCwQuickStop, 0);
  stop_pending_ = false;
}

void CanopenDrive::enter(DriveState s, const char* reason) {
  if (s == state_) return;
  if (s == DriveState::kFault) ++counters_.faults;
  if (s == DriveState::kLost || s == DriveState::kFault) {
    for (auto& a : axis_) {
      a.heard = false;
      a.has_status = false;
    }
  }
  state_ = s;
  reason_ = reason;
  // The stop never depends on the caller: both drives get quick stop with target 0 now (or once
  // the bus is back).
  if (s == DriveState::kLost || s == DriveState::kFault) send_stop();
}

void CanopenDrive::start(std::int64_t now_ns) {
  for (int i = 0; i < 2; ++i) {
    Axis& a = axis_[i];
    a.step = 0;
    a.sdo_pending = false;
    a.cia402 = canopen::Cia402State::kUnknown;
    a.heard = a.has_position = a.has_velocity = a.has_status = false;
    a.controlword = 0;
    a.emcy_code = 0;
    a.nmt = canopen::NmtState::kBootUp;
  }
  feedback_ = WheelFeedback{};
  state_ = DriveState::kStarting;
  reason_ = "";
  stop_pending_ = false;
  start_ns_ = now_ns;
  next_master_hb_ns_ = now_ns;
  phase_ = Phase::kSdoSetup;
  if (!bus_usable(bus_.state())) return;  // poll() retries once the bus is back
  for (int i = 0; i < 2; ++i) {
    send(canopen::encode_nmt(canopen::NmtCommand::kEnterPreOperational, cfg_.node_id[i]));
    send_sdo(i, now_ns);
  }
}

void CanopenDrive::step_enable(int i, std::int64_t now_ns) {
  (void)now_ns;
  Axis& a = axis_[i];
  std::uint16_t cw = a.controlword;
  switch (a.cia402) {
    case canopen::Cia402State::kFault:
      if (!cfg_.clear_errors) {  // the fault is the operator's to look at, not ours to reset
        enter(DriveState::kFault, side(i, "left drive: CiA 402 fault at start (not reset without --clear-errors)",
                                       "right drive: CiA 402 fault at start (not reset without --clear-errors)"));
        phase_ = Phase::kIdle;
        return;
      }
      // Fault reset acts on the rising edge of bit 7: clear it first if it is already set.
      cw = (a.controlword & canopen::kCwFaultReset) ? canopen::kCwDisableVoltage : canopen::kCwFaultReset;
      break;
    case canopen::Cia402State::kSwitchOnDisabled: cw = canopen::kCwShutdown; break;
    case canopen::Cia402State::kReadyToSwitchOn: cw = canopen::kCwSwitchOn; break;
    case canopen::Cia402State::kSwitchedOn: cw = canopen::kCwEnableOperation; break;
    case canopen::Cia402State::kQuickStopActive: cw = canopen::kCwDisableVoltage; break;
    default: return;  // not ready yet, reacting to a fault, or already enabled: wait
  }
  send_rpdo(i, cw, 0);
}

void CanopenDrive::on_frame(const CanFrame& f, std::int64_t now_ns) {
  std::uint8_t n = 0;
  int i = -1;
  auto axis_of = [this](std::uint8_t node) { return node == cfg_.node_id[0] ? 0 : node == cfg_.node_id[1] ? 1 : -1; };
  canopen::NmtState nmt;
  canopen::SdoReply sdo;
  canopen::Emcy emcy;
  canopen::Tpdo1 t1;
  std::int32_t pos = 0;

  if (canopen::decode_heartbeat(f, &n, &nmt) && (i = axis_of(n)) >= 0) {
    Axis& a = axis_[i];
    a.heard = true;
    a.last_heartbeat_ns = now_ns;
    a.nmt = nmt;
  } else if (canopen::decode_sdo_reply(f, &n, &sdo) && (i = axis_of(n)) >= 0) {
    Axis& a = axis_[i];
    if (phase_ != Phase::kSdoSetup || !a.sdo_pending || a.step >= a.step_count) {
      ++counters_.frames_ignored;
      return;
    }
    const SetupStep& s = a.steps[a.step];
    if (sdo.index != s.index || sdo.subindex != s.subindex) {
      ++counters_.frames_ignored;
      return;
    }
    a.sdo_pending = false;
    if (s.verify) {
      const std::uint32_t mask = s.size >= 4 ? 0xFFFFFFFFu : (1u << (8 * s.size)) - 1u;
      const char* why = nullptr;
      if (sdo.kind != canopen::SdoReply::Kind::kUploadOk) {
        why = side(i, "left drive: watchdog read-back refused (SDO upload)", "right drive: watchdog read-back refused (SDO upload)");
      } else if ((sdo.value & mask) != (s.value & mask)) {
        why = s.index == canopen::kObjConsumerHeartbeatTime
                  ? side(i, "left drive: heartbeat consumer 0x1016:1 read back differs", "right drive: heartbeat consumer 0x1016:1 read back differs")
                  : side(i, "left drive: abort connection option 0x6007 read back differs", "right drive: abort connection option 0x6007 read back differs");
      }
      if (why != nullptr) {
        enter(DriveState::kFault, why);
        phase_ = Phase::kIdle;
        return;
      }
    } else if (sdo.kind != canopen::SdoReply::Kind::kDownloadOk) {
      enter(DriveState::kFault, side(i, "left drive: SDO setup write refused", "right drive: SDO setup write refused"));
      phase_ = Phase::kIdle;
      return;
    }
    if (++a.step < a.step_count) send_sdo(i, now_ns);
  } else if (canopen::decode_emcy(f, &n, &emcy) && (i = axis_of(n)) >= 0) {
    if (emcy.error_code == 0) return;  // "error reset / no error"
    axis_[i].emcy_code = emcy.error_code;
    if (state_ == DriveState::kReady || state_ == DriveState::kLost) {
      enter(DriveState::kFault, side(i, "left drive: EMCY", "right drive: EMCY"));
    }
  } else if (canopen::decode_tpdo1(f, &n, &t1) && (i = axis_of(n)) >= 0) {
    Axis& a = axis_[i];
    a.cia402 = canopen::decode_statusword(t1.statusword);
    a.has_status = true;
    feedback_.vel_turns_s[i] = t1.velocity_actual / cfg_.vel_units_per_turn_s;
    feedback_.stamp_ns = now_ns;
    a.has_velocity = true;
    if (phase_ == Phase::kEnable) step_enable(i, now_ns);
  } else if (canopen::decode_tpdo2(f, &n, &pos) && (i = axis_of(n)) >= 0) {
    feedback_.pos_turns[i] = pos / cfg_.pos_units_per_turn;
    feedback_.stamp_ns = now_ns;
    axis_[i].has_position = true;
  } else {
    ++counters_.frames_ignored;
    return;
  }
  feedback_.valid = axis_[0].has_position && axis_[1].has_position && axis_[0].has_velocity && axis_[1].has_velocity;
}

void CanopenDrive::poll(std::int64_t now_ns) {
  CanFrame f;
  for (int k = 0; k < kMaxFramesPerPoll && bus_.receive(f) == CanStatus::kOk; ++k) on_frame(f, now_ns);
  if (stop_pending_) send_stop();
  update_state(now_ns);
}

void CanopenDrive::update_state(std::int64_t now_ns) {
  if (state_ == DriveState::kDisabled || state_ == DriveState::kFault) return;
  const CanBusState bus = bus_.state();
  if (!bus_usable(bus)) {
    if (state_ != DriveState::kStarting) enter(DriveState::kLost, bus_reason(bus));
    return;
  }
  const std::int64_t hb_timeout_ns = cfg_.heartbeat_timeout_ms * kNsPerMs;

  if (state_ == DriveState::kStarting) {
    if (now_ns - start_ns_ > cfg_.start_timeout_ms * kNsPerMs) {
      enter(DriveState::kFault, phase_ == Phase::kSdoSetup ? "start timed out in SDO setup" : "start timed out enabling");
      phase_ = Phase::kIdle;
      return;
    }
    // While starting, we feed the drives' heartbeat consumers ourselves.
    master_heartbeat_if_due(now_ns);
    if (phase_ == Phase::kSdoSetup) {
      bool done = true;
      for (int i = 0; i < 2; ++i) {
        Axis& a = axis_[i];
        if (a.step < a.step_count) {
          done = false;
          if (!a.sdo_pending || now_ns - a.sdo_sent_ns > cfg_.sdo_timeout_ms * kNsPerMs) send_sdo(i, now_ns);
        }
      }
      if (done) {
        phase_ = Phase::kEnable;
        for (int i = 0; i < 2; ++i) send(canopen::encode_nmt(canopen::NmtCommand::kStart, cfg_.node_id[i]));
      }
      return;
    }
    bool both = true;
    for (const Axis& a : axis_) {
      both = both && a.has_status && a.cia402 == canopen::Cia402State::kOperationEnabled && a.heard &&
             a.nmt == canopen::NmtState::kOperational;
    }
    if (both) {
      phase_ = Phase::kRunning;
      enter(DriveState::kReady, "");
    }
    return;
  }

  // kReady / kLost. In kLost we quick-stopped the drives ourselves: only a real fault counts.
  for (int i = 0; i < 2; ++i) {
    const Axis& a = axis_[i];
    const bool faulted = a.cia402 == canopen::Cia402State::kFault || a.cia402 == canopen::Cia402State::kFaultReactionActive;
    if (a.has_status && a.cia402 != canopen::Cia402State::kOperationEnabled && (state_ == DriveState::kReady || faulted)) {
      enter(DriveState::kFault, a.cia402 == canopen::Cia402State::kFault || a.cia402 == canopen::Cia402State::kFaultReactionActive
                                    ? side(i, "left drive: CiA 402 fault", "right drive: CiA 402 fault")
                                    : side(i, "left drive left operation enabled", "right drive left operation enabled"));
      return;
    }
    if (a.heard && a.nmt != canopen::NmtState::kOperational) {
      enter(DriveState::kFault, a.nmt == canopen::NmtState::kBootUp
                                    ? side(i, "left drive rebooted", "right drive rebooted")
                                    : side(i, "left drive left NMT operational", "right drive left NMT operational"));
      return;
    }
  }
  if (state_ == DriveState::kReady) {
    for (int i = 0; i < 2; ++i) {
      if (now_ns - axis_[i].last_heartbeat_ns > hb_timeout_ns) {
        ++counters_.heartbeat_timeouts;
        enter(DriveState::kLost, side(i, "left drive heartbeat lost", "right drive heartbeat lost"));
        return;
      }
    }
  } else {
    bool both = !stop_pending_;
    for (const Axis& a : axis_) {
      both = both && a.heard && a.has_status && now_ns - a.last_heartbeat_ns <= hb_timeout_ns;
    }
    if (both) {
      // Heard again: walk the (quick-stopped) drives back to Operation Enabled from zero.
      state_ = DriveState::kStarting;
      reason_ = "";
      phase_ = Phase::kEnable;
      start_ns_ = now_ns;
      for (int i = 0; i < 2; ++i) step_enable(i, now_ns);
    }
  }
}

void CanopenDrive::master_heartbeat_if_due(std::int64_t now_ns) {
  if (now_ns < next_master_hb_ns_) return;
  send(canopen::encode_heartbeat(cfg_.master_node_id, canopen::NmtState::kOperational));
  // Keep the period on average (commands come at the control rate, not at the heartbeat rate);
  // after a gap, start afresh rather than sending a burst.
  const std::int64_t period = cfg_.master_heartbeat_ms * kNsPerMs;
  next_master_hb_ns_ = now_ns - next_master_hb_ns_ > period ? now_ns + period : next_master_hb_ns_ + period;
}

void CanopenDrive::command(const double vel_turns_s[2], std::int64_t now_ns) {
  double v[2] = {0.0, 0.0};
  const bool finite = std::isfinite(vel_turns_s[0]) && std::isfinite(vel_turns_s[1]);
  if (finite) {
    v[0] = vel_turns_s[0];
    v[1] = vel_turns_s[1];
  }
  const bool zero = std::round(v[0] * cfg_.vel_units_per_turn_s) == 0.0 && std::round(v[1] * cfg_.vel_units_per_turn_s) == 0.0;
  // A zero (a stop) goes out in any state while the bus is usable; motion only when ready.
  if (!bus_usable(bus_.state()) || (state_ != DriveState::kReady && !zero)) {
    ++counters_.commands_refused;
    return;
  }
  if (!finite) ++counters_.commands_refused;  // zero goes out instead
  const std::uint64_t failures = counters_.send_failures;
  if (state_ != DriveState::kReady) {
    // Not ready: target 0 with the enable walk's own controlword while starting (so the walk goes
    // on), else quick stop. Our heartbeat is not fed by this: only real setpoints feed it.
    for (int i = 0; i < 2; ++i) {
      send_rpdo(i, state_ == DriveState::kStarting ? axis_[i].controlword : canopen::kCwQuickStop, 0);
    }
    if (counters_.send_failures == failures) ++counters_.setpoints_sent;
    return;
  }
  for (int i = 0; i < 2; ++i) {
    double units = std::round(v[i] * cfg_.vel_units_per_turn_s);
    if (units > 2147483647.0) units = 2147483647.0;
    if (units < -2147483648.0) units = -2147483648.0;
    send_rpdo(i, canopen::kCwEnableOperation, static_cast<std::int32_t>(units));
  }
  // Our heartbeat feeds the drives' consumers: only real setpoints keep it going.
  master_heartbeat_if_due(now_ns);
  if (counters_.send_failures == failures) ++counters_.setpoints_sent;
}

void CanopenDrive::stop(std::int64_t now_ns) {
  (void)now_ns;
  if (state_ == DriveState::kReady && bus_usable(bus_.state())) {
    // Enabled: zero on the profile ramp, then shutdown (power off).
    for (int i = 0; i < 2; ++i) send_rpdo(i, canopen::kCwEnableOperation, 0);
    for (int i = 0; i < 2; ++i) send_rpdo(i, canopen::kCwShutdown, 0);
  } else {
    send_stop();  // any other state: quick stop, never an enable
  }
  phase_ = Phase::kIdle;
  state_ = DriveState::kDisabled;
  reason_ = "";
}

}  // namespace stereonav::hal
