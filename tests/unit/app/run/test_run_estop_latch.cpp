// RunLoop, issue 15 defect 3: the e-stop latch persists in the state directory (run.state_dir /
// $STATE_DIRECTORY) across restarts, and a start after an unclean exit (the `running` marker left
// behind) begins latched; either way only `rearm` (goal socket / file) after a release drives.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "run_rig.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app::test {
namespace {

namespace fs = std::filesystem;

class RunEstopLatch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("stereonav-latch-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<RunRig> rig() {
    auto r = std::make_unique<RunRig>();
    r->config.state_dir = (dir_ / "state").string();
    r->config.goal_file = (dir_ / "goal").string();
    return r;
  }
  void write_goal_file(const std::string& text) {
    const fs::path tmp = dir_ / "goal.tmp";
    std::ofstream(tmp) << text << "\n";
    fs::rename(tmp, dir_ / "goal");
  }
  bool latch_file() const { return fs::exists(dir_ / "state" / "estop-latched"); }
  bool running_marker() const { return fs::exists(dir_ / "state" / "running"); }

  fs::path dir_;
};

// Holds for `cycles` and never sends a non-zero setpoint.
void expect_held(RunRig& r, int cycles, control::StopReason why) {
  for (int i = 0; i < cycles; ++i) {
    ASSERT_TRUE(r.step());
    EXPECT_EQ(r.snap.cmd.v_mps, 0.0) << "cycle " << i;
    if (r.snap.state == RunState::kHold || r.snap.state == RunState::kRunning) {
      EXPECT_EQ(r.snap.gate_reason, why) << "cycle " << i;
    }
  }
}

TEST_F(RunEstopLatch, ALatchReleasedButNotRearmedSurvivesARestart) {
  {
    auto r = rig();
    r->start();
    ASSERT_TRUE(r->drive_to_running());
    EXPECT_FALSE(latch_file());
    r->estop.set(true);
    ASSERT_TRUE(r->step());
    EXPECT_TRUE(latch_file()) << "written when the latch is set";
    r->estop.set(false);  // released, never re-armed
    ASSERT_TRUE(r->step());
    EXPECT_TRUE(r->snap.estop_latched);
    r->loop->end();
    EXPECT_FALSE(running_marker()) << "a clean end removes the marker";
  }
  auto r = rig();
  testing::internal::CaptureStdout();
  r->start();
  const std::string log = testing::internal::GetCapturedStdout();
  EXPECT_NE(log.find("e-stop latch: STARTING LATCHED: the e-stop was latched"), std::string::npos) << log;
  EXPECT_TRUE(r->loop->snapshot().estop_latched);
  EXPECT_TRUE(running_marker());
  expect_held(*r, 50, control::StopReason::kEstopLatched);
  // The operator re-arms: it drives, and the latch is gone from the disk too.
  write_goal_file("rearm");
  EXPECT_TRUE(r->drive_to_running());
  EXPECT_FALSE(latch_file());
  r->loop->end();
}

TEST_F(RunEstopLatch, AStartAfterAnUncleanExitBeginsLatched) {
  {
    auto r = rig();
    r->start();
    ASSERT_TRUE(r->drive_to_running());
    EXPECT_TRUE(running_marker());
    // No end(): the process died here (SIGKILL, a crash, the systemd watchdog's abort).
  }
  EXPECT_TRUE(running_marker());
  auto r = rig();
  testing::internal::CaptureStdout();
  r->start();
  const std::string log = testing::internal::GetCapturedStdout();
  EXPECT_NE(log.find("e-stop latch: STARTING LATCHED: the previous run did not end cleanly"), std::string::npos) << log;
  expect_held(*r, 50, control::StopReason::kEstopLatched);
  write_goal_file("rearm");
  EXPECT_TRUE(r->drive_to_running());
  r->loop->end();
  EXPECT_FALSE(running_marker());
  EXPECT_FALSE(latch_file());
}

TEST_F(RunEstopLatch, AfterACleanEndTheNextStartIsNotLatched) {
  {
    auto r = rig();
    r->start();
    ASSERT_TRUE(r->drive_to_running());
    r->loop->end();
  }
  auto r = rig();
  testing::internal::CaptureStdout();
  r->start();
  const std::string log = testing::internal::GetCapturedStdout();
  EXPECT_NE(log.find("the previous run ended cleanly, not latched"), std::string::npos) << log;
  EXPECT_TRUE(r->drive_to_running());
}

TEST_F(RunEstopLatch, PersistingTheLatchAllocatesNothing) {
  auto r = rig();
  r->start();
  ASSERT_TRUE(r->drive_to_running());
  hal::alloc_guard::Scope scope;
  r->estop.set(true);
  ASSERT_TRUE(r->step());
  r->estop.set(false);
  ASSERT_TRUE(r->step());
  const std::uint64_t allocations = scope.allocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(latch_file());
}

}  // namespace
}  // namespace stereonav::app::test
