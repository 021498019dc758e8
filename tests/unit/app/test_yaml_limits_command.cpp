// Every command that reads our YAML (--config, --board, --scenario, a map's YAML) refuses a file
// nested beyond the parser's limit with a clear error, as a child process: before the limit, one
// line of "- - - ..." 30000 deep crashed the process (SIGSEGV, exit 139 here), a restart loop
// under systemd.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_harness.h"

namespace {

using namespace stereonav::test;

class YamlLimitsCommand : public StereonavRun {
 protected:
  void SetUp() override {
    StereonavRun::SetUp();
    if (HasFatalFailure()) return;
    std::string deep;
    for (int i = 0; i < 30000; ++i) deep += "- ";
    deep_ = path("deep.yaml");
    write_file(deep_, deep + "x\n");
  }
  void expect_refused(const std::vector<std::string>& args) {
    const RunResult r = stereonav(args);
    EXPECT_EQ(r.exit_code, args[0] == "run" ? 78 : 1) << r;  // run: EX_CONFIG
    EXPECT_CONTAINS(r.err, deep_ + ":1: nesting deeper than 64 levels of sequences and mappings");
    expect_no_json(r);
  }
  std::string deep_;
};

TEST_F(YamlLimitsCommand, DeepMapYamlIsRefused) {
  expect_refused({"plan", "--map", deep_, "--start", "0,0", "--goal", "1,1", "--json"});
}

TEST_F(YamlLimitsCommand, DeepConfigIsRefusedAndNothingIsDriven) {
  expect_refused({"run", "--board", "sim", "--config", deep_, "--out", path("out")});
}

TEST_F(YamlLimitsCommand, DeepScenarioIsRefused) {
  expect_refused({"run", "--board", "sim", "--scenario", deep_, "--out", path("out")});
}

TEST_F(YamlLimitsCommand, DeepBoardIsRefused) {
  expect_refused({"run", "--board", deep_, "--out", path("out")});
}

}  // namespace
