// SocketCanBus against a real vcan bus, run inside the HIL VM (tests/hil/scenarios/socketcan.sh).
// A plain program: one "PASS name" or "FAIL name: why" line per check, exit status 1 on any failure.
// It changes the interface itself with `ip` (down/up, delete/re-create), so it must own the VM's bus.
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "stereonav/hal/clock.h"
#include "stereonav/hal/socketcan/socketcan_bus.h"

namespace {

using stereonav::hal::CanBusState;
using stereonav::hal::CanFrame;
using stereonav::hal::CanStatus;
using stereonav::hal::FakeClock;
using stereonav::hal::SleepWaiter;
using stereonav::hal::SocketCanBus;
using stereonav::hal::SteadyClock;
using stereonav::hal::to_string;

int failures = 0;
const char* g_iface = "vcan0";

void check(bool ok, const char* name, const std::string& why = "") {
  if (ok) {
    std::printf("PASS %s\n", name);
  } else {
    std::printf("FAIL %s: %s\n", name, why.c_str());
    ++failures;
  }
  std::fflush(stdout);
}

std::string st(CanStatus s) { return to_string(s); }

bool run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  if (rc != 0) std::printf("note: '%s' exited %d\n", cmd.c_str(), rc);
  return rc == 0;
}

// 1 ms of real time between two polls of the real bus (the buses themselves run on a FakeClock).
void poll_pause() {
  static const SteadyClock steady;
  static SleepWaiter waiter;
  waiter.wait_until_ns(steady.now_ns() + 1'000'000);
}

// vcan delivers in the sender's softirq; a few short polls cover a scheduler hiccup under TCG.
CanStatus receive_within(SocketCanBus& bus, CanFrame& f, int tries = 200) {
  CanStatus s = CanStatus::kWouldBlock;
  for (int i = 0; i < tries; ++i) {
    s = bus.receive(f);
    if (s != CanStatus::kWouldBlock) return s;
    poll_pause();
  }
  return s;
}

// Writes an error frame as a CAN controller driver would report it (vcan passes it to every
// socket that subscribed to that error class).
bool inject_error_frame(canid_t classes, std::uint8_t crtl = 0) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(g_iface));
  bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  f.data[1] = crtl;
  ok = ok && ::write(fd, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f));
  ::close(fd);
  return ok;
}

CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint8_t first) {
  CanFrame f;
  f.id = id;
  f.len = len;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(first + i);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) g_iface = argv[1];
  FakeClock clock(1'000'000'000);
  const std::int64_t recheck = stereonav::hal::SocketCanOptions{}.recheck_interval_ns;
  SocketCanBus a(clock), b(clock);
  check(a.open(g_iface) && b.open(g_iface), "open_binds_to_vcan", a.error());
  if (!a.is_open() || !b.is_open()) return 1;

  {  // Non-blocking receive on an empty bus returns at once.
    SteadyClock steady;
    CanFrame f;
    const std::int64_t t0 = steady.now_ns();
    CanStatus s = CanStatus::kOk;
    for (int i = 0; i < 1000; ++i) s = b.receive(f);
    const double us_per_call = static_cast<double>(steady.now_ns() - t0) / 1000.0 / 1000.0;
    check(s == CanStatus::kWouldBlock, "receive_on_empty_is_would_block", st(s));
    char why[64];
    std::snprintf(why, sizeof(why), "%.1f us per call", us_per_call);
    check(us_per_call < 1000.0, "receive_on_empty_does_not_wait", why);
    std::printf("note: empty receive %.1f us per call\n", us_per_call);
  }

  {  // Send on one socket, receive on another; our own frames are not looped back to us.
    const CanFrame out = frame(0x02D, 8, 0x10);
    const CanStatus s = a.send(out);
    CanFrame in;
    const CanStatus r = receive_within(b, in);
    check(s == CanStatus::kOk && r == CanStatus::kOk && in == out, "send_then_receive_on_other_socket",
          st(s) + "/" + st(r));
    CanFrame ext = frame(0x1ABCDE01, 3, 0x40);
    ext.extended = true;
    a.send(ext);
    const CanStatus r2 = receive_within(b, in);
    check(r2 == CanStatus::kOk && in == ext, "extended_frame_round_trip", st(r2));
    CanFrame own;
    check(a.receive(own) == CanStatus::kWouldBlock, "own_frames_not_received");
    check(a.counters().sent == 2 && b.counters().received == 2, "counters_sent_received");
  }

  {  // Error frames: bus-off stops sending until restarted; passive/warning tracked; carrier recheck.
    CanFrame f;
    check(inject_error_frame(CAN_ERR_BUSOFF), "inject_bus_off_error_frame");
    receive_within(b, f, 20);
    check(b.state() == CanBusState::kBusOff && b.counters().bus_off_events == 1, "bus_off_error_frame_sets_state");
    const std::uint64_t sent = b.counters().sent;
    const CanStatus s = b.send(frame(0x100, 1, 0));
    check(s == CanStatus::kBusOff && b.counters().sent == sent, "send_in_bus_off_is_refused", st(s));
    inject_error_frame(CAN_ERR_RESTARTED);
    receive_within(b, f, 20);
    check(b.state() == CanBusState::kActive, "restarted_error_frame_returns_to_active");
    inject_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
    receive_within(b, f, 20);
    check(b.state() == CanBusState::kErrorPassive && b.counters().error_passive_events == 1,
          "controller_passive_error_frame");
    inject_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE);
    inject_error_frame(CAN_ERR_TX_TIMEOUT);
    receive_within(b, f, 20);
    check(b.state() == CanBusState::kActive && b.counters().tx_timeouts == 1, "active_and_tx_timeout_error_frames");
    // A bus-off whose restart frame never comes: the link is seen up (carrier) at the next recheck.
    inject_error_frame(CAN_ERR_BUSOFF);
    receive_within(b, f, 20);
    const bool off = b.state() == CanBusState::kBusOff;
    clock.advance_ns(recheck);
    b.receive(f);
    check(off && b.state() == CanBusState::kActive, "bus_off_cleared_by_carrier_recheck");
  }

  {  // Link down: sends are kDown (counted, not fatal); back up: sending works again.
    run(std::string("ip link set ") + g_iface + " down");
    const CanStatus s = a.send(frame(0x101, 2, 0));
    CanFrame f;
    const CanStatus r = b.receive(f);
    check(s == CanStatus::kDown && a.state() == CanBusState::kDown, "send_on_down_link_is_kDown", st(s));
    check(a.counters().tx_errors == 1 && a.counters().dropped == 1, "down_send_counted");
    check(r == CanStatus::kDown && b.state() == CanBusState::kDown, "receive_on_down_link_is_kDown", st(r));
    run(std::string("ip link set ") + g_iface + " up");
    const CanStatus s2 = a.send(frame(0x102, 2, 0));
    check(s2 == CanStatus::kOk && a.state() == CanBusState::kActive, "send_after_link_up_works", st(s2));
    clock.advance_ns(recheck);
    const CanStatus r2 = receive_within(b, f);
    check(r2 == CanStatus::kOk && f.id == 0x102 && b.state() == CanBusState::kActive,
          "receive_after_link_up_works", st(r2));
  }

  {  // Interface removed and re-created: re-opened by name at the next recheck.
    run(std::string("ip link del ") + g_iface);
    const CanStatus s = a.send(frame(0x103, 1, 0));
    check(s == CanStatus::kDown, "send_on_removed_interface_is_kDown", st(s));
    CanFrame gone;
    const CanStatus r = b.receive(gone);
    check(r == CanStatus::kDown, "receive_on_removed_interface_is_kDown", st(r));
    clock.advance_ns(recheck);
    const CanStatus s_still = a.send(frame(0x103, 1, 0));
    check(s_still == CanStatus::kDown && a.reopens() == 0, "reopen_fails_while_interface_is_gone",
          st(s_still) + " " + a.error());
    run(std::string("ip link add dev ") + g_iface + " type vcan && ip link set up " + g_iface);
    clock.advance_ns(recheck);
    CanFrame f;
    b.receive(f);  // b re-opens first: frames sent before a socket is bound are not queued for it
    const CanStatus s2 = a.send(frame(0x104, 1, 0));
    const CanStatus r2 = receive_within(b, f);
    check(s2 == CanStatus::kOk && a.reopens() == 1, "reopened_after_interface_returns", st(s2));
    check(r2 == CanStatus::kOk && f.id == 0x104 && b.reopens() == 1, "receive_after_reopen", st(r2));
  }

  {  // A burst of random frames (standard, extended, RTR) is received without harm.
    const std::uint64_t before = b.counters().received;
    // The generators run beside this loop, which drains the bus while they send.
    const std::string cmd = std::string("cangen ") + g_iface + " -g 0 -n 3000 -I r -L r -D r & cangen " + g_iface +
                            " -g 0 -n 1000 -e -I r -L r -D r & cangen " + g_iface + " -g 0 -n 500 -R -I r & wait";
    const pid_t gen = fork();
    if (gen == 0) {
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    CanFrame f;
    bool sane = true;
    std::uint64_t got = 0;
    int status = 0;
    bool generating = gen > 0;
    for (int idle = 0; generating || idle < 50;) {
      if (generating && waitpid(gen, &status, WNOHANG) == gen) {
        generating = false;
        idle = 0;  // then drain what is left
      }
      const CanStatus s = b.receive(f);
      if (s == CanStatus::kOk) {
        ++got;
        sane = sane && f.len <= 8 && f.id <= (f.extended ? 0x1FFFFFFFU : 0x7FFU);
        idle = 0;
      } else {
        ++idle;
        poll_pause();
      }
    }
    std::printf("note: garbage burst: %llu of 4500 frames received while generated (the rest overflowed "
                "the socket buffer)\n",
                static_cast<unsigned long long>(got));
    check(gen > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0, "cangen_burst_ran");
    check(got > 0 && b.counters().received == before + got, "garbage_burst_received", std::to_string(got));
    check(sane, "garbage_frames_within_classic_limits");
    check(b.state() == CanBusState::kActive, "bus_active_after_burst");
  }

  std::printf("%s socketcan_hil_test (%d failures)\n", failures == 0 ? "PASS" : "FAIL", failures);
  return failures == 0 ? 0 : 1;
}
