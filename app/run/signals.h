// What stops a run from outside and what tells systemd it is alive: the stop signals (SIGHUP,
// SIGINT, SIGQUIT, SIGTERM: one async-signal-safe flag) and the systemd watchdog, fed from the
// loop itself on the wall clock so that a hung loop gets the service restarted.
#pragma once

#include <csignal>
#include <cstdint>

#include "stereonav/hal/sd_notify.h"

namespace stereonav::app {

// The flag the handlers set (0: no stop requested); the loop's SleepWaiter ends a sleep on it.
volatile std::sig_atomic_t* stop_signal_flag();
void install_stop_signals();   // the same controlled stop for each of RunLoop::kStopSignals
const char* signal_name(int sig);

// Type=notify, WatchdogSec: READY once the loop runs, then WATCHDOG=1 every watchdog_interval();
// disabled (every call a no-op) when $NOTIFY_SOCKET is not set.
class SystemdWatchdog {
 public:
  // Reads the environment, sends READY=1; the first WATCHDOG=1 is due at `wall_now_ns`.
  void start(hal::SystemdNotifier notifier, std::int64_t wall_now_ns);
  // Sends WATCHDOG=1 when due; true when it sent one.
  bool feed(std::int64_t wall_now_ns);
  void stopping() { notifier_.stopping(); }
  // STATUS=STATE: reason (what `systemctl status` shows), at every state change; no allocation.
  void status(const char* state, const char* reason) const;
  std::int64_t interval_ns() const { return interval_ns_; }

 private:
  hal::SystemdNotifier notifier_;
  std::int64_t interval_ns_ = 0, next_ns_ = 0;
};

}  // namespace stereonav::app
