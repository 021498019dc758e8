// `stereonav --version` (the build's version and git describe, also in summary.json and the start
// log) and `stereonav CMD -h`, the short form of every command's --help.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_harness.h"

namespace stereonav::test {
namespace {

class VersionAndHelp : public StereonavRun {};

TEST_F(VersionAndHelp, VersionNamesTheReleaseAndTheSource) {
  const RunResult r = stereonav({"--version"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(std::regex_match(r.out, std::regex("stereonav [0-9]+\\.[0-9]+\\.[0-9]+ \\(git [^ )]+\\)\n"))) << r.out;
}

TEST_F(VersionAndHelp, EveryCommandAnswersDashHWithItsHelp) {
  const RunResult list = stereonav({"--help"});
  ASSERT_EQ(list.exit_code, 0) << list;
  std::istringstream lines(list.out);
  std::vector<std::string> commands;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ') commands.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  ASSERT_GE(commands.size(), 10u) << list.out;
  for (const std::string& c : commands) {
    const RunResult h = stereonav({c, "-h"});
    const RunResult help = stereonav({c, "--help"});
    EXPECT_EQ(h.exit_code, 0) << c << ": " << h;
    EXPECT_EQ(h.out, help.out) << c;
    EXPECT_CONTAINS(h.out, "usage: stereonav " + c);
  }
}

TEST_F(VersionAndHelp, TheRunSummaryAndStartLogNameTheBuild) {
  write_file(path("short.yaml"), "run:\n  time_limit_s: 1\nmap:\n  save: false\n");
  const RunResult v = stereonav({"--version"});
  const RunResult r = stereonav({"run", "--board", "sim", "--config", path("short.yaml"), "--out", path("out")});
  const Json s = parse_json(read_file(path("out/summary.json")));
  const std::string version = at(s, "stereonav.version").text, git = at(s, "stereonav.git").text;
  EXPECT_EQ(v.out, "stereonav " + version + " (git " + git + ")\n");
  EXPECT_CONTAINS(r.out, "init done: stereonav " + version + " (" + git + "), board sim");
}

}  // namespace
}  // namespace stereonav::test
