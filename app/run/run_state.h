// The run's state bookkeeping: why the robot is held (HoldCause, from the safety gate's reason and
// the navigator's status) and the state log (every transition with its reason, capacity sized at
// init, so recording allocates nothing in the loop).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "run/log_writer.h"
#include "run/loop.h"

namespace stereonav::app {

// Why the robot is held, coarse enough that a change is an event worth a log line.
enum class HoldCause : std::uint8_t {
  kNone, kStarting, kStale, kFutureStamp, kCollecting, kEstop, kEstopLatched, kDriveNotReady, kDriveLost, kBusOff,
  kRecovering, kInvalid, kMap, kNoGoal, kGoalReached, kClosestReachable, kNoPath, kDriveFault,
};

// The gate's reason first; when it lets the setpoint through, the navigator's (no goal, goal
// reached or only the closest reachable point, no path).
HoldCause hold_cause(control::StopReason gate_reason, bool has_goal, const plan::NavigatorStatus& nav);

// The status LED's level for a state at time t_ns (monotonic), so that a person next to the robot
// can tell them apart: RUNNING on; HOLD blinking at 1 Hz; INIT / WAIT_* a 0.1 s flash each
// second (starting); FAULT blinking at 5 Hz. Off when the run has ended.
bool status_led_on(RunState s, std::int64_t t_ns);

// One line on stdout (journald reads whole lines) through the run log's writer thread, and to the
// sink when one is set (the recording's /log; called on the loop's thread, must not allocate).
// Through the run log (run/log_writer.h): severity kInfo, or as given.
void log_line(const char* line);
void log_line(Severity severity, const char* line);
using LogSink = void (*)(void* context, const char* line);
void set_log_sink(LogSink sink, void* context);  // null: none

class StateLog {
 public:
  static constexpr std::size_t kCapacity = 1024;
  StateLog() { changes_.reserve(kCapacity); }

  // Records from -> to at t_s (`reason` truncated to StateChange::reason; may alias the caller's
  // text buffer) and logs the line; beyond kCapacity changes are counted, not kept.
  const StateChange& record(double t_s, RunState from, RunState to, const char* reason);

  const std::vector<StateChange>& changes() const { return changes_; }
  std::uint64_t dropped() const { return dropped_; }
  bool empty() const { return changes_.empty(); }
  // The last recorded reason ("" when none).
  const char* last_reason() const { return changes_.empty() ? "" : changes_.back().reason; }

 private:
  std::vector<StateChange> changes_;
  std::uint64_t dropped_ = 0;
  StateChange last_;  // the latest, also when dropped
};

}  // namespace stereonav::app
