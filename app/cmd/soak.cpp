// `stereonav soak [--frames N] [--seed S] [--json] [--log FILE]`: the run job on the sim board
// under a seeded random mix of faults, the safety invariants checked every cycle (run/soak.h,
// docs/app.md "Soak"). Exit 0 when nothing was violated, 3 otherwise.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "run/soak.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav soak [--frames N] [--seed S] [--fault-rate HZ] [--json] [--log FILE] [--out DIR]\n"
    "  --frames N       camera frames to run (10 per simulated second; default 20000)\n"
    "  --seed S         the faults' and the obstacles' seed (default 1): the same seed, the same run\n"
    "  --fault-rate HZ  new fault episodes per simulated second (default 0.3)\n"
    "  --json           one JSON object on stdout\n"
    "  --log FILE       the run's own log lines (state changes, faults it saw) into FILE; default: dropped\n"
    "  --out DIR        each run's summary.json and run.png (a FAULT ends a run; the next starts) in DIR/runN\n"
    "The sim board with ideal depth, under camera dropouts and incomplete frames, perception failures,\n"
    "CAN error frames and bus-off, lost and late heartbeats, garbage frames, e-stop presses and\n"
    "releases, new goals, obstacles appearing ahead and clock steps; every cycle: no non-zero setpoint\n"
    "on a stale frame, e-stop zero in the same cycle and latched until the re-arm, heartbeat loss a\n"
    "stop on the bus, setpoints within the wheel limits, no collision; no allocation after init.\n"
    "Exit status: 0 no violation; 3 a violation (or allocations, or the run ended early); 2 usage.\n";

int cmd_soak(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {{"help", false}, {"frames", true}, {"seed", true},
                                         {"fault-rate", true}, {"json", false}, {"log", true}, {"out", true}};
  CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  SoakOptions o;
  o.frames = static_cast<std::uint64_t>(args.integer_or("frames", 20000, 100, 100000000));
  o.seed = static_cast<std::uint64_t>(args.integer_or("seed", 1, 0, INT64_MAX));
  o.fault_rate_hz = args.number_or("fault-rate", 0.3, 0.0, 10.0);
  o.out_dir = args.str_or("out", "");
  const bool json = args.has("json");
  // The loop's log lines: into --log, else nowhere; stdout is the soak's.
  std::fflush(stdout);
  const int saved = dup(STDOUT_FILENO);
  const std::string log = args.str_or("log", "/dev/null");
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw UsageError("--log: cannot write " + log);
  dup2(fd, STDOUT_FILENO);
  close(fd);
  SoakReport r;
  try {
    r = run_soak(o);
  } catch (...) {
    std::fflush(stdout);
    dup2(saved, STDOUT_FILENO);
    close(saved);
    throw;
  }
  std::fflush(stdout);
  dup2(saved, STDOUT_FILENO);
  close(saved);

  if (json) {
    JsonWriter w;
    w.begin_object();
    w.value("frames", r.frames);
    w.value("cycles", r.cycles);
    w.value("seed", r.seed);
    w.value("sim_time_s", r.sim_time_s);
    w.value("wall_s", r.wall_s);
    w.begin_object("faults");
    for (int k = 0; k < static_cast<int>(SoakFault::kCount); ++k) w.value(to_string(static_cast<SoakFault>(k)), r.faults[k]);
    w.end_object();
    w.begin_object("violations");
    w.value("count", r.violations);
    w.begin_object("by_kind");
    for (int k = 0; k < static_cast<int>(SoakInvariant::kCount); ++k) w.value(to_string(static_cast<SoakInvariant>(k)), r.violations_by_kind[k]);
    w.end_object();
    w.begin_array("first");
    for (const std::string& v : r.first_violations) w.value(nullptr, v);
    w.end_array();
    w.end_object();
    w.value("allocations_after_init", r.allocations_after_init);
    w.value("rss_growth_kb", r.rss_growth_kb);
    w.value("collisions", r.collisions);
    w.value("goals_reached", r.goals_reached);
    w.value("setpoints_checked", r.setpoints_checked);
    w.value("moving_cycles", r.moving_cycles);
    w.value("restarts", r.restarts);
    w.begin_array("restart_reasons");
    for (const std::string& v : r.restart_reasons) w.value(nullptr, v);
    w.end_array();
    w.value("ended", r.ended);
    w.end_object();
    std::printf("%s\n", w.str().c_str());
  } else {
    std::uint64_t total = 0;
    for (std::uint64_t n : r.faults) total += n;
    std::printf("soak: %llu frames, %.0f s simulated in %.1f s, seed %llu: %llu faults injected\n",
                static_cast<unsigned long long>(r.frames), r.sim_time_s, r.wall_s, static_cast<unsigned long long>(r.seed),
                static_cast<unsigned long long>(total));
    for (int k = 0; k < static_cast<int>(SoakFault::kCount); ++k) {
      std::printf("  %-20s %llu\n", to_string(static_cast<SoakFault>(k)), static_cast<unsigned long long>(r.faults[k]));
    }
    std::printf("  moving in %llu of %llu cycles, %llu goals reached, %llu setpoints checked\n",
                static_cast<unsigned long long>(r.moving_cycles), static_cast<unsigned long long>(r.cycles),
                static_cast<unsigned long long>(r.goals_reached), static_cast<unsigned long long>(r.setpoints_checked));
    std::printf("  violations %llu, allocations after init %llu, RSS growth %lld kB, collisions %llu%s%s\n",
                static_cast<unsigned long long>(r.violations), static_cast<unsigned long long>(r.allocations_after_init),
                static_cast<long long>(r.rss_growth_kb), static_cast<unsigned long long>(r.collisions),
                r.ended.empty() ? "" : "; ", r.ended.c_str());
    std::printf("  restarts %llu (runs that ended safely in FAULT and were started again)\n",
                static_cast<unsigned long long>(r.restarts));
    for (const std::string& v : r.restart_reasons) std::printf("  restart: %s\n", v.c_str());
    for (const std::string& v : r.first_violations) std::printf("  violation: %s\n", v.c_str());
  }
  return r.ok() ? 0 : 3;
}

}  // namespace
}  // namespace stereonav::app

STEREONAV_COMMAND("soak", "a long simulated run under random faults, the safety invariants checked every cycle",
                  stereonav::app::cmd_soak)
