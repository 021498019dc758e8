// RunLoop's start: while the controllers come up (WAIT_CONTROLLERS), every cycle sends them a zero
// setpoint. The controller-side watchdog the driver arms (issue 15 defect 2) is fed only by
// setpoints; without them a slow start (a loaded host, a long first planning cycle) let it expire
// before the first real setpoint and the run went to FAULT ("odrive watchdog expired").
#include <gtest/gtest.h>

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
