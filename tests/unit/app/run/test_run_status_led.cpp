// The status LED (board gpio.led_chip / led_line): its pattern per state, and the loop showing the
// state on it, writing only on change, counting a line it cannot write without stopping the run.
#include <gtest/gtest.h>

#include "run/run_state.h"
#include "run_rig.h"

namespace stereonav::app::test {
namespace {

constexpr std::int64_t kMs = 1000000;

TEST(StatusLed, EachStateHasItsOwnPattern) {
  for (std::int64_t t = 0; t < 2000; t += 50) {
    EXPECT_TRUE(status_led_on(RunState::kRunning, t * kMs)) << t;
    EXPECT_EQ(status_led_on(RunState::kHold, t * kMs), t % 1000 < 500) << t;          // 1 Hz
    EXPECT_EQ(status_led_on(RunState::kFault, t * kMs), t % 200 < 100) << t;          // 5 Hz
    EXPECT_EQ(status_led_on(RunState::kWaitCamera, t * kMs), t % 1000 < 100) << t;    // a flash a second
    EXPECT_EQ(status_led_on(RunState::kWaitControllers, t * kMs), t % 1000 < 100) << t;
    EXPECT_EQ(status_led_on(RunState::kInit, t * kMs), t % 1000 < 100) << t;
  }
}

TEST(StatusLed, TheLoopShowsTheStateAndSwitchesItOffAtTheEnd) {
  RunRig r;
  r.use_led = true;
  r.start();
  // The loop shows the state at the cycle's time; after step() the simulated clock is one period on.
  const std::int64_t period_ns = 100 * kMs;  // control.rate_hz 10
  bool saw_on = false, saw_off = false;
  for (int i = 0; i < 400 && !(r.snap.state == RunState::kRunning && r.snap.cmd.v_mps > 0.1); ++i) {
    ASSERT_TRUE(r.step());
    const std::int64_t cycle_ns = r.ports.clock->now_ns() - period_ns;
    EXPECT_EQ(r.led.level(), status_led_on(r.snap.state, cycle_ns)) << "cycle " << i;
    if (r.snap.state != RunState::kRunning) (r.led.level() ? saw_on : saw_off) = true;
  }
  ASSERT_EQ(r.snap.state, RunState::kRunning);
  EXPECT_TRUE(r.led.level());
  EXPECT_TRUE(saw_on);
  EXPECT_TRUE(saw_off);
  const std::uint64_t before = r.led.writes();
  for (int i = 0; i < 20 && r.snap.state == RunState::kRunning; ++i) ASSERT_TRUE(r.step());
  const std::uint64_t writes_in_running = r.led.writes() - before;
  EXPECT_EQ(writes_in_running, 0u) << "a steady pattern is not rewritten every cycle";
  r.loop->end();
  EXPECT_FALSE(r.led.level());
}

TEST(StatusLed, AnUnwritableLineIsCountedAndTheRobotStillDrives) {
  RunRig r;
  r.use_led = true;
  r.led.set_writable(false);
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  EXPECT_GT(r.snap.control.led_write_failures, 0u);
  EXPECT_EQ(r.snap.state, RunState::kRunning);
}

}  // namespace
}  // namespace stereonav::app::test
