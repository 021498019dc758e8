// RunLoop's start: while the controllers come up (WAIT_CONTROLLERS), every cycle sends them a zero
// setpoint. The controller-side watchdog the driver arms (issue 15 defect 2) is fed only by
// setpoints; without them a slow start (a loaded host, a long first planning cycle) let it expire
// before the first real setpoint and the run went to FAULT ("odrive watchdog expired").
#include <gtest/gtest.h>

#include "run/exit_status.h"
#include "stereonav/hal/alloc_guard.h"
#include "run_rig.h"

namespace stereonav::app::test {
namespace {

TEST(RunStart, EveryCycleWhileTheControllersStartSendsThemAZero) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.step_until([](const RunSnapshot& s) { return s.state == RunState::kWaitControllers; }, 20));
  int cycles_waiting = 0;
  while (r.snap.state == RunState::kWaitControllers && cycles_waiting < 100) {
    const std::size_t before = r.drive->calls.size();
    ASSERT_TRUE(r.step());
    ++cycles_waiting;
    // This cycle's calls: at least one command, and every command an exact zero.
    int commands = 0;
    for (std::size_t i = before; i < r.drive->calls.size(); ++i) {
      const RecordingDrive::Call& c = r.drive->calls[i];
      if (c.what != 'c') continue;
      ++commands;
      EXPECT_EQ(c.v0, 0.0);
      EXPECT_EQ(c.v1, 0.0);
    }
    EXPECT_GE(commands, 1) << "cycle " << cycles_waiting << " of WAIT_CONTROLLERS sent no setpoint";
  }
  EXPECT_GE(cycles_waiting, 1);
  EXPECT_NE(r.snap.state, RunState::kFault);
}

TEST(RunStart, NothingIsCommandedBeforeTheControllersAreStarted) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.step_until([](const RunSnapshot& s) { return s.state == RunState::kWaitControllers; }, 20));
  // The first drive call of the run is start(): no setpoint reaches controllers we did not start.
  ASSERT_FALSE(r.drive->calls.empty());
  EXPECT_EQ(r.drive->calls.front().what, 'S');
}

}  // namespace
}  // namespace stereonav::app::test

namespace stereonav::app::test {
namespace {

// A camera not there yet at start (USB still enumerating, a GigE link coming up) is waited for:
// open and start are retried every second for control.wait_camera_s, not a failure at the first try.
TEST(RunStart, ACameraThatOpensOnlyAtTheThirdTryIsWaitedFor) {
  RunRig r;
  r.camera_fail_opens = 2;
  r.start();
  EXPECT_EQ(r.camera->opens, 3);
  EXPECT_TRUE(r.drive_to_running());
}

TEST(RunStart, ACameraThatNeverOpensIsADeviceErrorAfterTheWait) {
  RunRig r;
  r.config.wait_camera_s = 3.0;
  r.camera_fail_opens = 1000;
  try {
    r.start();
    FAIL() << "the run started without a camera";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("no device (test)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.camera->opens, 4);  // at 0, 1, 2 and 3 s
  EXPECT_EQ(r.loop, nullptr);
}

TEST(RunStart, ACameraThatStartsOnlyAtTheThirdTryIsWaitedForInWaitCamera) {
  RunRig r;
  r.camera_fail_starts = 2;
  r.start();
  ASSERT_TRUE(r.step());
  EXPECT_EQ(r.snap.state, RunState::kWaitCamera);
  EXPECT_TRUE(r.drive_to_running());
  EXPECT_EQ(r.camera->starts, 3);
}

TEST(RunStart, ACameraThatNeverStartsEndsInFaultWithTheRetryableStatus) {
  RunRig r;
  r.config.wait_camera_s = 2.0;
  r.camera_fail_starts = 1000;
  r.start();
  std::uint64_t allocations = 0;
  for (bool going = true; going;) {
    hal::alloc_guard::Scope scope;  // the cycles that retry the start allocate nothing of ours
    going = r.loop->step();
    allocations += scope.allocations();
    r.snap = r.loop->snapshot();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(r.snap.state, RunState::kFault);
  const RunResult res = r.loop->end();
  EXPECT_EQ(res.exit_code, kExitUnavailable) << res.reason;
  EXPECT_NE(res.reason.find("camera did not start within 2.0 s"), std::string::npos) << res.reason;
  EXPECT_GE(r.camera->starts, 3);
  for (const RecordingDrive::Call& c : r.drive->calls) EXPECT_NE(c.what, 'S');  // controllers never started
}

}  // namespace
}  // namespace stereonav::app::test
