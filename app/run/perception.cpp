// One frame -> cloud -> core pipeline -> occupancy grid (see perception.h).
#include "run/perception.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "run/run_state.h"
#include "run/setup.h"
#include "run/stage_stats.h"

namespace stereonav::app {

namespace {

cloud::DepthFilter depth_filter(const RunConfig& cfg) {
  cloud::DepthFilter f;
  f.sigma_d_px = static_cast<float>(cfg.sigma_d_px);
  f.max_sigma_z_m = static_cast<float>(cfg.max_sigma_z_m);
  f.max_jump_px = static_cast<float>(cfg.max_jump_px);
  f.max_jump_ratio = static_cast<float>(cfg.max_jump_ratio);
  f.jump_radius_px = static_cast<std::uint32_t>(cfg.jump_radius_px);
  return f;
}

}  // namespace

stereo::StereoPipelineConfig stereo_front_config(const stereo::StereoPipelineConfig& composed, const RunConfig& cfg) {
  stereo::StereoPipelineConfig sc = composed;
  if (!cfg.stereo_matcher.empty()) stereo::parse_matcher(cfg.stereo_matcher, &sc.matcher.kind);
  sc.matcher.threads = cfg.stereo_threads;
  sc.matcher.sgm_paths = cfg.stereo_sgm_paths;
  if (sc.matcher.kind == stereo::MatcherKind::kSgm) {  // the other matchers' p1/p2 are grey-level units
    sc.matcher.p1 = cfg.stereo_sgm_p1;
    sc.matcher.p2 = cfg.stereo_sgm_p2;
  }
  const std::string bad_matcher = stereo::validate(sc.matcher);
  if (!bad_matcher.empty()) throw ConfigFileError("stereo: " + bad_matcher);
  return sc;
}

void Perception::init(const hal::CameraInfo& info, const RunPorts& ports, const BoardConfig& board, const RunConfig& cfg) {
  ports_ = ports;
  info_ = info;
  ports_.reproject.filter = depth_filter(cfg);
  cloud::ReprojectParams used = ports_.reproject;  // what the reprojection of this camera's frames runs with
  if (info.kind == hal::FrameKind::kStereoPair) {
    if (!ports.has_calibration) throw ConfigFileError("camera: " + info.description + " sends stereo pairs but the board has no calibration");
    if (info.format != hal::PixelFormat::kMono8) throw ConfigFileError("camera: stereo pairs must be Mono8");
    allocate(slots_[0], info);
    stereo::StereoPipelineConfig sc = stereo_front_config(ports.stereo, cfg);
    sc.depth_filter = ports_.reproject.filter;
    stereo_front_ = std::make_unique<stereo::StereoPipeline>();
    stereo_front_->init(ports.calibration, sc, nullptr);
    cloud_.reserve_at_init(stereo_front_->points_capacity());
    used = stereo_front_->reproject_params();
  } else if (info.kind == hal::FrameKind::kDisparity) {
    allocate(slots_[0], info);
    disparity_scale_ = static_cast<float>(info.disparity_scale);
    frame_width_ = static_cast<std::uint32_t>(info.width);
    frame_height_ = static_cast<std::uint32_t>(info.height);
    cloud_.reserve_at_init(static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.height));
    if (const char* f = validate(ports_.reproject).field) {
      throw ConfigFileError(std::string("camera: invalid rectified camera model (") + f + ")");
    }
  } else {
    throw ConfigFileError("camera: " + info.description + " is a mono camera: the run needs stereo pairs or disparity");
  }

  sensor_to_robot_ = camera_to_robot(board);
  const pipeline::CoreConfig core = core_config(board, cloud_.capacity());
  // The depth model: the usable range, and the range of full-weight evidence (sigma_Z at
  // full_weight_sigma_m); beyond it hits weigh (range / r)^2.
  usable_range_m_ = std::min(cloud::usable_max_depth_m(used), core.filter.max_range_m);
  const double fb = static_cast<double>(used.f_px) * static_cast<double>(used.baseline_m);
  full_weight_range_m_ = cfg.sigma_d_px > 0.0 && cfg.full_weight_sigma_m > 0.0
                             ? static_cast<float>(std::sqrt(cfg.full_weight_sigma_m * fb / cfg.sigma_d_px))
                             : 0.f;
  if (ports.compute != nullptr) {
    accel_ = ports.compute;
  } else if (cfg.compute == "cuda") {
    std::string why;
    gpu_ = make_gpu_compute(core, cloud_.capacity(), &why);
    if (gpu_) {
      accel_ = gpu_.get();
      log_line("compute: cuda (the core pipeline on the GPU; the CPU pipeline is its fallback)");
    } else {
      std::snprintf(text_, sizeof text_, "compute: cuda requested but not usable (%s): using the CPU", why.c_str());
      log_line(text_);
    }
  }
  if (accel_ != nullptr && accel_->takes_disparity() && stereo_front_ == nullptr) {
    disparity_px_.assign(cloud_.capacity(), 0.f);  // the disparity entry's pixels, sized here
  }
  // Always sized here: the fallback when the GPU dies mid-run, so switching allocates nothing.
  pipeline_ = std::make_unique<pipeline::CorePipeline>(core);
}

void Perception::init_map(const map::OccupancyConfig& config, const map::StateGrid* prior, std::uint32_t* prior_cells) {
  map::OccupancyConfig occ = config;
  occ.full_weight_range_m = full_weight_range_m_;
  if (const char* f = map::validate(occ).field) throw ConfigFileError(std::string("map: invalid occupancy setting ") + f);
  grid_ = std::make_unique<map::OccupancyGrid>(occ);
  states_.reserve_at_init(grid_->geometry());
  if (prior != nullptr) {
    map::PriorStats ps;
    if (grid_->load_prior(*prior, &ps) != Status::kOk) throw ConfigFileError("map.load: the recorded map does not fit the grid");
    *prior_cells = ps.cells_loaded;
  }
  if (grid_->to_states(&states_) != Status::kOk) throw ConfigFileError("map: the grid's states do not fit their buffer");
}

void Perception::allocate(Slot& s, const hal::CameraInfo& info) {
  if (info.kind == hal::FrameKind::kStereoPair) {
    s.left.allocate(info.width, info.height, hal::PixelFormat::kMono8);
    s.right.allocate(info.width, info.height, hal::PixelFormat::kMono8);
    s.frame.left = s.left.view();
    s.frame.right = s.right.view();
  } else {
    s.disparity.allocate(info.width, info.height, hal::PixelFormat::kDisparity16);
    s.frame.disparity = s.disparity.view();
  }
}

Perception::~Perception() { stop_worker(); }

// ---- inline ----

bool Perception::process_frame(std::int64_t now_ns, double t_s, const Pose2& pose) {
  ++pc_.frames;
  const hal::StereoFrame& f = frame();
  if (f.timestamp_ns - now_ns > future_tolerance_ns_) {
    ++pc_.future_stamps;
    failed(now_ns, t_s, f.sequence, "stamped in the future");
    return false;
  }
  Outcome o;
  times_.reset();
  core(f, &o, times_);
  const char* what = integrate(o, now_ns, t_s, pose);
  return finish_frame(now_ns, t_s, f, what);
}

// ---- the worker ----

void Perception::start_worker(bool emulated) {
  allocate(slots_[1], info_);
  quit_ = false;
  worker_mode_ = true;
  emulated_ = emulated;
  if (!emulated) worker_ = std::thread([this] { worker_main(); });
}

void Perception::stop_worker() {
  if (!worker_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

void Perception::worker_main() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    wake_.wait(lock, [this] { return job_ready_ || quit_; });
    if (quit_) return;
    job_ready_ = false;
    lock.unlock();
    // The job slot, the front end, the pipelines and job_out_ are this thread's until job_done_.
    times_.reset();
    job_out_ = Outcome{};
    core(slots_[1 - grab_].frame, &job_out_, times_);
    lock.lock();
    job_done_ = true;
    idle_.notify_all();
  }
}

void Perception::wait_idle() {
  std::unique_lock<std::mutex> lock(mu_);
  idle_.wait(lock, [this] { return !job_busy_ || job_done_ || quit_; });
}

void Perception::frame_grabbed(std::int64_t now_ns, double t_s, const Pose2& pose) {
  ++pc_.frames;
  const hal::StereoFrame& f = frame();
  if (f.timestamp_ns - now_ns > future_tolerance_ns_) {
    ++pc_.future_stamps;
    failed(now_ns, t_s, f.sequence, "stamped in the future");
    pending_ = false;  // the buffer's frame is not the one it held: nothing waits
    return;
  }
  if (pending_) ++pc_.skipped;  // the waiting frame was overwritten by this newer one
  pending_ = true;
  slots_[grab_].pose = pose;
}

bool Perception::take_result(std::int64_t now_ns, double t_s, bool due) {
  taken_ = false;
  if (emulated_) {
    if (!due || !job_busy_) return false;  // (due without a frame handed over: the replay diverged)
    times_.reset();
    job_out_ = Outcome{};
    core(slots_[1 - grab_].frame, &job_out_, times_);
    job_busy_ = false;
  } else {
    std::lock_guard<std::mutex> lock(mu_);
    if (!job_busy_ || !job_done_) return false;
    job_busy_ = false;
    job_done_ = false;
  }
  taken_ = true;
  const Slot& job = slots_[1 - grab_];
  const char* what = integrate(job_out_, now_ns, t_s, job.pose);
  return finish_frame(now_ns, t_s, job.frame, what);
}

void Perception::dispatch() {
  if (!pending_ || (!worker_.joinable() && !emulated_)) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (job_busy_) return;  // the frame waits in the grab buffer (a newer grab replaces it)
    grab_ = 1 - grab_;      // the waiting frame's buffer is the worker's now
    job_busy_ = true;
    job_ready_ = true;
  }
  pending_ = false;
  if (!emulated_) wake_.notify_one();
}

// ---- both ----

// The frame's end: the gate's view of it, and the log of failure runs.
bool Perception::finish_frame(std::int64_t now_ns, double t_s, const hal::StereoFrame& f, const char* what) {
  if (what != nullptr) {
    failed(now_ns, t_s, f.sequence, what);
    return false;
  }
  have_frame_ = true;
  frame_stamp_ns_ = f.timestamp_ns;
  frame_seq_ = f.sequence;
  ++pc_.perceived;
  if (failing_) {
    failing_ = false;
    if (failing_logged_) {
      std::snprintf(text_, sizeof text_, "perception: frames perceived again at t=%.2fs after %llu failed", t_s,
                    static_cast<unsigned long long>(failed_in_run_));
      log_line(text_);
    }
  }
  return true;
}

void Perception::failed(std::int64_t now_ns, double t_s, std::uint64_t sequence, const char* what) {
  ++pc_.failed;
  if (!failing_) {
    failing_ = true;
    failed_in_run_ = 0;
    failing_logged_ = now_ns >= next_failure_log_ns_;
    if (failing_logged_) {
      next_failure_log_ns_ = now_ns + 1000000000;
      std::snprintf(text_, sizeof text_,
                    "perception: frame %llu not used (%s) at t=%.2fs: held on the last perceived frame (counts: counters line)",
                    static_cast<unsigned long long>(sequence), what, t_s);
      log_line(text_);
    }
  }
  ++failed_in_run_;
}

void Perception::fall_back(double t_s) {
  // The device is gone for good (a CUDA fault): the CPU pipeline, sized at init, took this frame
  // and takes every later one. The gate held nothing stale meanwhile: this frame was redone.
  on_cpu_fallback_ = true;
  ++pc_.compute_fallbacks;
  std::snprintf(text_, sizeof text_, "compute: the GPU pipeline failed (%s) at t=%.2fs: falling back to the CPU pipeline",
                accel_->error(), t_s);
  log_line(text_);
}

namespace {
// Times one stage of a frame, when there is a clock.
struct Timed {
  Timed(StageTimes& t, RunStage st) : times(t), stage(st) { times.begin(stage); }
  ~Timed() { times.end(stage); }
  Timed(const Timed&) = delete;
  Timed& operator=(const Timed&) = delete;
  StageTimes& times;
  RunStage stage;
};
}  // namespace

// A disparity frame to the compute's disparity entry (pixels converted into the buffer sized at
// init). Null when it went through (out->frame set, or null: the CPU redoes it), else the failure.
const char* Perception::disparity_to_core(const hal::StereoFrame& f, Outcome* out, bool* alive) {
  const hal::ImageView& d = f.disparity;
  const std::size_t n = static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height);
  if (d.width <= 0 || d.height <= 0 || n > disparity_px_.size() || d.stride % 2 != 0) {
    out->failed = FailedStep::kReprojection;
    return "reprojection failed";
  }
  const float inv = 1.f / disparity_scale_;
  for (int v = 0; v < d.height; ++v) {
    const auto* row = reinterpret_cast<const std::uint16_t*>(d.data + static_cast<std::size_t>(v) * d.stride);
    float* dst = disparity_px_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(d.width);
    for (int u = 0; u < d.width; ++u) dst[u] = static_cast<float>(row[u]) * inv;
  }
  DisparityView view;
  view.pixels = disparity_px_.data();
  view.stride = static_cast<std::size_t>(d.width);
  view.width = static_cast<std::uint32_t>(d.width);
  view.height = static_cast<std::uint32_t>(d.height);
  out->on_device = true;
  out->status = accel_->process_disparity(view, ports_.reproject, sensor_to_robot_);
  if (out->status == Status::kInvalidArgument && !accel_->usable()) {
    out->fell_back = true;
    *alive = false;
    return nullptr;
  }
  out->frame = &accel_->frame();
  return nullptr;
}

// The two-step path (a compute that takes clouds, or the unfused core): disparity -> cloud_.
Status Perception::reproject_to_cloud(const filter::DisparityImage& d, const cloud::ReprojectParams& rp,
                                      StageTimes& times) {
  Timed t(times, RunStage::kCloud);
  if (d.type == filter::DisparityType::kInt16) {
    return cloud::reproject_disparity(static_cast<const std::int16_t*>(d.data), d.stride, d.width, d.height, d.scale,
                                      rp, cloud_);
  }
  return cloud::reproject_disparity(static_cast<const std::uint16_t*>(d.data), d.stride, d.width, d.height, d.scale, rp,
                                    cloud_);
}

// The front end and the core on one frame: touches only the stereo front end, the pipelines, the
// compute and cloud_ (the worker's while it works), and writes *out.
void Perception::core(const hal::StereoFrame& fr, Outcome* out, StageTimes& times) {
  bool alive = accel_alive();  // the control thread switches to the CPU only between frames
  filter::DisparityImage d;    // this frame's disparity: matched here, or the camera's
  const cloud::ReprojectParams* rp = &ports_.reproject;
  if (stereo_front_) {
    bool rectified;
    {
      Timed t(times, RunStage::kRectify);
      rectified = stereo_front_->rectify(fr.left, fr.right);
    }
    if (!rectified) {
      out->failed = FailedStep::kStereo;
      return;
    }
    {
      Timed t(times, RunStage::kDisparity);
      stereo_front_->match();
    }
    d = stereo_front_->disparity_image();
    rp = &stereo_front_->reproject_params();
  } else {
    // The camera model is for the size init saw: another size has no geometry to reproject with.
    if (!stereo::camera_disparity_image(fr.disparity, disparity_scale_, &d) || d.width != frame_width_ ||
        d.height != frame_height_) {
      out->failed = FailedStep::kReprojection;
      return;
    }
    if (alive && !disparity_px_.empty()) {
      if (disparity_to_core(fr, out, &alive) != nullptr) return;
      if (out->frame != nullptr) return;
    }
  }
  const bool fused = pipeline_->config().fuse_filter_voxel;
  if (alive || !fused) {  // through a cloud
    if (reproject_to_cloud(d, *rp, times) != Status::kOk) {
      out->failed = stereo_front_ ? FailedStep::kStereo : FailedStep::kReprojection;
      return;
    }
    if (alive) {
      out->status = accel_->process(cloud_.view(), sensor_to_robot_);
      if (out->status == Status::kInvalidArgument && !accel_->usable()) {
        out->fell_back = true;
      } else {
        out->frame = &accel_->frame();
        return;
      }
    }
    out->status = pipeline_->process(cloud_.view(), sensor_to_robot_, &times);
  } else {
    out->status = pipeline_->process_disparity(d, *rp, sensor_to_robot_, &times);
  }
  out->frame = &pipeline_->frame();
}

// The outcome counted, and mapped with the robot at `pose` (control thread). Null when the frame
// went through, else the step that failed.
const char* Perception::integrate(const Outcome& o, std::int64_t now_ns, double t_s, const Pose2& pose) {
  if (stages_ != nullptr) stages_->add(times_);
  if (o.on_device) ++pc_.disparity_on_device;
  if (o.fell_back) fall_back(t_s);
  switch (o.failed) {
    case FailedStep::kNone: break;
    case FailedStep::kStereo: ++pc_.failed_stereo; return "stereo front end failed";
    case FailedStep::kReprojection: ++pc_.failed_reprojection; return "reprojection failed";
    case FailedStep::kPipeline: ++pc_.failed_pipeline; return "core pipeline: invalid argument";
  }
  const pipeline::CoreFrame* f = o.frame;
  if (f->degraded || o.status == Status::kCapacityExceeded) ++frames_degraded_;
  if (o.status == Status::kInvalidArgument) {
    ++pc_.failed_pipeline;
    return "core pipeline: invalid argument";
  }
  if (stages_ != nullptr) stages_->begin(RunStage::kGrid);
  struct GridEnd {
    StageStats* s;
    ~GridEnd() {
      if (s != nullptr) s->end(RunStage::kGrid);
    }
  } grid_end{stages_};
  const float dt = have_integrated_ ? static_cast<float>(now_ns - last_integrate_ns_) * 1e-9f : 0.f;
  if (grid_->integrate(f->obstacle_points.view(), f->floor_points.view(), pose, sensor_to_robot_.t.x(),
                       sensor_to_robot_.t.y(), dt) != Status::kOk) {
    ++pc_.failed_integrate;
    return "map integrate failed";
  }
  have_integrated_ = true;
  last_integrate_ns_ = now_ns;
  last_core_ = f;
  if (!grid_->last_change().empty()) {
    map_dirty_ = true;
    ++map_version_;
    if (grid_->to_states(&states_) != Status::kOk) {
      ++pc_.failed_integrate;
      return "map states failed";
    }
  }
  return nullptr;
}

}  // namespace stereonav::app
