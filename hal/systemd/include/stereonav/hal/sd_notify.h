// systemd's notify protocol without libsystemd: one Unix datagram per message to $NOTIFY_SOCKET
// (sd_notify(3)). The service unit is Type=notify with WatchdogSec: the app sends READY=1 once it
// runs, then WATCHDOG=1 at least every watchdog_interval(), or systemd restarts it.
// Set up once at start (reads the environment, opens the socket); notify() then neither allocates
// nor reads the environment, so it may be called from the frame loop.
#pragma once

#include <chrono>
#include <string_view>

namespace stereonav::hal {

class SystemdNotifier {
 public:
  // From $NOTIFY_SOCKET, $WATCHDOG_USEC and $WATCHDOG_PID. Not under systemd: disabled, and every
  // notify() is a no-op returning false.
  static SystemdNotifier from_environment();
  // The same from explicit values (nullptr = unset), for tests. own_pid is compared to
  // watchdog_pid as systemd asks ($WATCHDOG_PID names the process meant to feed the watchdog).
  static SystemdNotifier from_values(const char* notify_socket, const char* watchdog_usec,
                                     const char* watchdog_pid, long own_pid);

  SystemdNotifier() = default;
  SystemdNotifier(SystemdNotifier&& other) noexcept;
  SystemdNotifier& operator=(SystemdNotifier&& other) noexcept;
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;
  ~SystemdNotifier();

  // A socket address was given and the socket is open.
  bool enabled() const { return fd_ >= 0; }
  // Sends `state` ("READY=1", "WATCHDOG=1", "STATUS=...", several lines allowed) as one datagram.
  // False when disabled or when the send failed (systemd gone, or its queue full: never blocks),
  // and the caller keeps running.
  bool notify(std::string_view state) const;
  bool ready() const { return notify("READY=1"); }
  bool watchdog() const { return notify("WATCHDOG=1"); }
  bool stopping() const { return notify("STOPPING=1"); }

  // How often to send WATCHDOG=1: half of WatchdogSec, as sd_watchdog_enabled(3) advises.
  // Zero when the unit has no watchdog (or it is meant for another process).
  std::chrono::microseconds watchdog_interval() const { return watchdog_usec_ / 2; }

 private:
  int fd_ = -1;
  // sockaddr_un, kept as bytes so this header needs no OS headers.
  alignas(8) unsigned char addr_[112] = {};
  unsigned addr_len_ = 0;
  std::chrono::microseconds watchdog_usec_{0};
};

}  // namespace stereonav::hal
