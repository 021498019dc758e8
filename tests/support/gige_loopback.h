// The tests' loopback GigE camera (Aravis's fake GigE Vision camera on 127.0.0.1): the lock that
// keeps one fake camera listening at a time (ctest runs test cases in parallel processes), and the
// URI parameters the cross build needs under emulation.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "emulation.h"

namespace stereonav::test {

// Held for the life of a test that starts a fake camera on 127.0.0.1.
class LoopbackLock {
 public:
  LoopbackLock() {
    const std::string path = (std::filesystem::temp_directory_path() / "stereonav_gige_loopback.lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ >= 0) flock(fd_, LOCK_EX);
  }
  ~LoopbackLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  LoopbackLock(const LoopbackLock&) = delete;
  LoopbackLock& operator=(const LoopbackLock&) = delete;

 private:
  int fd_ = -1;
};

// A gige: URI for the loopback fake camera. Under emulation: socket=udp, because qemu-user does not
// emulate Aravis's packet socket (its mmap'd receive ring: every frame times out); and, unless the
// test sets its own, a 2 s frame timeout, because the emulated fake camera takes longer than
// Aravis's 100 ms to send a megabyte frame, which would then count as incomplete.
inline std::string gige_test_uri(const std::string& uri) {
  if (!kUnderEmulation) return uri;
  std::string u = uri + (uri.find('?') == std::string::npos ? "?socket=udp" : "&socket=udp");
  // The emulated receiver drains slower than loopback delivers a frame: room for a whole frame
  // (the kernel caps it at net.core.rmem_max, 4 MiB on these machines).
  u += "&socket_buffer=4194304";
  if (uri.find("timeout_ms=") == std::string::npos) u += "&timeout_ms=2000";
  return u;
}

}  // namespace stereonav::test
