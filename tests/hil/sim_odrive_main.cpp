// stereonav-sim-odrive: the simulated two-axis ODrive (board/sim SimOdrive) on a real SocketCAN
// interface, for the HIL VM. Steps the simulator every millisecond on CLOCK_MONOTONIC until SIGTERM
// or SIGINT (or --duration-s), then prints its axes and counters.
//   stereonav-sim-odrive --can IFACE [--nodes 0,1] [--firmware 0.5|0.6] [--step-ms 2] [--duration-s S]
//                        [--watchdog-ms 200]
// --watchdog-ms: the axes' watchdog timeout (axis.config.watchdog_timeout, a setting of the
// controller, not of the host); the HIL scenarios with the full app use more than the 200 ms
// default because the app's first cycle after the controllers are ready (first costmap, plan and
// TEB) takes ~100 ms of emulated float math under TCG, see docs/hil.md.
// Stepped every --step-ms (default 2 ms: well under the 10 ms encoder period, and light enough for
// an emulated CPU).
#include <time.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "stereonav/hal/clock.h"
#include "stereonav/hal/socketcan/socketcan_bus.h"
#include "stereonav/sim/sim_odrive.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int usage(const char* why) {
  std::fprintf(stderr,
               "stereonav-sim-odrive: %s\n"
               "usage: stereonav-sim-odrive --can IFACE [--nodes 0,1] [--firmware 0.5|0.6] [--step-ms 2] "
               "[--duration-s S] [--watchdog-ms 200]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const char* iface = nullptr;
  stereonav::sim::SimOdriveConfig cfg;
  double duration_s = 0.0;
  long step_ms = 2;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--can") == 0 && has_value) {
      iface = argv[++i];
    } else if (std::strcmp(argv[i], "--nodes") == 0 && has_value) {
      unsigned a = 0, b = 0;
      if (std::sscanf(argv[++i], "%u,%u", &a, &b) != 2 || a > 63 || b > 63 || a == b)
        return usage("--nodes takes two different node ids 0..63, e.g. 0,1");
      cfg.node_id[0] = static_cast<std::uint8_t>(a);
      cfg.node_id[1] = static_cast<std::uint8_t>(b);
    } else if (std::strcmp(argv[i], "--firmware") == 0 && has_value) {
      const char* fw = argv[++i];
      if (std::strcmp(fw, "0.5") != 0 && std::strcmp(fw, "0.6") != 0) return usage("--firmware is 0.5 or 0.6");
      cfg.firmware_v05 = std::strcmp(fw, "0.5") == 0;
      cfg.watchdog_fed_by_any_frame = cfg.firmware_v05;
    } else if (std::strcmp(argv[i], "--step-ms") == 0 && has_value) {
      step_ms = std::atol(argv[++i]);
      if (step_ms < 1 || step_ms > 10) return usage("--step-ms: 1..10");
    } else if (std::strcmp(argv[i], "--watchdog-ms") == 0 && has_value) {
      const long ms = std::atol(argv[++i]);
      if (ms < 10 || ms > 10000) return usage("--watchdog-ms: 10..10000");
      cfg.watchdog_timeout_s = static_cast<double>(ms) / 1000.0;
    } else if (std::strcmp(argv[i], "--duration-s") == 0 && has_value) {
      duration_s = std::atof(argv[++i]);
    } else {
      return usage("unknown or incomplete option");
    }
  }
  if (iface == nullptr) return usage("--can IFACE is required");

  stereonav::hal::SteadyClock clock;
  stereonav::hal::SocketCanBus bus(clock);
  if (!bus.open(iface)) {
    std::fprintf(stderr, "stereonav-sim-odrive: %s\n", bus.error());
    return 1;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);

  const std::int64_t t0 = clock.now_ns();
  stereonav::sim::SimOdrive sim(bus, cfg, t0);
  std::printf("sim-odrive: nodes %u,%u on %s, step %ld ms\n", cfg.node_id[0], cfg.node_id[1], iface, step_ms);
  std::fflush(stdout);
  stereonav::hal::SleepWaiter waiter(&g_stop);  // a SIGTERM / SIGINT ends the wait, then the loop
  std::int64_t next = t0;
  while (!g_stop) {
    const std::int64_t now = clock.now_ns();
    if (duration_s > 0.0 && now - t0 > static_cast<std::int64_t>(duration_s * 1e9)) break;
    sim.step(now);
    if (now > next + 50000000LL) next = now;  // fell far behind: no catch-up burst
    next += step_ms * 1000000LL;
    waiter.wait_until_ns(next);
  }
  const auto c = bus.counters();
  for (int i = 0; i < 2; ++i) {
    const auto& a = sim.axis(i);
    std::printf("sim-odrive: axis %d state %u error 0x%x setpoints %llu vel %.3f pos %.3f\n", i, a.state,
                a.error, static_cast<unsigned long long>(a.setpoints), a.vel, a.pos);
  }
  std::printf("sim-odrive: sent %llu received %llu dropped %llu ignored %llu\n",
              static_cast<unsigned long long>(c.sent), static_cast<unsigned long long>(c.received),
              static_cast<unsigned long long>(c.dropped), static_cast<unsigned long long>(sim.frames_ignored()));
  return 0;
}
