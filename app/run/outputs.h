// What `stereonav run` leaves in --out DIR: summary.json, the recorded map (ROS PGM + YAML) and a
// picture of the run (occupancy, inflation, global path, TEB band, driven trajectory, obstacles).
// Output time only: allocates, throws.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/plan/navigator.h"
#include "run/reaction.h"

namespace stereonav::app {

struct StateChange;
class StageStats;  // run/stage_stats.h

// The recorded map against the simulator's world (sim::MapQuality; docs/mapping.md).
struct MapQualityReport {
  std::uint32_t occupied_cells = 0, false_occupied_cells = 0, seen_cells = 0, missed_cells = 0;
  double precision = 1.0, recall = 1.0;
};

struct RunReport {
  ReactionReport reaction;  // summary.json `reaction` (run/reaction.h)
  const StageStats* stages = nullptr;  // summary.json `timings_ms`, `latency_ms` (run/stage_stats.h)
  std::string board, scenario;
  bool reached = false;
  std::string reason;            // why not reached (empty when reached)
  double time_s = 0.0;           // loop time (simulated on the sim board)
  double wall_s = 0.0;
  double path_length_m = 0.0;    // driven
  double min_clearance_m = 0.0;  // true geometry (sim); NaN when unknown
  std::uint32_t collisions = 0;
  std::uint64_t frames = 0;
  double fps = 0.0;              // frames per wall-clock second
  std::uint64_t heap_allocations_after_init = 0;
  const StateChange* changes = nullptr;
  std::size_t change_count = 0;
  std::uint64_t changes_dropped = 0;
  // Extras.
  bool has_goal = false;
  float goal_x_m = 0.f, goal_y_m = 0.f;
  Pose2 final_pose;
  double distance_to_goal_m = 0.0;
  bool goal_reachable = false;
  float closest_x_m = 0.f, closest_y_m = 0.f;
  std::uint32_t replans = 0;
  std::uint64_t cycles = 0, overruns = 0, frame_timeouts = 0, frames_degraded = 0;
  std::uint64_t can_sent = 0, can_received = 0, can_errors = 0, setpoints = 0;
  // Perception (run/loop.h PerceptionCounters): frames the gate saw, and failures by step.
  std::uint64_t frames_perceived = 0, frames_failed = 0, frames_failed_stereo = 0, frames_failed_reprojection = 0;
  std::uint64_t frames_failed_pipeline = 0, frames_failed_integrate = 0, frames_future_stamp = 0, compute_fallbacks = 0;
  std::uint64_t frames_skipped = 0;  // worker mode: grabbed frames a newer one replaced before the worker took them
  bool perception_worker = false;    // frames perceived on the worker thread (perception.thread)
  std::uint32_t prior_cells_loaded = 0;
  std::string map_loaded;
  // The camera: "pair" (the stereo front end matches) or "disparity" (the camera's depth; the
  // sim's exact depth), its size, and the matcher ("none" for disparity frames).
  std::string camera_mode, camera_matcher;
  int camera_width = 0, camera_height = 0;
  std::vector<std::string> files;  // written, relative to the out dir
  // --record: the MCAP file and what went into it (messages written, dropped, file bytes).
  bool has_record = false;
  std::string record_file, record_error;
  std::uint64_t record_messages = 0, record_dropped = 0, record_bytes = 0;
  bool record_stopped = false;
  // The loop: its configured rate, the wall-clock period between cycle starts, late cycles, the
  // real-time settings in effect.
  double loop_rate_hz = 0.0, period_ms_p50 = 0.0, period_ms_p99 = 0.0, period_ms_max = 0.0;
  std::uint64_t loop_periods = 0;
  bool rt_memory_locked = false;
  int rt_priority = 0, rt_cpu = -1;
  // --live: the Foxglove WebSocket server's counts (out/live_server.h).
  bool has_live = false;
  std::string live_endpoint;
  std::uint64_t live_clients = 0, live_refused = 0, live_sent = 0, live_dropped = 0, live_bytes = 0, live_allocations = 0;
  bool has_map_quality = false;    // the sim board scored the map
  MapQualityReport map_quality;
};

void write_summary_json(const std::string& path, const RunReport& r);

struct PictureInput {
  const map::StateGrid* states = nullptr;
  const plan::Navigator* nav = nullptr;
  const Pose2* trajectory = nullptr;
  std::size_t trajectory_size = 0;
  std::vector<float> truth_boxes_xyxy;
  std::vector<float> push_points_xy;
  Pose2 start;
  bool has_goal = false;
  float goal_x_m = 0.f, goal_y_m = 0.f;
  float robot_radius_m = 0.25f;
};
void write_run_picture(const std::string& path, const PictureInput& in);

// The driven trajectory in the TUM RGB-D format that evo (`evo_traj tum`) and most SLAM tools read:
// one line "t x y z qx qy qz qw" per pose (t: the run clock in seconds, z 0, the yaw as a quaternion
// about z), with a header comment. Throws std::runtime_error when the file cannot be written.
void write_trajectory_tum(const std::string& path, const double* stamps_s, const Pose2* poses, std::size_t n);

}  // namespace stereonav::app
