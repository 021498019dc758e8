// RunLoop, issue 15 defect 1 and 5: the gate sees only frames that were perceived and integrated.
// A frame whose reprojection or core pipeline failed, or that is stamped in the future, leaves the
// gate on the last good frame (so the robot stops within max_frame_age), is counted by its step
// and logged; map_ok means "integrated within max_frame_age"; a dead GPU falls back to the CPU.
#include <gtest/gtest.h>

#include "run_rig.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app::test {
namespace {

using control::StopReason;

// Cycles (10 Hz) until a frame is older than max_frame_age (200 ms), plus one for the phase.
constexpr int kCyclesToStale = 4;

TEST(RunPerception, FailedReprojectionIsNotAFreshFrameAndStopsTheRobot) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  const PerceptionCounters before = r.snap.perception;
  EXPECT_EQ(before.failed, 0u);

  testing::internal::CaptureStdout();
  r.camera->break_disparity = true;
  int cycles = 0;
  while (r.snap.gate_reason == StopReason::kNone && cycles < 50) {
    ASSERT_TRUE(r.step());
    ++cycles;
  }
  EXPECT_LE(cycles, kCyclesToStale) << "the robot drove on frames that were never perceived";
  EXPECT_EQ(r.snap.gate_reason, StopReason::kFrameStale);
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(r.step());
    EXPECT_EQ(r.snap.state, RunState::kHold);
    EXPECT_EQ(r.snap.cmd.v_mps, 0.0);
    EXPECT_EQ(r.snap.cmd.omega_radps, 0.0);
  }
  const PerceptionCounters& p = r.snap.perception;
  const std::uint64_t grabbed = p.frames - before.frames;
  EXPECT_GT(grabbed, 20u);
  EXPECT_EQ(p.failed_reprojection, grabbed);  // every broken frame, by its step
  EXPECT_EQ(p.failed, grabbed);
  EXPECT_EQ(p.perceived, before.perceived);

  // Good frames again: N fresh frames, then it drives; one line at the start, one at the end.
  r.camera->break_disparity = false;
  EXPECT_TRUE(r.step_until([](const RunSnapshot& s) { return s.state == RunState::kRunning; }, 20));
  const std::string log = testing::internal::GetCapturedStdout();
  EXPECT_NE(log.find("perception: frame "), std::string::npos) << log;
  EXPECT_NE(log.find("(reprojection failed)"), std::string::npos) << log;
  EXPECT_NE(log.find("perception: frames perceived again"), std::string::npos) << log;
  std::size_t lines = 0;
  for (std::size_t at = log.find("perception: "); at != std::string::npos; at = log.find("perception: ", at + 1)) ++lines;
  EXPECT_EQ(lines, 2u) << "one line per failure run, not per frame:\n" << log;
}

TEST(RunPerception, FailedStereoFrontEndIsNotAFreshFrame) {
  RunRig r;
  r.config.camera_mode = "pair";  // the sim camera sends stereo pairs: rectify, match, reproject
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  const PerceptionCounters before = r.snap.perception;
  r.camera->break_disparity = true;
  ASSERT_TRUE(r.step_until([](const RunSnapshot& s) { return s.gate_reason != StopReason::kNone; }, 50));
  EXPECT_EQ(r.snap.gate_reason, StopReason::kFrameStale);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(r.step());
  EXPECT_EQ(r.snap.state, RunState::kHold);
  EXPECT_EQ(r.snap.cmd.v_mps, 0.0);
  const PerceptionCounters& p = r.snap.perception;
  EXPECT_EQ(p.failed_stereo, p.frames - before.frames);
  EXPECT_EQ(p.perceived, before.perceived);
}

TEST(RunPerception, CorePipelineInvalidArgumentIsNotAFreshFrame) {
  RunRig r;
  r.use_fake_compute = true;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  r.compute.fail = true;
  ASSERT_TRUE(r.step_until([](const RunSnapshot& s) { return s.gate_reason != StopReason::kNone; }, 50));
  EXPECT_EQ(r.snap.gate_reason, StopReason::kFrameStale);
  const std::uint64_t failed_at_stop = r.snap.perception.failed_pipeline;
  EXPECT_GE(failed_at_stop, 2u);
  EXPECT_LE(failed_at_stop, static_cast<std::uint64_t>(kCyclesToStale));
  EXPECT_FALSE(r.snap.on_cpu_fallback);  // still usable: a bad frame, not a dead device
  EXPECT_EQ(r.snap.perception.compute_fallbacks, 0u);
}

TEST(RunPerception, PerceptionFailingFromTheStartNeverStartsTheControllers) {
  RunRig r;
  r.use_fake_compute = true;
  r.compute.fail = true;
  r.start();
  // Frames arrive but none is perceived: WAIT_CAMERA runs out (5 s) into FAULT, nothing started.
  while (r.step()) {
    ASSERT_LT(r.snap.cycles, 100u) << "still in " << to_string(r.snap.state);
  }
  EXPECT_EQ(r.snap.state, RunState::kFault);
  EXPECT_GT(r.snap.perception.failed_pipeline, 40u);
  EXPECT_EQ(r.snap.perception.perceived, 0u);
  for (const RecordingDrive::Call& c : r.drive->calls) EXPECT_NE(c.what, 'S') << "controllers started";
  const RunResult res = r.loop->end();
  EXPECT_EQ(res.exit_code, 3);
  EXPECT_NE(res.reason.find("no camera frame within 5.0 s"), std::string::npos) << res.reason;
  EXPECT_NE(res.reason.find("not perceived"), std::string::npos) << res.reason;
}

TEST(RunPerception, MapOkMeansIntegratedWithinMaxFrameAge) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.step());
  EXPECT_FALSE(r.snap.gate_inputs.map_ok) << "map_ok before any frame was integrated";
  ASSERT_TRUE(r.drive_to_running());
  EXPECT_TRUE(r.snap.gate_inputs.map_ok);
  r.camera->break_disparity = true;
  for (int i = 0; i < kCyclesToStale; ++i) ASSERT_TRUE(r.step());
  EXPECT_FALSE(r.snap.gate_inputs.map_ok) << "nothing integrated for more than max_frame_age";
}

TEST(RunPerception, FramesStampedInTheFutureAreIgnoredAndCounted) {
  RunRig r;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  const std::uint64_t perceived = r.snap.perception.perceived;
  r.camera->stamp_shift_ns = 50000000;  // 50 ms ahead of the loop's clock (tolerance 5 ms)
  // The first such frame stops the robot (this clock is behind the camera's: the frames before it
  // are not trusted either), not the last perceived frame's going stale 200 ms later.
  ASSERT_TRUE(r.step_until([](const RunSnapshot& s) { return s.gate_reason != StopReason::kNone; }, 50));
  EXPECT_EQ(r.snap.gate_reason, StopReason::kFrameFromFuture);
  EXPECT_EQ(r.snap.cmd.v_mps, 0.0);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(r.step());
  EXPECT_EQ(r.snap.state, RunState::kHold);
  EXPECT_EQ(r.snap.cmd.v_mps, 0.0);
  EXPECT_EQ(r.snap.perception.perceived, perceived);
  EXPECT_GT(r.snap.perception.future_stamps, 10u);
  EXPECT_EQ(r.snap.perception.failed, r.snap.perception.future_stamps);
  // A few ms ahead is within the tolerance: perceived, driving again.
  r.camera->stamp_shift_ns = 4000000;
  EXPECT_TRUE(r.step_until([](const RunSnapshot& s) { return s.state == RunState::kRunning; }, 20));
}

TEST(RunPerception, DeadGpuFallsBackToTheCpuWithoutAllocatingOrStopping) {
  RunRig r;
  r.use_fake_compute = true;
  r.start();
  ASSERT_TRUE(r.drive_to_running());
  testing::internal::CaptureStdout();
  const std::uint64_t calls_before = r.compute.calls;
  r.compute.die = true;
  hal::alloc_guard::Scope scope;
  for (int i = 0; i < 30; ++i) {
    ASSERT_TRUE(r.step());
    EXPECT_EQ(r.snap.gate_reason, StopReason::kNone) << "cycle " << i << ": the fallback redoes the frame on the CPU";
  }
  const std::uint64_t allocations = scope.allocations();
  const std::string log = testing::internal::GetCapturedStdout();
  EXPECT_EQ(allocations, 0u);
  EXPECT_TRUE(r.snap.on_cpu_fallback);
  EXPECT_EQ(r.snap.perception.compute_fallbacks, 1u);
  EXPECT_EQ(r.snap.perception.failed, 0u);
  EXPECT_EQ(r.compute.calls - calls_before, 1u) << "the dead device is not asked again";
  EXPECT_NE(log.find("compute: the GPU pipeline failed (fake device fault)"), std::string::npos) << log;
  EXPECT_NE(log.find("falling back to the CPU pipeline"), std::string::npos) << log;
}

}  // namespace
}  // namespace stereonav::app::test
