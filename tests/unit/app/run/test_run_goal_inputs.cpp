// Goal inputs: the goal socket and the goal file go through one dispatch (dispatch_goal_text) to
// the same sink; text that is no command is refused (and counted by the loop); a goal sent to a
// running loop's socket becomes its goal.
#include <gtest/gtest.h>

#include <cerrno>

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "run/goal_inputs.h"
#include "run_rig.h"

namespace stereonav::app::test {
namespace {

namespace fs = std::filesystem;

struct Recorder final : GoalSink {
  void on_goal(float x, float y, const char* source) override { seen.push_back("goal " + num(x) + " " + num(y) + " " + source); }
  void on_rearm(const char* source) override { seen.push_back(std::string("rearm ") + source); }
  void on_cancel(const char* source) override { seen.push_back(std::string("cancel ") + source); }
  void on_refused(const char*, const char* source) override { seen.push_back(std::string("refused ") + source); }
  static std::string num(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", static_cast<double>(v));
    return b;
  }
  std::vector<std::string> seen;
};

std::string temp_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / (std::string("stereonav-") + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

void send_datagram(const std::string& path, const char* text) {
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  ASSERT_NE(fd, -1) << std::strerror(errno);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  const ssize_t n = ::sendto(fd, text, std::strlen(text), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  ::close(fd);
  ASSERT_EQ(n, static_cast<ssize_t>(std::strlen(text)));
}

void write_file(const std::string& path, const char* text, long mtime_s) {
  std::ofstream(path) << text;
  const struct timespec times[2] = {{mtime_s, 0}, {mtime_s, 0}};
  ASSERT_EQ(::utimensat(AT_FDCWD, path.c_str(), times, 0), 0);
}

TEST(GoalText, ParsesGoalsRearmAndCancelAndRefusesTheRest) {
  float x = 0.f, y = 0.f;
  EXPECT_EQ(parse_goal_text("3.5 -2", &x, &y), GoalCommand::kGoal);
  EXPECT_FLOAT_EQ(x, 3.5f);
  EXPECT_FLOAT_EQ(y, -2.f);
  EXPECT_EQ(parse_goal_text("  1,2\n", &x, &y), GoalCommand::kGoal);
  EXPECT_FLOAT_EQ(y, 2.f);
  EXPECT_EQ(parse_goal_text("rearm\n", &x, &y), GoalCommand::kRearm);
  EXPECT_EQ(parse_goal_text("cancel", &x, &y), GoalCommand::kCancel);
  x = y = 7.f;
  for (const char* bad : {"", "go there", "1", "1 x", "nan 1", "inf 2", "1 nan"}) {
    EXPECT_EQ(parse_goal_text(bad, &x, &y), GoalCommand::kNone) << bad;
  }
  EXPECT_FLOAT_EQ(x, 7.f);  // a refused text leaves the goal alone
}

TEST(GoalInputs, SocketAndFileGoThroughTheOneDispatch) {
  const std::string dir = temp_dir("goal-inputs");
  const std::string sock = dir + "/goal.sock", file = dir + "/goal.txt";
  Recorder rec;
  {
    GoalInputs in;
    in.open(sock, file);
    EXPECT_TRUE(in.any());
    send_datagram(sock, "4 5");
    send_datagram(sock, "rearm");
    send_datagram(sock, "what?");
    write_file(file, "1 1\n\ncancel\n", 1000);  // the last non-empty line counts
    in.poll(0, rec);
    ASSERT_EQ(rec.seen.size(), 4u);
    EXPECT_EQ(rec.seen[0], "goal 4.00 5.00 socket");
    EXPECT_EQ(rec.seen[1], "rearm socket");
    EXPECT_EQ(rec.seen[2], "refused socket");
    EXPECT_EQ(rec.seen[3], "cancel goal file");

    // The file again: not before its check period, and only when it changed.
    write_file(file, "2 3\n", 2000);
    in.poll(GoalInputs::kFileCheckPeriodNs - 1, rec);
    EXPECT_EQ(rec.seen.size(), 4u);
    in.poll(GoalInputs::kFileCheckPeriodNs, rec);
    ASSERT_EQ(rec.seen.size(), 5u);
    EXPECT_EQ(rec.seen[4], "goal 2.00 3.00 goal file");
    in.poll(2 * GoalInputs::kFileCheckPeriodNs, rec);  // unchanged: nothing
    EXPECT_EQ(rec.seen.size(), 5u);
    write_file(file, "nonsense\n", 3000);
    in.poll(3 * GoalInputs::kFileCheckPeriodNs, rec);
    ASSERT_EQ(rec.seen.size(), 6u);
    EXPECT_EQ(rec.seen[5], "refused goal file");
  }
  EXPECT_FALSE(fs::exists(sock)) << "the socket is removed when the inputs close";
  fs::remove_all(dir);
}

TEST(GoalInputs, TheSocketIsWritableByTheServicesGroupWhateverTheUmask) {
  const std::string dir = temp_dir("goal-mode");
  const mode_t old = ::umask(027);  // the unit's UMask=0027
  {
    GoalInputs in;
    in.open(dir + "/goal.sock", "");
    struct stat st {};
    ASSERT_EQ(::stat((dir + "/goal.sock").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0660u);
  }
  ::umask(old);
  fs::remove_all(dir);
}

TEST(GoalInputs, AnUnbindableSocketIsAConfigFileErrorNamingTheKey) {
  GoalInputs in;
  try {
    in.open("/nonexistent-dir/goal.sock", "");
    FAIL() << "bound a socket in a directory that does not exist";
  } catch (const ConfigFileError& e) {
    EXPECT_NE(std::string(e.what()).find("goal.socket"), std::string::npos) << e.what();
  }
}

TEST(GoalInputs, TheLoopTakesAGoalFromItsSocketAndCountsRefusedText) {
  const std::string dir = temp_dir("loop-goal");
  RunRig r;
  r.config.goal_socket = dir + "/goal.sock";
  r.start();
  ASSERT_TRUE(r.step());
  testing::internal::CaptureStdout();
  send_datagram(r.config.goal_socket, "10 1");
  send_datagram(r.config.goal_socket, "to the kitchen");
  ASSERT_TRUE(r.step());
  EXPECT_EQ(r.snap.control.goals_refused, 1u);
  send_datagram(r.config.goal_socket, "cancel");
  ASSERT_TRUE(r.step());
  const std::string log = testing::internal::GetCapturedStdout();
  EXPECT_NE(log.find("goal (10.00, 1.00) from socket"), std::string::npos) << log;
  EXPECT_NE(log.find("goal cancelled (socket)"), std::string::npos) << log;
  // No goal any more: the navigator's hold cause, once the start sequence is through.
  RunLoop& loop = *r.loop;
  EXPECT_TRUE(r.step_until([&](const RunSnapshot&) { return std::strcmp(loop.state_log().back().reason, "no goal") == 0; }, 100));
  EXPECT_EQ(r.snap.state, RunState::kHold);
  EXPECT_EQ(r.snap.cmd.v_mps, 0.0);
  r.loop.reset();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace stereonav::app::test
