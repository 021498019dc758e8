// `stereonav run --out DIR` beside summary.json: the driven trajectory in TUM format (what evo reads),
// one pose per control cycle on the run clock, ending at the summary's final pose.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "cli_harness.h"

namespace stereonav::test {
namespace {

class RunOutputs : public StereonavRun {};

TEST_F(RunOutputs, TheDrivenTrajectoryIsWrittenInTumFormat) {
  write_file(path("short.yaml"), "run:\n  time_limit_s: 3\nmap:\n  save: false\ncamera:\n  mode: disparity\n");
  const RunResult r = stereonav({"run", "--board", "sim", "--config", path("short.yaml"), "--out", path("out")});
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r;
  const Json s = parse_json(read_file(path("out/summary.json")));
  bool listed = false;
  for (const Json& f : at(s, "files").items) listed = listed || f.text == "trajectory.tum";
  EXPECT_TRUE(listed);

  std::istringstream in(read_file(path("out/trajectory.tum")));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("# ", 0), 0u) << "a comment header: " << line;
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<double> v;
    for (double x; f >> x;) v.push_back(x);
    ASSERT_EQ(v.size(), 8u) << line;
    rows.push_back(v);
  }
  EXPECT_EQ(rows.size(), static_cast<std::size_t>(at(s, "counters.cycles").number));
  ASSERT_GE(rows.size(), 20u);
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_NEAR(rows[k][0] - rows[k - 1][0], 0.1, 1e-6) << k;  // 10 Hz
  for (const auto& v : rows) {
    EXPECT_EQ(v[3], 0.0);  // z
    EXPECT_EQ(v[4], 0.0);  // a rotation about z only
    EXPECT_EQ(v[5], 0.0);
    EXPECT_NEAR(v[6] * v[6] + v[7] * v[7], 1.0, 1e-6);
  }
  const Json& fin = at(s, "final_pose");
  // The final pose is read one period after the last cycle (the shutdown's zero setpoint): within
  // what the robot covers in 0.1 s at its limits (0.5 m/s, 1 rad/s).
  EXPECT_NEAR(rows.back()[1], fin.items[0].number, 0.05);
  EXPECT_NEAR(rows.back()[2], fin.items[1].number, 0.05);
  EXPECT_NEAR(2.0 * std::atan2(rows.back()[6], rows.back()[7]), fin.items[2].number, 0.1);
  EXPECT_GT(std::hypot(rows.back()[1] - rows.front()[1], rows.back()[2] - rows.front()[2]), 0.1) << "it drove";
}

// summary.json says where each frame's time went and how old a frame was when its first
// setpoint left: the fused disparity -> voxel pass (no cloud stage) for disparity frames and for
// the stereo front end's match, whose rectify and disparity stages show.
TEST_F(RunOutputs, TheSummaryHasStageTimingsAndFrameToSetpointLatency) {
  for (const char* mode : {"disparity", "pair"}) {
    SCOPED_TRACE(mode);
    const std::string out = path(std::string("timed_") + mode);
    // A small camera: the matcher runs under ASan and qemu too.
    write_file(path("timed.yaml"), std::string("run:\n  time_limit_s: 2\nmap:\n  save: false\ncamera:\n  mode: ") + mode +
                                       "\n  width: 160\n  height: 120\n");
    const RunResult r = stereonav({"run", "--board", "sim", "--config", path("timed.yaml"), "--out", out});
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r;
    const Json s = parse_json(read_file(out + "/summary.json"));
    const double perceived = at(s, "counters.frames_perceived").number;
    ASSERT_GT(perceived, 5.0);
    for (const char* st : {"grab", "voxel", "ransac", "split", "grid", "local", "gate", "send"}) {
      const Json& t = at(s, std::string("timings_ms.") + st);
      EXPECT_GT(at(t, "n").number, 0.0) << st;
      EXPECT_GE(at(t, "p99").number, at(t, "p50").number) << st;
      EXPECT_GE(at(t, "max").number, at(t, "p99").number - 0.01) << st;
    }
    // Every perceived frame went through the voxel stage once; none through a cloud.
    EXPECT_EQ(at(s, "timings_ms.voxel.n").number, perceived);
    EXPECT_EQ(at(s, "timings_ms.cloud.n").number, 0.0);
    EXPECT_GT(at(s, "timings_ms.plan.n").number, 0.0);  // the first plan at least
    const bool pair = std::string(mode) == "pair";
    EXPECT_EQ(at(s, "timings_ms.rectify.n").number > 0.0, pair);
    EXPECT_EQ(at(s, "timings_ms.disparity.n").number > 0.0, pair);
    // One latency per perceived frame a setpoint was computed from (not those before the drive
    // was up); positive and ordered (their size is the machine's: no bound here).
    const Json& lat = at(s, "latency_ms");
    EXPECT_GT(at(lat, "n").number, 0.5 * perceived);
    EXPECT_LE(at(lat, "n").number, perceived);
    EXPECT_GT(at(lat, "p50").number, 0.0);
    EXPECT_GE(at(lat, "p99").number, at(lat, "p50").number);
    EXPECT_GE(at(lat, "max").number, at(lat, "p99").number - 0.1);
  }
}

}  // namespace
}  // namespace stereonav::test
