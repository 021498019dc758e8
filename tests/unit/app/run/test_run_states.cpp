// The run's state machine in-process: INIT -> WAIT_CAMERA -> WAIT_CONTROLLERS -> HOLD -> RUNNING in
// that order with their reasons, and FAULT when the camera sends no usable frame in time or the
// controllers do not come up; hold_cause() and the state log on their own.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "run/run_state.h"
#include "run_rig.h"

namespace stereonav::app::test {
namespace {

std::vector<RunState> path_of(const std::vector<StateChange>& log) {
  std::vector<RunState> p;
  for (const StateChange& c : log) p.push_back(c.to);
  return p;
}

bool has(const StateChange& c, const char* text) { return std::strstr(c.reason, text) != nullptr; }

TEST(RunStates, StartSequenceThenDriving) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  const std::vector<StateChange> log = r.loop->state_log();
  ASSERT_GE(log.size(), 4u);
  EXPECT_EQ(path_of(log)[0], RunState::kWaitCamera);
  EXPECT_EQ(path_of(log)[1], RunState::kWaitControllers);
  EXPECT_EQ(path_of(log)[2], RunState::kHold);
  EXPECT_EQ(log.back().to, RunState::kRunning);
  EXPECT_EQ(log[0].from, RunState::kInit);
  EXPECT_TRUE(has(log[0], "camera started")) << log[0].reason;
  EXPECT_TRUE(has(log[1], "first camera frame processed")) << log[1].reason;
  EXPECT_TRUE(has(log[2], "controllers in closed-loop velocity control")) << log[2].reason;
  EXPECT_TRUE(has(log.back(), "driving to the goal (28.00, 0.00)")) << log.back().reason;
  for (std::size_t i = 1; i < log.size(); ++i) {
    EXPECT_EQ(log[i].from, log[i - 1].to) << "transition " << i;
    EXPECT_GE(log[i].t_s, log[i - 1].t_s);
  }
}

TEST(RunStates, NoUsableCameraFrameInTimeIsAFault) {
  RunRig r;
  r.config.wait_camera_s = 1.0;
  r.start();
  r.camera->break_disparity = true;  // frames arrive, none is perceived
  int cycles = 0;
  while (r.step() && cycles < 100) ++cycles;
  EXPECT_EQ(r.snap.state, RunState::kFault);
  EXPECT_LE(cycles, 15) << "1 s at 10 Hz, and a cycle for the phase";
  const std::vector<StateChange> log = r.loop->state_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().from, RunState::kWaitCamera);
  EXPECT_TRUE(has(log.back(), "no camera frame within 1.0 s")) << log.back().reason;
  EXPECT_TRUE(has(log.back(), "not perceived")) << log.back().reason;
  const RunResult res = r.loop->end();
  EXPECT_EQ(res.exit_code, 3);  // frames came but perception refused them: ours, not a device away
  EXPECT_NE(res.reason.find("no camera frame"), std::string::npos) << res.reason;
  // Nothing was commanded: the controllers were never started.
  for (const RecordingDrive::Call& c : r.drive->calls) EXPECT_NE(c.what, 'S');
}

TEST(RunStates, ControllersThatDoNotComeUpInTimeAreAFault) {
  RunRig r;
  r.config.wait_controllers_s = 1e-9;  // the first cycle in WAIT_CONTROLLERS after the start is late
  r.start();
  int cycles = 0;
  while (r.step() && cycles < 100) ++cycles;
  EXPECT_EQ(r.snap.state, RunState::kFault);
  const std::vector<StateChange> log = r.loop->state_log();
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back().from, RunState::kWaitControllers);
  EXPECT_TRUE(has(log.back(), "controllers not ready within")) << log.back().reason;
  // Controllers that never answered (powered off, the bus not up yet) may come: retried, unlike a
  // controller that reported a fault (exit 3: an operator looks).
  EXPECT_EQ(r.loop->end().exit_code, 69);
}

TEST(RunStates, HoldCauseTakesTheGateFirstThenTheNavigator) {
  using R = control::StopReason;
  plan::NavigatorStatus nav;
  nav.has_path = true;
  EXPECT_EQ(hold_cause(R::kNone, true, nav), HoldCause::kNone);
  EXPECT_EQ(hold_cause(R::kEstop, true, nav), HoldCause::kEstop);
  EXPECT_EQ(hold_cause(R::kFrameStale, true, nav), HoldCause::kStale);
  EXPECT_EQ(hold_cause(R::kNoFrame, true, nav), HoldCause::kStale);
  EXPECT_EQ(hold_cause(R::kDriveFault, false, nav), HoldCause::kDriveFault);
  EXPECT_EQ(hold_cause(R::kNone, false, nav), HoldCause::kNoGoal);
  nav.goal_reached = true;
  nav.reachable = true;
  EXPECT_EQ(hold_cause(R::kNone, true, nav), HoldCause::kGoalReached);
  EXPECT_EQ(hold_cause(R::kStarting, true, nav), HoldCause::kStarting);  // the gate first
  nav.reachable = false;
  EXPECT_EQ(hold_cause(R::kNone, true, nav), HoldCause::kClosestReachable);
  nav = {};
  EXPECT_EQ(hold_cause(R::kNone, true, nav), HoldCause::kNoPath);
}

TEST(StateLog, KeepsItsCapacityThenCountsAndTruncatesLongReasons) {
  StateLog log;
  testing::internal::CaptureStdout();
  const std::string long_reason(300, 'x');
  const StateChange& c = log.record(1.5, RunState::kInit, RunState::kWaitCamera, long_reason.c_str());
  EXPECT_EQ(std::strlen(c.reason), sizeof c.reason - 1);
  for (std::size_t i = 1; i < StateLog::kCapacity + 2; ++i) log.record(2.0, RunState::kHold, RunState::kRunning, "go");
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_EQ(log.changes().size(), StateLog::kCapacity);
  EXPECT_EQ(log.dropped(), 2u);
  EXPECT_EQ(out.find("state INIT -> WAIT_CAMERA at t=1.50s: xxx"), 0u) << out.substr(0, 80);
  EXPECT_STREQ(log.last_reason(), "go");
}

}  // namespace
}  // namespace stereonav::app::test
