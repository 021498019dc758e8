// Stage timings and frame-to-setpoint latency of a run (run/stage_stats.h, summary.json
// `timings_ms`, `latency_ms`): per cycle each stage that ran once (two runs summed), the latency
// from the capture stamp on the loop clock plus the cycle's compute up to the send, counted once
// per perceived frame; the JSON lists every stage. Exact on an injected clock; no allocation.
#include <gtest/gtest.h>

#include <string>

#include "run/stage_stats.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::app {
namespace {

constexpr std::int64_t kMs = 1000000;

TEST(StageStats, EachStageOncePerCycleWithItsRunsSummed) {
  hal::FakeClock wall(5 * kMs);
  StageStats s(wall);
  s.init();
  hal::alloc_guard::Scope guard;
  for (int cycle = 0; cycle < 10; ++cycle) {
    s.begin(RunStage::kGrab);
    wall.advance_ns(1 * kMs);
    s.end(RunStage::kGrab);
    // The core pipeline's stages through its timer interface: the unfused filter and voxel
    // stages are one run stage, summed.
    s.stage_begin(pipeline::Stage::kFilter);
    wall.advance_ns(2 * kMs);
    s.stage_end(pipeline::Stage::kFilter);
    s.stage_begin(pipeline::Stage::kVoxel);
    wall.advance_ns(3 * kMs);
    s.stage_end(pipeline::Stage::kVoxel);
    s.nav_begin(plan::NavStage::kLocal);
    wall.advance_ns(cycle == 9 ? 40 * kMs : 4 * kMs);  // one slow local-planner cycle
    s.nav_end(plan::NavStage::kLocal);
    if (cycle % 2 == 0) {  // a replan every other cycle
      s.nav_begin(plan::NavStage::kGlobal);
      wall.advance_ns(7 * kMs);
      s.nav_end(plan::NavStage::kGlobal);
    }
    s.commit_cycle();
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(s.stage(RunStage::kGrab).count(), 10u);
  EXPECT_NEAR(s.stage(RunStage::kGrab).quantile_ms(0.5), 1.0, 0.021);  // within one 0.02 ms bin
  EXPECT_EQ(s.stage(RunStage::kVoxel).count(), 10u);
  EXPECT_NEAR(s.stage(RunStage::kVoxel).quantile_ms(0.5), 5.0, 0.021);
  EXPECT_EQ(s.stage(RunStage::kPlan).count(), 5u);
  EXPECT_NEAR(s.stage(RunStage::kPlan).max_ms(), 7.0, 1e-9);
  EXPECT_NEAR(s.stage(RunStage::kLocal).quantile_ms(0.5), 4.0, 0.021);
  EXPECT_NEAR(s.stage(RunStage::kLocal).max_ms(), 40.0, 1e-9);
  EXPECT_EQ(s.stage(RunStage::kRectify).count(), 0u);  // never ran
  EXPECT_EQ(s.stage(RunStage::kCostmap).count(), 0u);
}

TEST(StageStats, LatencyFromCaptureToTheFirstSetpointComputedFromTheFrame) {
  hal::FakeClock wall;
  StageStats s(wall);
  s.init();
  // Captured at 970 ms, perceived in the cycle at 1000 ms, sent 12 ms into it: 42 ms.
  s.frame_perceived(970 * kMs);
  s.setpoint_sent(1000 * kMs, 12 * kMs);
  // The next cycle sends again without a new frame: not the first setpoint from that frame.
  s.setpoint_sent(1100 * kMs, 3 * kMs);
  EXPECT_EQ(s.latency().count(), 1u);
  EXPECT_NEAR(s.latency().max_ms(), 42.0, 1e-9);
  // A frame perceived while nothing is sent (waiting for the controllers), then a newer one: the
  // setpoint is computed from the newer.
  s.frame_perceived(1150 * kMs);
  s.frame_perceived(1250 * kMs);
  s.setpoint_sent(1300 * kMs, 5 * kMs);
  EXPECT_EQ(s.latency().count(), 2u);
  EXPECT_NEAR(s.latency().quantile_ms(0.5), 42.0, 0.101);  // within one 0.1 ms bin
  EXPECT_NEAR(s.latency().max_ms(), 55.0, 1e-9);
}

TEST(StageStats, TheJsonListsEveryStageAndTheLatency) {
  hal::FakeClock wall;
  StageStats s(wall);
  s.init();
  s.begin(RunStage::kSend);
  wall.advance_ns(kMs / 4);
  s.end(RunStage::kSend);
  s.commit_cycle();
  JsonWriter w;
  w.begin_object();
  s.write(w);
  w.end_object();
  const std::string j = w.str();
  for (const char* k : {"grab", "rectify", "disparity", "cloud", "voxel", "ransac", "split", "grid", "costmap", "plan",
                        "local", "gate", "send"}) {
    EXPECT_NE(j.find(std::string("\"") + k + "\":{\"p50\":"), std::string::npos) << k << " in " << j;
  }
  EXPECT_NE(j.find("\"send\":{\"p50\":0.25,\"p99\":0.25,\"max\":0.25,\"n\":1}"), std::string::npos) << j;
  EXPECT_NE(j.find("\"latency_ms\":{\"p50\":0,\"p99\":0,\"max\":0,\"n\":0}"), std::string::npos) << j;
}

}  // namespace
}  // namespace stereonav::app
