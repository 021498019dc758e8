// Stage durations and frame-to-setpoint latency of a run (see stage_stats.h).
#include "run/stage_stats.h"

namespace stereonav::app {

const char* to_string(RunStage s) {
  switch (s) {
    case RunStage::kGrab: return "grab";
    case RunStage::kRectify: return "rectify";
    case RunStage::kDisparity: return "disparity";
    case RunStage::kCloud: return "cloud";
    case RunStage::kVoxel: return "voxel";
    case RunStage::kRansac: return "ransac";
    case RunStage::kSplit: return "split";
    case RunStage::kGrid: return "grid";
    case RunStage::kCostmap: return "costmap";
    case RunStage::kPlan: return "plan";
    case RunStage::kLocal: return "local";
    case RunStage::kGate: return "gate";
    case RunStage::kSend: return "send";
    case RunStage::kCount: break;
  }
  return "unknown";
}

void StageStats::init() {
  for (PeriodStats& h : hist_) h.init(kBinNs, kBins);
  latency_.init(kLatencyBinNs, kLatencyBins);
}

void StageStats::commit_cycle() {
  for (std::size_t i = 0; i < kStages; ++i) {
    if (ran_[i]) hist_[i].add(cycle_ns_[i]);
    ran_[i] = false;
    cycle_ns_[i] = 0;
  }
}

RunStage run_stage(pipeline::Stage s) {
  switch (s) {
    case pipeline::Stage::kFilter:  // unfused mode: filter and voxel grid are one stage here
    case pipeline::Stage::kVoxel: return RunStage::kVoxel;
    case pipeline::Stage::kRansac: return RunStage::kRansac;
    case pipeline::Stage::kSplit:
    case pipeline::Stage::kCount: break;
  }
  return RunStage::kSplit;
}

RunStage run_stage(plan::NavStage s) {
  switch (s) {
    case plan::NavStage::kCostmap: return RunStage::kCostmap;
    case plan::NavStage::kGlobal: return RunStage::kPlan;
    case plan::NavStage::kLocal:
    case plan::NavStage::kCount: break;
  }
  return RunStage::kLocal;
}

namespace {
void spread(JsonWriter& w, const char* key, const PeriodStats& h) {
  w.begin_object(key);
  w.value("p50", h.quantile_ms(0.5));
  w.value("p99", h.quantile_ms(0.99));
  w.value("max", h.max_ms());
  w.value("n", h.count());
  w.end_object();
}
}  // namespace

void StageStats::write(JsonWriter& w) const {
  w.begin_object("timings_ms");
  for (std::size_t i = 0; i < kStages; ++i) spread(w, to_string(static_cast<RunStage>(i)), hist_[i]);
  w.end_object();
  spread(w, "latency_ms", latency_);
}

}  // namespace stereonav::app
