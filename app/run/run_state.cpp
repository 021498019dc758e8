// State names, hold causes and the state log (see run_state.h).
#include "run/run_state.h"

#include <cstdio>

namespace stereonav::app {

const char* to_string(RunState s) {
  switch (s) {
    case RunState::kInit: return "INIT";
    case RunState::kWaitCamera: return "WAIT_CAMERA";
    case RunState::kWaitControllers: return "WAIT_CONTROLLERS";
    case RunState::kRunning: return "RUNNING";
    case RunState::kHold: return "HOLD";
    case RunState::kFault: return "FAULT";
  }
  return "UNKNOWN";
}

HoldCause hold_cause(control::StopReason gate_reason, bool has_goal, const plan::NavigatorStatus& nav) {
  using R = control::StopReason;
  switch (gate_reason) {
    case R::kNone: break;
    case R::kStarting: return HoldCause::kStarting;
    case R::kNoFrame:
    case R::kFrameStale: return HoldCause::kStale;
    case R::kFrameFromFuture: return HoldCause::kFutureStamp;
    case R::kCollectingFrames: return HoldCause::kCollecting;
    case R::kMapNotReady: return HoldCause::kMap;
    case R::kDriveNotReady: return HoldCause::kDriveNotReady;
    case R::kDriveLost: return HoldCause::kDriveLost;
    case R::kDriveFault: return HoldCause::kDriveFault;
    case R::kBusOff: return HoldCause::kBusOff;
    case R::kRecovering: return HoldCause::kRecovering;
    case R::kEstop: return HoldCause::kEstop;
    case R::kEstopLatched: return HoldCause::kEstopLatched;
    case R::kInvalidRequest: return HoldCause::kInvalid;
  }
  if (!has_goal) return HoldCause::kNoGoal;
  if (nav.goal_reached) return nav.reachable ? HoldCause::kGoalReached : HoldCause::kClosestReachable;
  if (!nav.has_path) return HoldCause::kNoPath;
  return HoldCause::kNone;
}

bool status_led_on(RunState s, std::int64_t t_ns) {
  const std::int64_t ms = (t_ns / 1000000) % 1000;
  switch (s) {
    case RunState::kRunning: return true;
    case RunState::kHold: return ms < 500;
    case RunState::kFault: return ms % 200 < 100;
    default: return ms < 100;
  }
}

namespace {
LogSink g_sink = nullptr;
void* g_sink_context = nullptr;
}  // namespace

void set_log_sink(LogSink sink, void* context) {
  g_sink = sink;
  g_sink_context = context;
}

void log_line(const char* line) { log_line(Severity::kInfo, line); }

void log_line(Severity severity, const char* line) {
  run_log().write(severity, line);
  if (g_sink != nullptr) g_sink(g_sink_context, line);
}

const StateChange& StateLog::record(double t_s, RunState from, RunState to, const char* reason) {
  StateChange c;
  c.t_s = t_s;
  c.from = from;
  c.to = to;
  std::size_t n = 0;  // `reason` may be the caller's text buffer: copy by hand, no overlapping snprintf
  while (reason[n] != '\0' && n + 1 < sizeof c.reason) {
    c.reason[n] = reason[n];
    ++n;
  }
  c.reason[n] = '\0';
  if (changes_.size() < changes_.capacity()) {
    changes_.push_back(c);
  } else {
    ++dropped_;
  }
  char line[384];
  std::snprintf(line, sizeof line, "state %s -> %s at t=%.2fs: %s", to_string(from), to_string(to), c.t_s, c.reason);
  log_line(to == RunState::kFault ? Severity::kError : Severity::kNotice, line);
  last_ = c;
  return last_;
}

}  // namespace stereonav::app
