// The driver interface the app uses for a two-wheel base, whatever the controller protocol.
// Axis 0 = left, 1 = right. Velocities are in turns/s of the controller's axis (motor side: the
// caller's DiffDriveKinematics applies gear ratio and direction signs), positions in axis turns.
//
// Contract (every implementation, tested for both):
// - Nothing moves before start(); start() only begins a sequence, poll() advances it on the bus
//   traffic and the injected time; state() is kReady when both axes are in closed-loop velocity
//   control, alive, and the controllers' own watchdog is armed and read back (unless the board
//   says `watchdog: off`).
// - command() is the ONLY thing that sends setpoints, and it sends them at once (no queue, so no
//   stale setpoint can go out later). A zero command (a stop) is always sent while the bus is
//   usable, in any state; a non-zero one only when state() is kReady (else refused, nothing sent).
//   Real setpoints feed the controller's own watchdog; nothing but command() and the stops does.
// - stop() sends zero velocity and the idle / quick-stop request to EVERY axis, in any state.
// - Entering kLost or kFault, the drive itself sends zero velocity and the idle / quick-stop
//   request to every axis (at once, or as soon as the bus is usable again), so the stop never
//   depends on the caller's path and the last velocity frame of every axis on the bus is a zero.
// - Heartbeat silence longer than the configured timeout -> kLost; a controller error, fault or
//   EMCY -> kFault, with fault_reason() naming it. Leaving kFault needs start() again after the
//   cause is gone; from kLost, once both controllers are heard again without error, the drive
//   runs its start sequence again by itself (kStarting, then kReady; the caller's SetpointGate
//   restarts the setpoints from zero).
// - Bus-off / down -> kLost (reason "bus_off" / "bus_down"), nothing sent until the bus is back.
// - Never blocks, never allocates after construction, never throws.
#pragma once

#include <cstdint>

namespace stereonav::hal {

enum class DriveState : std::uint8_t {
  kDisabled,  // not started, or stopped: the axes are idle / not enabled
  kStarting,  // start sequence in progress
  kReady,     // closed-loop velocity control on both axes, heard recently: command() drives
  kFault,     // a controller reported an error / fault / EMCY, or the start sequence timed out
  kLost,      // controller heartbeat timed out, or the bus is off / down
};

constexpr const char* to_string(DriveState s) {
  switch (s) {
    case DriveState::kDisabled: return "disabled";
    case DriveState::kStarting: return "starting";
    case DriveState::kReady: return "ready";
    case DriveState::kFault: return "fault";
    case DriveState::kLost: return "lost";
  }
  return "unknown";
}

struct WheelFeedback {
  double pos_turns[2] = {0.0, 0.0};    // axis position, turns (controller's count, unwrapped)
  double vel_turns_s[2] = {0.0, 0.0};  // axis velocity, turns/s
  std::int64_t stamp_ns = 0;           // injected time at which the newer of the two axes arrived
  bool valid = false;                  // both axes reported at least once since start()
};

struct DriveCounters {
  std::uint64_t setpoints_sent = 0;     // command() calls that went onto the bus (both axes; zeros included)
  std::uint64_t commands_refused = 0;   // non-zero command() calls while not kReady, or non-finite input
  std::uint64_t frames_ignored = 0;     // received frames not addressed to / not understood by us
  std::uint64_t send_failures = 0;      // bus send() results other than kOk
  std::uint64_t heartbeat_timeouts = 0;
  std::uint64_t faults = 0;
};

class WheelDrive {
 public:
  virtual ~WheelDrive() = default;
  // Begins bringing both axes to closed-loop velocity control (also the way out of kFault).
  virtual void start(std::int64_t now_ns) = 0;
  // Drains the bus, updates state and feedback, checks timeouts. Sends only start-sequence frames.
  virtual void poll(std::int64_t now_ns) = 0;
  // A setpoint (turns/s per axis): sent at once when kReady; a zero is sent in any state while the
  // bus is usable; feeds the controllers' watchdog.
  virtual void command(const double vel_turns_s[2], std::int64_t now_ns) = 0;
  // Zero velocity, then the axes idle / disabled (quick stop unless enabled), in any state;
  // state() becomes kDisabled.
  virtual void stop(std::int64_t now_ns) = 0;
  virtual DriveState state() const = 0;
  virtual WheelFeedback feedback() const = 0;
  virtual const char* fault_reason() const = 0;  // "" when none; a static string otherwise
  virtual DriveCounters counters() const = 0;
};

}  // namespace stereonav::hal
