// run.metrics_file: the counters as a Prometheus textfile (node_exporter's textfile collector),
// written every counters period by rename (never half a file), allocation-free in the loop.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include "run/metrics_file.h"
#include "run_rig.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app::test {
namespace {

namespace fs = std::filesystem;

// sample name (with labels) -> value; every line a comment or a valid sample.
std::map<std::string, double> read_samples(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, double> out;
  const std::regex sample(R"(([a-zA-Z_:][a-zA-Z0-9_:]*(\{[a-z]+="[A-Z_]+"\})?) (-?[0-9.eE+-]+))");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# HELP ", 0) == 0 || line.rfind("# TYPE ", 0) == 0) continue;
    std::smatch m;
    EXPECT_TRUE(std::regex_match(line, m, sample)) << "not a sample: '" << line << "'";
    if (!m.empty()) out[m[1]] = std::stod(m[3]);
  }
  return out;
}

TEST(RunMetrics, TheCountersAreATextfileRewrittenEveryPeriodWithoutAllocating) {
  const fs::path dir = fs::temp_directory_path() / "stereonav_metrics_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "stereonav.prom").string();
  RunRig r;
  r.config.metrics_file = file;
  r.config.counters_period_s = 1.0;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(r.step());  // past the first period (1 s at 10 Hz)
  ASSERT_TRUE(fs::exists(file));
  std::map<std::string, double> a = read_samples(file);
  EXPECT_EQ(a["stereonav_state{state=\"RUNNING\"}"] + a["stereonav_state{state=\"HOLD\"}"] +
                a["stereonav_state{state=\"WAIT_CONTROLLERS\"}"] + a["stereonav_state{state=\"WAIT_CAMERA\"}"],
            1.0);
  EXPECT_GT(a["stereonav_cycles_total"], 0.0);
  EXPECT_EQ(a["stereonav_metrics_write_failures_total"], 0.0);

  // The next periods: rewritten (cycles grew), nothing allocated, no temporary file left.
  std::uint64_t allocations = 0;
  for (int i = 0; i < 25; ++i) {
    hal::alloc_guard::Scope scope;
    ASSERT_TRUE(r.loop->step());
    allocations += scope.allocations();
  }
  EXPECT_EQ(allocations, 0u);
  const std::map<std::string, double> b = read_samples(file);
  EXPECT_GE(b.at("stereonav_cycles_total"), a["stereonav_cycles_total"] + 10.0);
  EXPECT_EQ(b.at("stereonav_state{state=\"RUNNING\"}"), 1.0);
  EXPECT_GT(b.at("stereonav_frames_perceived_total"), 0.0);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
  fs::remove_all(dir);
}

TEST(RunMetrics, AnUnwritableFileIsCountedAndTheRunGoesOn) {
  MetricsFile m;
  m.init("/nonexistent-dir/stereonav.prom");
  const char* states[] = {"RUNNING"};
  const Metric x[] = {{"stereonav_x_total", "x", "counter", 1.0}};
  EXPECT_FALSE(m.write(states, 1, 0, x, 1));
  EXPECT_EQ(m.failures(), 1u);
}

}  // namespace
}  // namespace stereonav::app::test
