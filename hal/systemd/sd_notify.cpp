#include "stereonav/hal/sd_notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace stereonav::hal {
namespace {

static_assert(sizeof(sockaddr_un) <= 112, "SystemdNotifier::addr_ too small for sockaddr_un");

// A decimal without sign, suffix or overflow; false otherwise.
bool parse_unsigned(const char* text, unsigned long long* out) {
  if (text == nullptr || *text < '0' || *text > '9') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(text, &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = v;
  return true;
}

}  // namespace

SystemdNotifier SystemdNotifier::from_environment() {
  return from_values(std::getenv("NOTIFY_SOCKET"), std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"),
                     static_cast<long>(::getpid()));
}

SystemdNotifier SystemdNotifier::from_values(const char* notify_socket, const char* watchdog_usec,
                                             const char* watchdog_pid, long own_pid) {
  SystemdNotifier n;
  unsigned long long usec = 0;
  unsigned long long pid = 0;
  const bool pid_ok = watchdog_pid == nullptr ||
                      (parse_unsigned(watchdog_pid, &pid) && pid == static_cast<unsigned long long>(own_pid));
  if (parse_unsigned(watchdog_usec, &usec) && usec > 0 && pid_ok) {
    n.watchdog_usec_ = std::chrono::microseconds(static_cast<std::chrono::microseconds::rep>(usec));
  }

  // "/path" is a file-system socket, "@name" one in the abstract namespace (leading NUL).
  if (notify_socket == nullptr || (notify_socket[0] != '/' && notify_socket[0] != '@')) return n;
  const std::size_t len = std::strlen(notify_socket);
  sockaddr_un sa{};
  if (len >= sizeof(sa.sun_path)) return n;
  sa.sun_family = AF_UNIX;
  std::memcpy(sa.sun_path, notify_socket, len);
  if (sa.sun_path[0] == '@') sa.sun_path[0] = '\0';
  // The abstract name is exactly `len` bytes; a path gets its terminating NUL counted too.
  const std::size_t addr_len = offsetof(sockaddr_un, sun_path) + len + (notify_socket[0] == '/' ? 1 : 0);

  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return n;
  n.fd_ = fd;
  std::memcpy(n.addr_, &sa, sizeof(sa));
  n.addr_len_ = static_cast<unsigned>(addr_len);
  return n;
}

SystemdNotifier::SystemdNotifier(SystemdNotifier&& other) noexcept { *this = std::move(other); }

SystemdNotifier& SystemdNotifier::operator=(SystemdNotifier&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    std::memcpy(addr_, other.addr_, sizeof(addr_));
    addr_len_ = other.addr_len_;
    watchdog_usec_ = other.watchdog_usec_;
    other.fd_ = -1;
  }
  return *this;
}

SystemdNotifier::~SystemdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool SystemdNotifier::notify(std::string_view state) const {
  if (fd_ < 0 || state.empty()) return false;
  // Non-blocking: with systemd slow to read, a lost WATCHDOG=1 is better than a stalled control loop.
  const ssize_t sent = ::sendto(fd_, state.data(), state.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
                                reinterpret_cast<const sockaddr*>(addr_), static_cast<socklen_t>(addr_len_));
  return sent == static_cast<ssize_t>(state.size());
}

}  // namespace stereonav::hal
