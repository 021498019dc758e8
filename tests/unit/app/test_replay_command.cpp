// `stereonav replay FILE.mcap` through the command line: a sim run recorded with `run --record`
// and replayed sends the same CAN frames and the same /cmd_vel messages, bit for bit, in scenarios
// with operator events (e-stop and re-arm), camera dropouts and a scripted goal; a recording whose
// inputs were changed is reported as different (exit 3, with what differed first), and recordings
// that cannot be replayed (decimated images, missing cycles, no MCAP) are clear errors (exit 1).
#include <cstdio>
#include <functional>
#include <string>

#include "cli_harness.h"
#include "stereonav/io/mcap_reader.h"
#include "stereonav/io/mcap_writer.h"

namespace stereonav::test {
namespace {

class ReplayCommand : public StereonavRun {
 protected:
  // A sim run with ideal depth (fast) at 160x120, recorded to NAME.mcap.
  std::string record(const std::string& name, const std::string& scenario, const std::vector<std::string>& extra = {},
                     const std::string& more_config = "") {
    const std::string cfg = path("disparity.yaml");
    // A small camera: these tests run under ASan too, where each frame's work is ~20x slower.
    write_file(cfg, "camera:\n  mode: disparity\n  width: 160\n  height: 120\n" + more_config);
    const std::string file = path(name + ".mcap");
    std::vector<std::string> args = {"run", "--board", "sim", "--config", cfg, "--scenario", scenario, "--record", file,
                                     "--out", path(name + "_out")};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = stereonav(args);
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r;
    // The exit counters give the loop's allocations, not what closing the recording allocates.
    const std::size_t exit_line = r.out.find("counters (exit)");
    EXPECT_NE(exit_line, std::string::npos) << r;
    if (exit_line != std::string::npos) {
      EXPECT_CONTAINS(r.out.substr(exit_line, 200), " allocations=0 ");
    }
    return file;
  }
  // A copy of `in` with each message passed through `edit` (topic, JSON text -> new text; "" drops it).
  std::string rewrite(const std::string& in, const std::string& name,
                      const std::function<std::string(const std::string&, const std::string&)>& edit) {
    io::McapReader r;
    r.read_file(in);
    io::McapWriter w;
    const std::string out = path(name + ".mcap");
    EXPECT_TRUE(w.open(out, r.profile()));
    for (const auto& c : r.channels()) {
      const std::uint16_t s = w.add_schema(c.schema_name, "jsonschema", "{}");
      EXPECT_EQ(w.add_channel(s, c.topic, c.message_encoding), c.id);
    }
    for (const auto& [k, kv] : r.all_metadata()) EXPECT_TRUE(w.add_metadata(k, {kv.begin(), kv.end()}));
    for (const auto& m : r.messages()) {
      const std::string text = edit(r.channel(m.channel)->topic, std::string(reinterpret_cast<const char*>(m.data), m.size));
      if (!text.empty()) {
        EXPECT_TRUE(w.write(m.channel, m.log_time_ns, m.publish_time_ns, text.data(), text.size()));
      }
    }
    EXPECT_TRUE(w.close());
    return out;
  }
};

class ReplayScenario : public ReplayCommand, public ::testing::WithParamInterface<const char*> {};

TEST_P(ReplayScenario, SendsTheRecordedFramesAndCmdVelBitForBit) {
  const std::string a = record("run", GetParam());
  const Json j = stereonav_json({"replay", a, "--record", path("replay.mcap"), "--out", path("replay_out"), "--json"});
  EXPECT_TRUE(boolean(j, "identical")) << at(j, "first_mismatch").text << at(j, "diverged").text;
  EXPECT_EQ(u64(j, "cycles_replayed"), u64(j, "cycles_recorded"));
  EXPECT_GT(u64(j, "cycles_recorded"), 100u);
  EXPECT_EQ(u64(j, "can.tx_compared"), u64(j, "can.tx_recorded"));
  EXPECT_EQ(u64(j, "can.tx_mismatched"), 0u);
  EXPECT_EQ(u64(j, "can.tx_extra"), 0u);
  EXPECT_EQ(u64(j, "can.rx_delivered"), u64(j, "can.rx_recorded"));
  EXPECT_GT(u64(j, "cmd_vel.recorded"), 100u);
  EXPECT_EQ(u64(j, "cmd_vel.identical"), u64(j, "cmd_vel.recorded"));
  EXPECT_EQ(u64(j, "cmd_vel.replayed"), u64(j, "cmd_vel.recorded"));
  // The replayed run's own summary: the same setpoints, nothing allocated in its loop.
  const Json run = parse_json(read_file(path("run_out/summary.json")));
  const Json rep = parse_json(read_file(path("replay_out/summary.json")));
  EXPECT_EQ(u64(rep, "counters.setpoints"), u64(run, "counters.setpoints"));
  EXPECT_EQ(u64(rep, "heap_allocations_after_init"), 0u);
  EXPECT_EQ(u64(run, "heap_allocations_after_init"), 0u);
  EXPECT_EQ(at(rep, "reached").boolean, at(run, "reached").boolean);
}

// default: a plain run; estop: an e-stop press, its release and a re-arm; camera_dropout: cycles
// without frames; moving_obstacle: a world that changes under the planner.
INSTANTIATE_TEST_SUITE_P(Scenarios, ReplayScenario, ::testing::Values("default", "estop", "camera_dropout", "moving_obstacle"));

// With the perception worker each frame is integrated when the worker finished it (cycles after
// its grab, as fast as the thread was); the recording says in which cycle, and the replay hands
// the frames over and integrates them in those cycles on its own thread: bit for bit again.
TEST_F(ReplayCommand, ARunWithThePerceptionWorkerReplaysBitForBit) {
  const std::string a = record("worker", "default", {}, "perception:\n  thread: worker\n");
  const Json j = stereonav_json({"replay", a, "--record", path("worker_replay.mcap"), "--out", path("worker_replay_out"), "--json"});
  EXPECT_TRUE(boolean(j, "identical")) << at(j, "first_mismatch").text << at(j, "diverged").text;
  EXPECT_EQ(u64(j, "can.tx_mismatched"), 0u);
  EXPECT_EQ(u64(j, "can.tx_compared"), u64(j, "can.tx_recorded"));
  EXPECT_EQ(u64(j, "cmd_vel.identical"), u64(j, "cmd_vel.recorded"));
  const Json run = parse_json(read_file(path("worker_out/summary.json")));
  const Json rep = parse_json(read_file(path("worker_replay_out/summary.json")));
  EXPECT_EQ(at(run, "perception_thread").text, "worker");
  EXPECT_EQ(u64(rep, "counters.frames_perceived"), u64(run, "counters.frames_perceived"));
  EXPECT_EQ(u64(rep, "counters.frames_skipped"), u64(run, "counters.frames_skipped"));
  EXPECT_GT(u64(run, "counters.frames_perceived"), 20u);
}

TEST_F(ReplayCommand, ARecordingWithAChangedPoseIsReportedAsDifferent) {
  const std::string a = record("run", "default");
  // Cycle 120's pose moved 0.3 m: the planner and the band see another robot position.
  const std::string b = rewrite(a, "moved", [](const std::string& topic, const std::string& text) {
    if (topic != "/replay/cycle" || text.find("\"cycle\":120,") == std::string::npos) return text;
    const std::size_t x = text.find("\"pose\":{\"x\":");
    if (x == std::string::npos) return text;
    const std::size_t v = x + 12, end = text.find(',', v);
    char moved[40];
    std::snprintf(moved, sizeof moved, "%.9g", std::stod(text.substr(v, end - v)) + 0.3);
    return text.substr(0, v) + moved + text.substr(end);
  });
  const RunResult r = stereonav({"replay", b, "--record", path("replay.mcap"), "--json"});
  EXPECT_EQ(r.exit_code, 3) << r;
  const Json j = parse_json(r.out);
  EXPECT_FALSE(boolean(j, "identical"));
  EXPECT_GT(u64(j, "can.tx_mismatched"), 0u);
  EXPECT_LT(u64(j, "cmd_vel.identical"), u64(j, "cmd_vel.recorded"));
  EXPECT_CONTAINS(at(j, "first_mismatch").text, "sent frame");
  // The same file without the change replays identically: the difference is the pose alone.
  const std::string c = rewrite(a, "copy", [](const std::string&, const std::string& text) { return text; });
  EXPECT_TRUE(boolean(stereonav_json({"replay", c, "--json"}), "identical"));
}

TEST_F(ReplayCommand, ARecordingWithDecimatedImagesIsRefused) {
  const std::string a = record("run", "default", {"--record-images", "2"});
  const RunResult r = stereonav({"replay", a});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "needs every frame");
}

TEST_F(ReplayCommand, ARecordingThatLostCyclesIsRefused) {
  const std::string a = record("run", "default");
  const std::string b = rewrite(a, "lost", [](const std::string& topic, const std::string& text) {
    return topic == "/replay/cycle" && text.find("\"cycle\":50,") != std::string::npos ? std::string() : text;
  });
  const RunResult r = stereonav({"replay", b});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "cycle 50 is missing");
}

// More operator inputs in one cycle than the recording keeps: said in the file, refused by replay.
TEST_F(ReplayCommand, ACycleThatLostOperatorInputsIsRefused) {
  const std::string a = record("run", "default");
  const std::string b = rewrite(a, "lost_inputs", [](const std::string& topic, const std::string& text) {
    if (topic != "/replay/cycle" || text.find("\"cycle\":30,") == std::string::npos) return text;
    const std::size_t at = text.find(",\"events\":");
    return text.substr(0, at) + ",\"events_lost\":true" + text.substr(at);
  });
  const RunResult r = stereonav({"replay", b});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "cycle 30 took more operator inputs");
}

TEST_F(ReplayCommand, BadInputIsAClearError) {
  write_file(path("not.mcap"), "hello");
  RunResult r = stereonav({"replay", path("not.mcap")});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "not an MCAP file");
  expect_no_json(r);
  r = stereonav({"replay", path("absent.mcap")});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "cannot read");
  r = stereonav({"replay"});
  EXPECT_EQ(r.exit_code, 2) << r;
  // A recording cut short (the robot lost power): no data end, no summary.
  const std::string a = record("run", "default");
  const std::string bytes = read_file(a);
  write_file(path("cut.mcap"), bytes.substr(0, bytes.size() / 2));
  r = stereonav({"replay", path("cut.mcap")});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "mcap:");
}

}  // namespace
}  // namespace stereonav::test
