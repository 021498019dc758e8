// Perception on its worker thread (perception.thread: worker, run/perception.h): the control loop
// runs its cycles while a frame is stuck in perception, stops the robot by the stale-frame rule
// (unchanged), keeps only the newest grabbed frame waiting (the others counted as skipped),
// integrates the stuck frame when it comes back (its own capture stamp, not the newest grab's),
// drives on, and allocates nothing in steady state on either thread.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "run_rig.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app::test {
namespace {

using control::StopReason;

TEST(RunPerceptionWorker, TheLoopRunsOnWhileAFrameIsStuckAndStopsTheRobotByTheStaleRule) {
  RunRig r;
  r.config.perception_thread = "worker";
  r.use_fake_compute = true;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  EXPECT_GT(r.snap.perception.perceived, 3u);

  // A frame that does not come back: the next one handed to the worker holds it.
  r.compute.hold();
  r.sync_worker = false;
  ASSERT_TRUE(r.step());
  ASSERT_TRUE(r.compute.wait_held());
  const std::uint64_t perceived = r.snap.perception.perceived, grabbed = r.snap.perception.frames;
  const std::uint64_t skipped = r.snap.perception.skipped;
  const std::int64_t stamp_of_last = r.snap.gate_inputs.frame_stamp_ns;
  int cycles_to_stop = 0;
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(r.step());  // returns: the control thread does not wait for perception
    if (r.snap.gate_reason == StopReason::kNone) ++cycles_to_stop;
  }
  EXPECT_EQ(r.snap.perception.perceived, perceived) << "nothing came back from the stuck frame";
  const std::uint64_t frames = r.snap.perception.frames - grabbed;
  EXPECT_GE(frames, 10u) << "the camera is still read every cycle";
  // The first grab while stuck waits; each later one replaces it.
  EXPECT_EQ(r.snap.perception.skipped - skipped, frames - 1);
  EXPECT_LE(cycles_to_stop, 3) << "the robot drove on a frame that stopped coming";
  EXPECT_EQ(r.snap.gate_reason, StopReason::kFrameStale);
  EXPECT_EQ(r.snap.state, RunState::kHold);
  EXPECT_EQ(r.snap.cmd.v_mps, 0.0);
  EXPECT_EQ(r.snap.gate_inputs.frame_stamp_ns, stamp_of_last);

  // It comes back: integrated with its own (old) stamp, then the newest waiting frame goes next.
  // (Stamps and now_ns are the sim board's simulated clock: exact, whatever the machine's speed.)
  const std::int64_t newest_grab = r.snap.gate_inputs.now_ns;
  r.compute.release();
  r.loop->wait_perception_idle();
  r.sync_worker = true;
  ASSERT_TRUE(r.step());
  EXPECT_EQ(r.snap.perception.perceived, perceived + 1);
  EXPECT_GT(r.snap.gate_inputs.frame_stamp_ns, stamp_of_last);
  EXPECT_LT(r.snap.gate_inputs.frame_stamp_ns, newest_grab - 1000000000) << "the stuck frame is a second old";
  EXPECT_TRUE(r.step_until([](const RunSnapshot& s) { return s.state == RunState::kRunning && s.cmd.v_mps > 0.1; }, 60));

  // Steady state on both threads: nothing allocated.
  hal::alloc_guard::ProcessScope guard;
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(r.step());
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GE(r.snap.perception.perceived, perceived + 30);
}

TEST(RunPerceptionWorker, AutoIsInlineInSimulatedTimeAndTheSummarySaysWhich) {
  for (const char* mode : {"auto", "worker"}) {
    SCOPED_TRACE(mode);
    RunRig r;
    r.config.perception_thread = mode;
    r.out_dir = ::testing::TempDir() + "/stereonav_worker_" + mode;
    std::filesystem::create_directories(r.out_dir);
    r.start();
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(r.step());
    r.loop->end();
    std::ifstream f(r.out_dir + "/summary.json");
    const std::string s{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
    const bool worker = std::string(mode) == "worker";
    EXPECT_NE(s.find(worker ? "\"perception_thread\":\"worker\"" : "\"perception_thread\":\"inline\""), std::string::npos) << s;
    EXPECT_NE(s.find("\"frames_skipped\":"), std::string::npos) << s;
  }
}

}  // namespace
}  // namespace stereonav::app::test
