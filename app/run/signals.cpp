// Stop signals and the systemd watchdog (see signals.h).
#include "run/signals.h"

#include <chrono>
#include <cstdio>
#include <string_view>

#include "run/loop.h"

namespace stereonav::app {

namespace {
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }
}  // namespace

volatile std::sig_atomic_t* stop_signal_flag() { return &g_stop_signal; }

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  // A dropped ssh session is SIGHUP, Ctrl-Backslash SIGQUIT: the same controlled stop.
  for (const int sig : RunLoop::kStopSignals) ::sigaction(sig, &sa, nullptr);
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGHUP: return "SIGHUP";
    case SIGINT: return "SIGINT";
    case SIGQUIT: return "SIGQUIT";
    case SIGTERM: return "SIGTERM";
    default: return "signal";
  }
}

void RunLoop::request_stop(int signal_number) { g_stop_signal = signal_number; }

void SystemdWatchdog::start(hal::SystemdNotifier notifier, std::int64_t wall_now_ns) {
  notifier_ = std::move(notifier);
  interval_ns_ = std::chrono::duration_cast<std::chrono::nanoseconds>(notifier_.watchdog_interval()).count();
  next_ns_ = wall_now_ns;
  notifier_.ready();
}

bool SystemdWatchdog::feed(std::int64_t wall_now_ns) {
  if (interval_ns_ <= 0 || wall_now_ns < next_ns_) return false;
  notifier_.watchdog();
  next_ns_ = wall_now_ns + interval_ns_;
  return true;
}

void SystemdWatchdog::status(const char* state, const char* reason) const {
  if (!notifier_.enabled()) return;
  char text[320];
  const int n = std::snprintf(text, sizeof text, "STATUS=%s: %s", state, reason);
  if (n > 0) notifier_.notify(std::string_view(text, static_cast<std::size_t>(n) < sizeof text ? n : sizeof text - 1));
}

}  // namespace stereonav::app
