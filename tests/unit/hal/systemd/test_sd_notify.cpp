// SystemdNotifier speaks sd_notify's datagram protocol: a test socket stands in for systemd.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/sd_notify.h"

namespace stereonav::hal {
namespace {

// A datagram socket bound to `name` ("/path" or "@abstract"), as systemd's notify socket is.
class FakeSystemd {
 public:
  explicit FakeSystemd(const std::string& name) : name_(name) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un sa{};
    sa.sun_family = AF_UNIX;
    std::memcpy(sa.sun_path, name.data(), name.size());
    socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    if (name[0] == '@') {
      sa.sun_path[0] = '\0';
    } else {
      ::unlink(name.c_str());
      len += 1;
    }
    bound_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&sa), len) == 0;
  }
  ~FakeSystemd() {
    if (fd_ >= 0) ::close(fd_);
    if (name_[0] == '/') ::unlink(name_.c_str());
  }
  bool bound() const { return bound_; }
  // The next datagram, or "" when none is waiting.
  std::string receive() {
    char buf[256];
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), MSG_DONTWAIT);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }

 private:
  std::string name_;
  int fd_ = -1;
  bool bound_ = false;
};

std::string temp_socket_path() {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp != nullptr && tmp[0] == '/' ? tmp : "/tmp") + "/stereonav-notify-" +
         std::to_string(::getpid()) + ".sock";
}

TEST(SdNotify, WithoutNotifySocketEverythingIsANoOp) {
  const auto n = SystemdNotifier::from_values(nullptr, nullptr, nullptr, 1);
  EXPECT_FALSE(n.enabled());
  EXPECT_FALSE(n.ready());
  EXPECT_FALSE(n.watchdog());
  EXPECT_EQ(n.watchdog_interval().count(), 0);
}

TEST(SdNotify, RelativeOrOverlongAddressesAreRejected) {
  EXPECT_FALSE(SystemdNotifier::from_values("relative.sock", nullptr, nullptr, 1).enabled());
  EXPECT_FALSE(SystemdNotifier::from_values("", nullptr, nullptr, 1).enabled());
  const std::string too_long = "/" + std::string(200, 'x');
  EXPECT_FALSE(SystemdNotifier::from_values(too_long.c_str(), nullptr, nullptr, 1).enabled());
}

TEST(SdNotify, SendsReadyAndWatchdogToAPathSocket) {
  const std::string path = temp_socket_path();
  FakeSystemd systemd(path);
  ASSERT_TRUE(systemd.bound());
  const auto n = SystemdNotifier::from_values(path.c_str(), nullptr, nullptr, 1);
  ASSERT_TRUE(n.enabled());
  EXPECT_TRUE(n.ready());
  EXPECT_TRUE(n.watchdog());
  EXPECT_TRUE(n.notify("STATUS=tracking\nWATCHDOG=1"));
  EXPECT_EQ(systemd.receive(), "READY=1");
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
  EXPECT_EQ(systemd.receive(), "STATUS=tracking\nWATCHDOG=1");
  EXPECT_EQ(systemd.receive(), "");
}

TEST(SdNotify, SendsToAnAbstractSocket) {
  const std::string name = "@stereonav-notify-test-" + std::to_string(::getpid());
  FakeSystemd systemd(name);
  ASSERT_TRUE(systemd.bound());
  const auto n = SystemdNotifier::from_values(name.c_str(), nullptr, nullptr, 1);
  EXPECT_TRUE(n.watchdog());
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
}

TEST(SdNotify, ASendToAVanishedSocketFailsWithoutThrowing) {
  const std::string path = temp_socket_path() + ".gone";
  const auto n = SystemdNotifier::from_values(path.c_str(), nullptr, nullptr, 1);
  EXPECT_TRUE(n.enabled());
  EXPECT_FALSE(n.watchdog());
}

TEST(SdNotify, WatchdogIntervalIsHalfOfWatchdogUsecForThisProcess) {
  EXPECT_EQ(SystemdNotifier::from_values(nullptr, "2000000", nullptr, 42).watchdog_interval(),
            std::chrono::seconds(1));
  EXPECT_EQ(SystemdNotifier::from_values(nullptr, "2000000", "42", 42).watchdog_interval(),
            std::chrono::seconds(1));
  // Meant for another process, zero, or not a number: no watchdog.
  EXPECT_EQ(SystemdNotifier::from_values(nullptr, "2000000", "43", 42).watchdog_interval().count(), 0);
  EXPECT_EQ(SystemdNotifier::from_values(nullptr, "0", nullptr, 42).watchdog_interval().count(), 0);
  EXPECT_EQ(SystemdNotifier::from_values(nullptr, "2s", nullptr, 42).watchdog_interval().count(), 0);
  EXPECT_EQ(SystemdNotifier::from_values(nullptr, "-5", nullptr, 42).watchdog_interval().count(), 0);
}

TEST(SdNotify, FromEnvironmentReadsTheVariablesSystemdSets) {
  const std::string path = temp_socket_path() + ".env";
  FakeSystemd systemd(path);
  ASSERT_TRUE(systemd.bound());
  ASSERT_EQ(::setenv("NOTIFY_SOCKET", path.c_str(), 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_USEC", "2000000", 1), 0);
  ASSERT_EQ(::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1), 0);
  const auto n = SystemdNotifier::from_environment();
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  EXPECT_EQ(n.watchdog_interval(), std::chrono::milliseconds(1000));
  EXPECT_TRUE(n.watchdog());
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
}

TEST(SdNotify, FeedingTheWatchdogDoesNotAllocate) {
  const std::string path = temp_socket_path() + ".alloc";
  FakeSystemd systemd(path);
  ASSERT_TRUE(systemd.bound());
  const auto n = SystemdNotifier::from_values(path.c_str(), "2000000", nullptr, 1);
  alloc_guard::Scope scope;
  int sent = 0;
  for (int i = 0; i < 5; ++i) sent += n.watchdog() ? 1 : 0;
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(sent, 5);
}

TEST(SdNotify, AFullQueueMakesNotifyFailInsteadOfBlocking) {
  // Nobody reads: the socket's queue fills (net.unix.max_dgram_qlen or its buffer), and then
  // notify() returns false at once. Without MSG_DONTWAIT this loop would hang the control loop.
  const std::string path = temp_socket_path() + ".full";
  FakeSystemd systemd(path);
  ASSERT_TRUE(systemd.bound());
  const auto n = SystemdNotifier::from_values(path.c_str(), nullptr, nullptr, 1);
  int refused_at = -1;
  for (int i = 0; i < 100000 && refused_at < 0; ++i) {
    if (!n.watchdog()) refused_at = i;
  }
  EXPECT_GT(refused_at, 0);
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");  // the queued ones are intact
}

TEST(SdNotify, MovedFromNotifierIsDisabled) {
  const std::string path = temp_socket_path() + ".move";
  FakeSystemd systemd(path);
  auto a = SystemdNotifier::from_values(path.c_str(), nullptr, nullptr, 1);
  SystemdNotifier b = std::move(a);
  EXPECT_FALSE(a.enabled());  // NOLINT(bugprone-use-after-move): the moved-from state is the point
  EXPECT_TRUE(b.watchdog());
  EXPECT_EQ(systemd.receive(), "WATCHDOG=1");
}

}  // namespace
}  // namespace stereonav::hal
