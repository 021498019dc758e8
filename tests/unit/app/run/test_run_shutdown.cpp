// RunLoop's end (issue 15 defect 1, shutdown part): zero velocity goes to the drive whatever its
// state, then stop() (idle); the driver puts both on the bus while it is usable.
#include <gtest/gtest.h>

#include "run_rig.h"

namespace stereonav::app::test {
namespace {

// The last two drive calls of the run: command(0, 0), then stop().
void expect_zero_then_stop(const RecordingDrive& d) {
  ASSERT_GE(d.calls.size(), 2u);
  const RecordingDrive::Call& zero = d.calls[d.calls.size() - 2];
  const RecordingDrive::Call& stop = d.calls.back();
  EXPECT_EQ(zero.what, 'c');
  EXPECT_EQ(zero.v0, 0.0);
  EXPECT_EQ(zero.v1, 0.0);
  EXPECT_EQ(stop.what, 's');
}

TEST(RunShutdown, ZeroVelocityThenIdleWhileTheControllersAreStillStarting) {
  RunRig r;
  r.start();
  // INIT -> WAIT_CAMERA -> WAIT_CONTROLLERS: the drive is starting, not ready.
  ASSERT_TRUE(r.step_until([](const RunSnapshot& s) { return s.state == RunState::kWaitControllers; }, 20));
  ASSERT_NE(r.drive->state(), hal::DriveState::kReady);
  r.loop->end();
  expect_zero_then_stop(*r.drive);
  EXPECT_NE(r.drive->calls[r.drive->calls.size() - 2].state, hal::DriveState::kReady);
}

TEST(RunShutdown, ZeroVelocityThenIdleWhileDriving) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  r.loop->end();
  expect_zero_then_stop(*r.drive);
}

TEST(RunShutdown, AStopSignalEndsTheRunTheControlledWay) {
  for (const int sig : RunLoop::kStopSignals) {
    RunRig r;
    r.start();
    ASSERT_TRUE(r.drive_to_running());
    RunLoop::request_stop(sig);  // what the handler does
    EXPECT_FALSE(r.step()) << "signal " << sig;
    RunLoop::request_stop(0);
    const RunResult res = r.loop->end();
    EXPECT_EQ(res.exit_code, 0) << "signal " << sig;
    EXPECT_NE(res.reason.find("stopped by signal " + std::to_string(sig)), std::string::npos) << res.reason;
    expect_zero_then_stop(*r.drive);
  }
}

}  // namespace
}  // namespace stereonav::app::test
