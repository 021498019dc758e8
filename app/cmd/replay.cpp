// `stereonav replay FILE.mcap`: the unmodified run job on a recorded run's inputs (its camera
// frames, the CAN frames its drive received, the e-stop line, the operator's goals, the sim's pose)
// on the recorded clock, checking that it sends the same frames on the bus; with --record, its own
// recording's /cmd_vel is compared with the original's message by message. docs/recording.md.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "run/compose_replay.h"
#include "run/loop.h"
#include "stereonav/io/mcap_reader.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav replay FILE.mcap [--out DIR] [--record FILE2.mcap] [--json]\n"
    "  FILE.mcap        a recording of `stereonav run --record` (every frame's images: no --record-images)\n"
    "  --out DIR        the replayed run's summary.json, map and picture\n"
    "  --record FILE2   record the replay (same topics); its /cmd_vel is compared with FILE's\n"
    "  --json           one JSON object on stdout (the run's log goes to stderr)\n"
    "The run job runs unmodified on the recorded inputs and clock; every CAN frame it sends is compared\n"
    "with the recorded one (docs/recording.md).\n"
    "Exit status: 0 the replay reproduced the recording (every frame sent identical; with --record, every\n"
    "/cmd_vel identical); 3 it did not (what differed first is printed); 1 the file cannot be replayed;\n"
    "2 usage error.\n";

struct CmdVelCompare {
  std::uint64_t recorded = 0, replayed = 0, identical = 0;
  std::string first_difference;
};

CmdVelCompare compare_cmd_vel(const std::string& original, const std::string& replayed) {
  io::McapReader a, b;
  a.read_file(original);
  b.read_file(replayed);
  const auto ma = a.messages_on("/cmd_vel"), mb = b.messages_on("/cmd_vel");
  CmdVelCompare c;
  c.recorded = ma.size();
  c.replayed = mb.size();
  for (std::size_t i = 0; i < ma.size() && i < mb.size(); ++i) {
    const bool same = ma[i].log_time_ns == mb[i].log_time_ns && ma[i].size == mb[i].size &&
                      std::memcmp(ma[i].data, mb[i].data, ma[i].size) == 0;
    if (same) {
      ++c.identical;
    } else if (c.first_difference.empty()) {
      c.first_difference = "message " + std::to_string(i + 1) + ": recorded " +
                           std::string(reinterpret_cast<const char*>(ma[i].data), ma[i].size) + ", replayed " +
                           std::string(reinterpret_cast<const char*>(mb[i].data), mb[i].size);
    }
  }
  if (c.first_difference.empty() && c.recorded != c.replayed) {
    c.first_difference = std::to_string(c.recorded) + " recorded, " + std::to_string(c.replayed) + " replayed";
  }
  return c;
}

}  // namespace

int cmd_replay(int argc, char** argv) {
  int first = 2;
  std::string file;
  if (argc > 2 && argv[2][0] != '-') {
    file = argv[2];
    first = 3;
  }
  const std::vector<OptionSpec> specs = {{"help", false}, {"out", true}, {"record", true}, {"json", false}};
  CliArgs args(argc, argv, first, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (file.empty()) throw UsageError("replay wants the recording: stereonav replay FILE.mcap");
  const bool json = args.has("json");
  const std::string out_dir = args.str_or("out", "");
  const std::string record = args.str_or("record", "");
  if (!record.empty() && std::filesystem::exists(record) && std::filesystem::exists(file) &&
      std::filesystem::equivalent(record, file)) {
    throw UsageError("--record must not be the recording being replayed");
  }
  // --json: the loop's log lines go to stderr, stdout carries the one object.
  int saved_stdout = -1;
  if (json) {
    std::fflush(stdout);
    saved_stdout = dup(STDOUT_FILENO);
    dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  auto restore = [&] {
    if (saved_stdout < 0) return;
    std::fflush(stdout);
    dup2(saved_stdout, STDOUT_FILENO);
    close(saved_stdout);
    saved_stdout = -1;
  };
  ReplaySetup setup;
  RunPorts ports;
  RunResult r;
  ReplayReport rep;
  CmdVelCompare cv;
  try {
    const auto board = compose_replay(file, &setup, &ports);
    setup.config.record_path = record;
    {
      RunLoop loop(setup.board, setup.config, ports, out_dir);
      r = loop.run();
    }
    rep = replay_report(*board);
    if (!record.empty()) cv = compare_cmd_vel(file, record);
  } catch (const ConfigFileError& e) {
    restore();
    std::fprintf(stderr, "stereonav replay: %s\n", e.what());
    return 1;
  } catch (const io::McapReadError& e) {
    restore();
    std::fprintf(stderr, "stereonav replay: %s\n", e.what());
    return 1;
  }
  restore();
  const bool bus_same = rep.diverged.empty() && rep.can_tx_mismatched == 0 && rep.can_tx_extra == 0 &&
                        rep.can_tx_compared == rep.can_tx_recorded && rep.cycles_replayed == rep.cycles_recorded;
  const bool cmd_same = record.empty() || (cv.first_difference.empty() && cv.identical == cv.recorded);
  const bool identical = bus_same && cmd_same;
  if (json) {
    JsonWriter w;
    w.begin_object();
    w.value("file", file);
    w.value("board", setup.board.name);
    w.value("scenario", setup.scenario_name);
    w.value("identical", identical);
    w.value("cycles_recorded", rep.cycles_recorded);
    w.value("cycles_replayed", rep.cycles_replayed);
    w.value("frames_recorded", rep.frames_recorded);
    w.begin_object("can");
    w.value("rx_recorded", rep.can_rx_recorded);
    w.value("rx_delivered", rep.can_rx_delivered);
    w.value("tx_recorded", rep.can_tx_recorded);
    w.value("tx_compared", rep.can_tx_compared);
    w.value("tx_mismatched", rep.can_tx_mismatched);
    w.value("tx_extra", rep.can_tx_extra);
    w.end_object();
    if (!record.empty()) {
      w.begin_object("cmd_vel");
      w.value("recorded", cv.recorded);
      w.value("replayed", cv.replayed);
      w.value("identical", cv.identical);
      w.end_object();
    }
    w.value("diverged", rep.diverged);
    w.value("first_mismatch", !rep.first_mismatch.empty() ? rep.first_mismatch : cv.first_difference);
    w.value("run_end", r.reason);
    w.end_object();
    std::printf("%s\n", w.str().c_str());
  } else {
    std::printf("\nstereonav replay: %s: %llu of %llu cycles, %llu of %llu sent CAN frames identical%s\n",
                identical ? "reproduced the recording" : "DIFFERS from the recording",
                static_cast<unsigned long long>(rep.cycles_replayed), static_cast<unsigned long long>(rep.cycles_recorded),
                static_cast<unsigned long long>(rep.can_tx_compared - rep.can_tx_mismatched),
                static_cast<unsigned long long>(rep.can_tx_recorded), record.empty() ? "" : ",");
    if (!record.empty()) {
      std::printf("  /cmd_vel: %llu of %llu identical (%llu replayed)\n", static_cast<unsigned long long>(cv.identical),
                  static_cast<unsigned long long>(cv.recorded), static_cast<unsigned long long>(cv.replayed));
    }
    if (!rep.diverged.empty()) std::printf("  diverged: %s\n", rep.diverged.c_str());
    if (!rep.first_mismatch.empty()) std::printf("  first difference on the bus: %s\n", rep.first_mismatch.c_str());
    if (!cv.first_difference.empty()) std::printf("  first /cmd_vel difference: %s\n", cv.first_difference.c_str());
  }
  return identical ? 0 : 3;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("replay", "run the run job again on a recording's inputs (run --record) and check it sends the same",
                  stereonav::app::cmd_replay)
