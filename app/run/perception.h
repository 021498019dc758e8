// Perception of the run: one camera frame -> cloud -> core pipeline -> occupancy grid, every
// buffer sized at init. A disparity frame takes one path: to the compute's disparity entry where
// it has one (the GPU reprojects), else reprojected on the CPU and through process(). The CPU
// pipeline is always sized too: the fallback when the configured compute dies mid-run.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "run/config.h"
#include "run/loop.h"
#include "stereonav/algo/map/occupancy_grid.h"
#include "stereonav/hal/camera.h"

namespace stereonav::app {

// The stereo front end's settings: the composition's (`composed`, the board's or the sim's), with
// the run config's matcher choice, threads, sgm paths and penalties on top (ConfigFileError on a
// matcher setting it refuses).
stereo::StereoPipelineConfig stereo_front_config(const stereo::StereoPipelineConfig& composed, const RunConfig& cfg);

class Perception {
 public:
  // Init (allocates, throws ConfigFileError): sizes the frame and cloud buffers from what the
  // opened camera will deliver, the stereo front end for stereo pairs, the core pipeline(s).
  // The compute: ports.compute (a test's), else cfg.compute decides (cuda: the GPU when usable).
  void init(const hal::CameraInfo& info, const RunPorts& ports, const BoardConfig& board, const RunConfig& cfg);
  // Init: the occupancy grid and its states, a recorded map (prior, may be null) loaded into it;
  // the depth model's full-weight range (init()) set on its config.
  void init_map(const map::OccupancyConfig& occ, const map::StateGrid* prior, std::uint32_t* prior_cells);

  // The frame the camera fills (its views point into this object's buffers).
  hal::StereoFrame& frame() { return frame_; }

  // One complete frame grabbed at now_ns, robot at `pose`: perceived and integrated, or counted
  // (and logged, at most one line a second) by the step that failed. True when perceived.
  bool process_frame(std::int64_t now_ns, double t_s, const Pose2& pose);

  // What the gate sees: the last perceived frame only.
  bool have_frame() const { return have_frame_; }
  std::int64_t frame_stamp_ns() const { return frame_stamp_ns_; }
  std::uint64_t frame_seq() const { return frame_seq_; }
  // A frame integrated within `max_age_ns` of now (the map is fresh, not merely constructed).
  bool map_fresh(std::int64_t now_ns, std::int64_t max_age_ns) const {
    return have_integrated_ && now_ns - last_integrate_ns_ <= max_age_ns;
  }
  void set_future_tolerance_ns(std::int64_t ns) { future_tolerance_ns_ = ns; }

  const PerceptionCounters& counters() const { return pc_; }
  std::uint64_t frames_degraded() const { return frames_degraded_; }
  bool on_cpu_fallback() const { return on_cpu_fallback_; }
  const cloud::RigidTransform& sensor_to_robot() const { return sensor_to_robot_; }
  // The depth model's usable range (optical Z, metres) and full-weight evidence range (0: none).
  float usable_range_m() const { return usable_range_m_; }
  float full_weight_range_m() const { return full_weight_range_m_; }
  map::OccupancyGrid& grid() { return *grid_; }
  const map::StateGrid& states() const { return states_; }
  // The map changed since the navigator last looked (take_map_dirty() clears it).
  // The last perceived frame's core result (null before the first), the stereo front end (pair
  // cameras; null otherwise), the map's version (one more each time it changed): for the recording.
  const pipeline::CoreFrame* core_frame() const { return last_core_; }
  const stereo::StereoPipeline* stereo_front() const { return stereo_front_.get(); }
  float disparity_scale() const { return disparity_scale_; }
  std::uint64_t map_version() const { return map_version_; }
  bool take_map_dirty() {
    const bool d = map_dirty_;
    map_dirty_ = false;
    return d;
  }

 private:
  const char* perceive(std::int64_t now_ns, double t_s, const Pose2& pose);  // null: went through
  const char* disparity_to_core(const pipeline::CoreFrame** out, Status* s, double t_s);
  void failed(std::int64_t now_ns, double t_s, const char* what);
  bool accel_alive() const { return accel_ != nullptr && !on_cpu_fallback_; }
  void fall_back(double t_s);

  RunPorts ports_;
  hal::ImageBuffer left_, right_, disparity_;
  hal::StereoFrame frame_;
  float disparity_scale_ = 16.f;
  std::vector<float> disparity_px_;  // the disparity entry's input (pixels), sized at init
  cloud::PointCloud cloud_;
  std::unique_ptr<stereo::StereoPipeline> stereo_front_;  // stereo-pair cameras only
  cloud::RigidTransform sensor_to_robot_;
  float usable_range_m_ = 0.f, full_weight_range_m_ = 0.f;
  std::unique_ptr<pipeline::CorePipeline> pipeline_;  // compute: cpu, and always the fallback
  std::unique_ptr<CoreCompute> gpu_;        // compute: cuda, when a device is usable
  CoreCompute* accel_ = nullptr;            // gpu_, or the test's; null: the CPU
  bool on_cpu_fallback_ = false;
  std::unique_ptr<map::OccupancyGrid> grid_;
  map::StateGrid states_;
  bool map_dirty_ = true;
  std::uint64_t map_version_ = 0;
  const pipeline::CoreFrame* last_core_ = nullptr;

  bool have_frame_ = false;
  std::int64_t frame_stamp_ns_ = 0;
  std::uint64_t frame_seq_ = 0;
  bool have_integrated_ = false;
  std::int64_t last_integrate_ns_ = 0;
  std::int64_t future_tolerance_ns_ = 0;
  PerceptionCounters pc_;
  std::uint64_t frames_degraded_ = 0;
  bool failing_ = false;         // in a run of failed frames
  bool failing_logged_ = false;  // its start was logged (so its end is too)
  std::uint64_t failed_in_run_ = 0;
  std::int64_t next_failure_log_ns_ = INT64_MIN;  // at most one "perception failing" line a second
  char text_[256] = {};
};

}  // namespace stereonav::app
