// What the cross-built tests need to know about running under qemu-user (tests/CMakeLists.txt
// defines STEREONAV_TEST_UNDER_EMULATION in the cross build).
#pragma once

#include <string>

namespace stereonav::test {

#ifdef STEREONAV_TEST_UNDER_EMULATION
inline constexpr bool kUnderEmulation = true;
#else
inline constexpr bool kUnderEmulation = false;
#endif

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
