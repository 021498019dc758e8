// The safety gate: every rule of the header, in priority order, on the caller's time.
#include <cmath>

#include "stereonav/algo/control/setpoint_gate.h"

namespace stereonav::control {
namespace {

constexpr double kEps = 1e-9;

bool positive(double x) { return std::isfinite(x) && x > 0.0; }

double clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }

double clamped_dt_s(const GateConfig& c, double dt_s) {
  if (!(dt_s > 0.0)) return 0.0;
  const double max_dt = c.max_dt_ms * 1e-3;
  return dt_s > max_dt ? max_dt : dt_s;
}

}  // namespace

ConfigError validate(const GateConfig& c) {
  if (!positive(c.max_frame_age_ms)) return "max_frame_age_ms";
  if (!std::isfinite(c.future_stamp_tolerance_ms) || c.future_stamp_tolerance_ms < 0.0) {
    return "future_stamp_tolerance_ms";
  }
  if (c.fresh_frames_to_resume < 1) return "fresh_frames_to_resume";
  if (!positive(c.v_max_mps)) return "v_max_mps";
  if (!positive(c.omega_max_radps)) return "omega_max_radps";
  if (!positive(c.a_max_mps2)) return "a_max_mps2";
  if (!positive(c.alpha_max_radps2)) return "alpha_max_radps2";
  if (!positive(c.max_dt_ms)) return "max_dt_ms";
  return nullptr;
}

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kStarting: return "starting";
    case StopReason::kNoFrame: return "no_frame";
    case StopReason::kFrameStale: return "frame_stale";
    case StopReason::kFrameFromFuture: return "frame_from_future";
    case StopReason::kCollectingFrames: return "collecting_frames";
    case StopReason::kMapNotReady: return "map_not_ready";
    case StopReason::kDriveNotReady: return "drive_not_ready";
    case StopReason::kDriveLost: return "drive_lost";
    case StopReason::kDriveFault: return "drive_fault";
    case StopReason::kBusOff: return "bus_off";
    case StopReason::kRecovering: return "recovering";
    case StopReason::kEstop: return "estop";
    case StopReason::kEstopLatched: return "estop_latched";
    case StopReason::kInvalidRequest: return "invalid_request";
  }
  return "unknown";
}

GateOutput SetpointGate::update(const GateInputs& in) {
  double dt_s = 0.0;
  if (have_last_ns_ && in.now_ns > last_ns_) dt_s = static_cast<double>(in.now_ns - last_ns_) * 1e-9;
  dt_s = clamped_dt_s(c_, dt_s);
  if (in.future_frame_grabbed) {
    distrust_ = in.have_frame;
    distrust_seq_ = in.frame_seq;
  }
  last_ns_ = in.now_ns;
  have_last_ns_ = true;

  // Freshness is counted every cycle whatever else stops us, on the frames' own capture stamps.
  const std::int64_t max_age_ns = static_cast<std::int64_t>(c_.max_frame_age_ms * 1e6);
  const std::int64_t future_ns = static_cast<std::int64_t>(c_.future_stamp_tolerance_ms * 1e6);
  const std::int64_t age_ns = in.now_ns - in.frame_stamp_ns;
  const bool from_future = (in.have_frame && age_ns < -future_ns) || in.future_frame_grabbed;
  const bool distrusted = distrust_ && in.frame_seq == distrust_seq_;
  const bool fresh = in.have_frame && !from_future && !distrusted && age_ns <= max_age_ns;
  if (!fresh) {
    fresh_count_ = 0;
  } else if (!have_seq_ || in.frame_seq != last_seq_) {
    if (fresh_count_ < c_.fresh_frames_to_resume) ++fresh_count_;
  }
  if (in.have_frame) {
    have_seq_ = true;
    last_seq_ = in.frame_seq;
  }

  // The e-stop latch: set while asserted, cleared only by rearm() after a release.
  if (in.estop_asserted) {
    estop_latched_ = true;
    estop_seen_released_ = false;
  } else if (estop_latched_) {
    estop_seen_released_ = true;
  }

  const bool blocked = !in.bus_ok || in.drive != DriveStatus::kReady;
  StopReason reason = StopReason::kNone;
  if (in.estop_asserted) {
    reason = StopReason::kEstop;
  } else if (estop_latched_) {
    reason = StopReason::kEstopLatched;
  } else if (!in.bus_ok) {
    reason = StopReason::kBusOff;
  } else if (in.drive == DriveStatus::kFault) {
    reason = StopReason::kDriveFault;
  } else if (in.drive == DriveStatus::kLost) {
    reason = StopReason::kDriveLost;
  } else if (in.drive != DriveStatus::kReady) {
    reason = StopReason::kDriveNotReady;
  } else if (!in.have_frame) {
    reason = StopReason::kNoFrame;
  } else if (from_future) {
    reason = StopReason::kFrameFromFuture;
  } else if (!fresh) {
    reason = StopReason::kFrameStale;
  } else if (fresh_count_ < c_.fresh_frames_to_resume) {
    reason = StopReason::kCollectingFrames;
  } else if (!in.map_ok) {
    reason = StopReason::kMapNotReady;
  } else if (was_blocked_) {
    reason = StopReason::kRecovering;  // first cycle with drive and bus back: zero, ramp from zero
  } else if (!std::isfinite(in.request.v_mps) || !std::isfinite(in.request.omega_radps)) {
    reason = StopReason::kInvalidRequest;
  }
  was_blocked_ = blocked;

  GateOutput out;
  out.reason = reason;
  if (reason != StopReason::kNone) {
    last_ = Twist2d{};
    return out;
  }
  started_ = true;
  const double v_target = clamp(in.request.v_mps, -c_.v_max_mps, c_.v_max_mps);
  const double w_target = clamp(in.request.omega_radps, -c_.omega_max_radps, c_.omega_max_radps);
  const double dv = c_.a_max_mps2 * dt_s;
  const double dw = c_.alpha_max_radps2 * dt_s;
  out.cmd.v_mps = clamp(v_target, last_.v_mps - dv, last_.v_mps + dv);
  out.cmd.omega_radps = clamp(w_target, last_.omega_radps - dw, last_.omega_radps + dw);
  out.limited = out.cmd.v_mps != in.request.v_mps || out.cmd.omega_radps != in.request.omega_radps;
  last_ = out.cmd;
  return out;
}

bool SetpointGate::rearm() {
  if (!estop_latched_ || !estop_seen_released_) return false;
  estop_latched_ = false;
  return true;
}

const char* check_setpoint_invariant(const GateConfig& c, const Twist2d& prev, const GateOutput& out,
                                     double dt_s) {
  const Twist2d& t = out.cmd;
  if (!std::isfinite(t.v_mps) || !std::isfinite(t.omega_radps)) return "setpoint not finite";
  if (std::fabs(t.v_mps) > c.v_max_mps + kEps) return "|v| > v_max";
  if (std::fabs(t.omega_radps) > c.omega_max_radps + kEps) return "|omega| > omega_max";
  if (out.reason != StopReason::kNone) {
    if (t.v_mps != 0.0 || t.omega_radps != 0.0) return "stopped (reason set) but setpoint not zero";
    return nullptr;  // a stop is exempt from the rate limit (see the header)
  }
  const double dt = clamped_dt_s(c, dt_s);
  if (std::fabs(t.v_mps - prev.v_mps) > c.a_max_mps2 * dt + kEps) return "|dv| > a_max*dt";
  if (std::fabs(t.omega_radps - prev.omega_radps) > c.alpha_max_radps2 * dt + kEps) return "|domega| > alpha_max*dt";
  return nullptr;
}

}  // namespace stereonav::control
