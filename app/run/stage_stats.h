// Where a run's time goes (summary.json `timings_ms`) and how old a frame is when the first
// setpoint computed from it leaves (`latency_ms`). Wall-clock durations per stage and cycle (a
// stage that runs twice in a cycle counts once, summed), in fixed histograms sized at init (stages:
// 0.02 ms bins up to 500 ms; latency: 0.1 ms bins up to 2 s); nothing allocates or blocks after.
// Latency is measured on the loop clock from the frame's capture stamp to the cycle that sends,
// plus that cycle's wall-clock time up to the send: on a real clock the real latency; in simulated
// time (the sim board) the frame's simulated age plus the compute a real loop would spend.
#pragma once

#include <array>
#include <cstdint>

#include "out/json_writer.h"
#include "run/period_stats.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/algo/plan/navigator.h"
#include "stereonav/hal/clock.h"

namespace stereonav::app {

enum class RunStage : std::uint8_t {
  kGrab = 0,   // camera grab (a copy of a frame that arrived)
  kRectify,    // stereo pairs: rectification
  kDisparity,  // stereo pairs: the matcher
  kCloud,      // reprojection into a cloud (only where the fused disparity pass is not used)
  kVoxel,      // the fused disparity -> voxel pass, or filter + voxel from a cloud
  kRansac,     // the floor
  kSplit,      // floor / obstacle split
  kGrid,       // occupancy grid integrate + states
  kCostmap,    // navigator: costmap rebuild (map changed)
  kPlan,       // navigator: global search (replans only)
  kLocal,      // navigator: the TEB local planner
  kGate,       // the setpoint gate
  kSend,       // the setpoint to the drive (CAN frames written)
  kCount
};
const char* to_string(RunStage s);
RunStage run_stage(pipeline::Stage s);  // the core pipeline's stages (filter and voxel: voxel)
RunStage run_stage(plan::NavStage s);

// One frame's perception stages (front end, core), timed where the frame is processed (the
// perception worker, or the control thread) and added to the run's StageStats by the control
// thread when the frame is integrated.
class StageTimes final : public pipeline::StageTimer {
 public:
  static constexpr std::size_t kStages = static_cast<std::size_t>(RunStage::kCount);
  void set_clock(const hal::Clock* wall) { wall_ = wall; }
  void reset() {
    ns_.fill(0);
    ran_.fill(false);
  }
  void begin(RunStage s) {
    if (wall_ != nullptr) start_[index(s)] = wall_->now_ns();
  }
  void end(RunStage s) {
    if (wall_ == nullptr) return;
    ns_[index(s)] += wall_->now_ns() - start_[index(s)];
    ran_[index(s)] = true;
  }
  void stage_begin(pipeline::Stage s) override { begin(run_stage(s)); }
  void stage_end(pipeline::Stage s) override { end(run_stage(s)); }
  bool ran(std::size_t i) const { return ran_[i]; }
  std::int64_t ns(std::size_t i) const { return ns_[i]; }

 private:
  static std::size_t index(RunStage s) { return static_cast<std::size_t>(s); }
  const hal::Clock* wall_ = nullptr;
  std::array<std::int64_t, kStages> start_{}, ns_{};
  std::array<bool, kStages> ran_{};
};

class StageStats final : public pipeline::StageTimer, public plan::NavTimer {
 public:
  static constexpr std::size_t kStages = static_cast<std::size_t>(RunStage::kCount);
  static constexpr std::int64_t kBinNs = 20000;  // stages: 0.02 ms bins
  static constexpr std::size_t kBins = 25000;    // up to 500 ms (beyond: the last bin; the maximum stays exact)
  static constexpr std::int64_t kLatencyBinNs = 100000;  // latency: 0.1 ms bins up to 2 s
  static constexpr std::size_t kLatencyBins = 20000;

  explicit StageStats(const hal::Clock& wall) : wall_(wall) {}
  void init();  // allocates the histograms

  void begin(RunStage s) { start_[index(s)] = wall_.now_ns(); }
  void end(RunStage s) {
    const std::size_t i = index(s);
    cycle_ns_[i] += wall_.now_ns() - start_[i];
    ran_[i] = true;
  }
  // A frame's perception stages, into this cycle's.
  void add(const StageTimes& t) {
    for (std::size_t i = 0; i < kStages; ++i) {
      if (!t.ran(i)) continue;
      cycle_ns_[i] += t.ns(i);
      ran_[i] = true;
    }
  }
  // The cycle's stages into the histograms (each that ran, once); starts the next cycle.
  void commit_cycle();
  const hal::Clock& wall() const { return wall_; }

  // pipeline::StageTimer (core pipeline) and plan::NavTimer (navigator).
  void stage_begin(pipeline::Stage s) override { begin(run_stage(s)); }
  void stage_end(pipeline::Stage s) override { end(run_stage(s)); }
  void nav_begin(plan::NavStage s) override { begin(run_stage(s)); }
  void nav_end(plan::NavStage s) override { end(run_stage(s)); }

  // A frame captured at stamp_ns (loop clock) was perceived: the next setpoint is computed from it.
  void frame_perceived(std::int64_t stamp_ns) {
    pending_stamp_ns_ = stamp_ns;
    pending_ = true;
  }
  // A setpoint leaves in the cycle at loop time now_ns, compute_ns of wall-clock time into it.
  void setpoint_sent(std::int64_t now_ns, std::int64_t compute_ns) {
    if (!pending_) return;
    pending_ = false;
    latency_.add(now_ns - pending_stamp_ns_ + compute_ns);
  }

  const PeriodStats& stage(RunStage s) const { return hist_[index(s)]; }
  const PeriodStats& latency() const { return latency_; }
  // timings_ms {STAGE: {p50, p99, max, n}} (stages that never ran: n 0, zeros) and latency_ms.
  void write(JsonWriter& w) const;

 private:
  static std::size_t index(RunStage s) { return static_cast<std::size_t>(s); }

  const hal::Clock& wall_;
  std::array<PeriodStats, kStages> hist_;
  PeriodStats latency_;
  std::array<std::int64_t, kStages> start_{}, cycle_ns_{};
  std::array<bool, kStages> ran_{};
  std::int64_t pending_stamp_ns_ = 0;
  bool pending_ = false;
};

}  // namespace stereonav::app
