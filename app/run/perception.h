// Perception of the run: one camera frame -> disparity -> voxels -> floor, obstacles -> occupancy
// grid, every buffer sized at init. A disparity (the camera's, or the stereo front end's match)
// goes through the CPU's fused disparity -> voxel pass, with no cloud in between; to the
// compute's disparity entry where it has one (the GPU reprojects); or, for a compute that takes
// clouds or the unfused core, reprojected into a cloud first. The CPU pipeline is always sized
// too: the fallback when the configured compute dies mid-run.
// Two ways to run (`perception.thread`): inline, each grabbed frame perceived in the cycle that
// grabbed it (deterministic: tests, replay, simulated time); or on a worker thread started at
// init, so a slow matcher frame never delays a control cycle. Then the cycle grabs into one frame
// buffer while the worker works on the other; the newest grabbed frame waits (an older waiting one
// is skipped and counted), is handed to the worker at the end of the cycle once it is idle, and its
// result is integrated into the map by the control thread in the first cycle after it is done.
// The gate sees the last integrated frame and its capture stamp either way.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "run/config.h"
#include "run/loop.h"
#include "run/stage_stats.h"
#include "stereonav/algo/map/occupancy_grid.h"
#include "stereonav/hal/camera.h"

namespace stereonav::app {

// The stereo front end's settings: the composition's (`composed`, the board's or the sim's), with
// the run config's matcher choice, threads, sgm paths and penalties on top (ConfigFileError on a
// matcher setting it refuses).
stereo::StereoPipelineConfig stereo_front_config(const stereo::StereoPipelineConfig& composed, const RunConfig& cfg);

class Perception {
 public:
  ~Perception();
  // Where the stages' wall-clock times go (null: not timed). Init time.
  void set_stage_stats(StageStats* s) {
    stages_ = s;
    times_.set_clock(s != nullptr ? &s->wall() : nullptr);
  }
  // Init (allocates, throws ConfigFileError): sizes the frame and cloud buffers from what the
  // opened camera will deliver, the stereo front end for stereo pairs, the core pipeline(s).
  // The compute: ports.compute (a test's), else cfg.compute decides (cuda: the GPU when usable).
  void init(const hal::CameraInfo& info, const RunPorts& ports, const BoardConfig& board, const RunConfig& cfg);
  // Init: the occupancy grid and its states, a recorded map (prior, may be null) loaded into it;
  // the depth model's full-weight range (init()) set on its config.
  void init_map(const map::OccupancyConfig& occ, const map::StateGrid* prior, std::uint32_t* prior_cells);

  // The frame the camera fills (its views point into this object's buffers).
  hal::StereoFrame& frame() { return slots_[grab_].frame; }

  // Inline: one complete frame grabbed at now_ns, robot at `pose`: perceived and integrated, or
  // counted (and logged, at most one line a second) by the step that failed. True when perceived.
  bool process_frame(std::int64_t now_ns, double t_s, const Pose2& pose);

  // The worker (init, after init() and init_map(); allocates a second frame buffer, starts the
  // thread). stop_worker() joins it (end of run; idempotent).
  // emulated: no thread; each handed-over frame is perceived on the control thread when
  // take_result() is told it is due (a replay of a worker run: the recorded cycles decide).
  void start_worker(bool emulated = false);
  void stop_worker();
  bool threaded() const { return worker_mode_; }  // start_worker() ran (stays true after stop_worker())
  // Worker mode, each cycle: a complete frame was grabbed into frame() at now_ns, robot at `pose`
  // (a frame stamped in the future is counted and not kept); take_result() integrates the frame
  // the worker finished since (true: perceived); dispatch() at the end of the cycle gives the
  // newest grabbed frame to an idle worker.
  void frame_grabbed(std::int64_t now_ns, double t_s, const Pose2& pose);
  bool take_result(std::int64_t now_ns, double t_s, bool due = false);
  bool result_taken() const { return taken_; }  // the last take_result() took a frame (perceived or failed)
  void dispatch();
  std::uint64_t frames_skipped() const { return pc_.skipped; }
  void wait_idle();  // tests: until no frame is in flight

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
  // What the front end and the core made of one frame (worker or control thread); integrate()
  // counts and maps it (control thread).
  enum class FailedStep : std::uint8_t { kNone, kStereo, kReprojection, kPipeline };
  struct Outcome {
    const pipeline::CoreFrame* frame = nullptr;
    Status status = Status::kOk;
    FailedStep failed = FailedStep::kNone;
    bool fell_back = false;  // the compute died on this frame (the CPU redid it)
    bool on_device = false;  // given to the compute's disparity entry
  };
  // A frame buffer the camera fills: its images and where the robot was at the grab.
  struct Slot {
    hal::ImageBuffer left, right, disparity;
    hal::StereoFrame frame;
    Pose2 pose;
  };
  void allocate(Slot& s, const hal::CameraInfo& info);
  void core(const hal::StereoFrame& f, Outcome* out, StageTimes& times);
  const char* integrate(const Outcome& o, std::int64_t now_ns, double t_s, const Pose2& pose);
  bool finish_frame(std::int64_t now_ns, double t_s, const hal::StereoFrame& f, const char* failed_what);
  const char* disparity_to_core(const hal::StereoFrame& f, Outcome* out, bool* alive);
  void failed(std::int64_t now_ns, double t_s, std::uint64_t sequence, const char* what);
  bool accel_alive() const { return accel_ != nullptr && !on_cpu_fallback_; }
  void fall_back(double t_s);
  Status reproject_to_cloud(const filter::DisparityImage& d, const cloud::ReprojectParams& rp, StageTimes& times);
  void worker_main();

  RunPorts ports_;
  hal::CameraInfo info_;
  Slot slots_[2];
  int grab_ = 0;  // the slot the camera fills; the worker's is the other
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
  StageStats* stages_ = nullptr;
  StageTimes times_;  // the frame being perceived (inline, or the worker's job)
  // Worker mode. The job slot, its outcome and times belong to the worker from dispatch() until
  // take_result() sees job_done_; everything else to the control thread.
  std::thread worker_;
  bool worker_mode_ = false, emulated_ = false, taken_ = false;
  std::mutex mu_;
  std::condition_variable wake_;
  bool job_ready_ = false, job_busy_ = false, job_done_ = false, quit_ = false;
  bool pending_ = false;  // the grab slot holds a grabbed frame not yet given to the worker
  Outcome job_out_;
  std::condition_variable idle_;
  std::uint32_t frame_width_ = 0, frame_height_ = 0;  // the disparity size the camera model is for
  std::uint64_t frames_degraded_ = 0;
  bool failing_ = false;         // in a run of failed frames
  bool failing_logged_ = false;  // its start was logged (so its end is too)
  std::uint64_t failed_in_run_ = 0;
  std::int64_t next_failure_log_ns_ = INT64_MIN;  // at most one "perception failing" line a second
  char text_[256] = {};
};

}  // namespace stereonav::app
