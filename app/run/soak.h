// `stereonav soak`: a long simulated run (ideal depth, the sim board) under a seeded random mix of
// faults — camera dropouts and incomplete frames, perception failures, CAN error frames and
// bus-off, lost and late heartbeats, garbage frames, e-stop presses and releases, new goals,
// obstacles appearing ahead, clock steps — with the safety invariants checked every cycle from
// outside the loop (the frames on the bus, the simulator's truth): no non-zero setpoint while the
// newest good frame is older than max_frame_age; e-stop -> zero in the same cycle and latched until
// re-armed; heartbeat loss -> zero / idle on the bus; setpoints finite and within the wheel limits;
// no collision; no heap allocation after init; memory flat. docs/app.md "Soak".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stereonav::app {

struct SoakOptions {
  std::uint64_t frames = 20000;  // camera frames (the camera and the loop run at 10 Hz)
  std::uint64_t seed = 1;
  double fault_rate_hz = 0.3;     // new fault episodes per simulated second
  std::string out_dir;            // each run's outputs into out_dir/runN ("" : none)
};

enum class SoakFault : std::uint8_t {
  kCameraDropout, kIncompleteFrame, kPerceptionFailure, kCanErrorFrames, kBusOff, kHeartbeatLoss,
  kHeartbeatLate, kGarbageFrames, kEstop, kNewGoal, kObstacleAhead, kClockStep, kCount
};
const char* to_string(SoakFault f);

// What a violation broke.
enum class SoakInvariant : std::uint8_t { kStaleFrame, kEstop, kHeartbeat, kLimits, kCollision, kCount };
const char* to_string(SoakInvariant i);

struct SoakReport {
  std::uint64_t frames = 0, cycles = 0, seed = 0;
  double sim_time_s = 0.0, wall_s = 0.0;
  std::uint64_t faults[static_cast<int>(SoakFault::kCount)] = {};
  std::uint64_t violations = 0;
  std::uint64_t violations_by_kind[static_cast<int>(SoakInvariant::kCount)] = {};
  std::vector<std::string> first_violations;  // the first few, described
  std::uint64_t allocations_after_init = 0;
  std::int64_t rss_growth_kb = 0;  // the most one run of >= 1000 cycles grew from its 200th cycle
  std::uint64_t collisions = 0, goals_reached = 0, setpoints_checked = 0, moving_cycles = 0;
  std::uint64_t restarts = 0;                // runs that ended (FAULT): started again, as systemd would
  std::vector<std::string> restart_reasons;  // the first few
  std::string ended;  // why the soak stopped before `frames` ("" when it ran through)
  bool ok() const { return violations == 0 && allocations_after_init == 0 && ended.empty(); }
};

SoakReport run_soak(const SoakOptions& options);

}  // namespace stereonav::app
