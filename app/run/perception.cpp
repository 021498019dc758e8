// One frame -> cloud -> core pipeline -> occupancy grid (see perception.h).
#include "run/perception.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "run/run_state.h"
#include "run/setup.h"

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
  ports_.reproject.filter = depth_filter(cfg);
  cloud::ReprojectParams used = ports_.reproject;  // what the reprojection of this camera's frames runs with
  if (info.kind == hal::FrameKind::kStereoPair) {
    if (!ports.has_calibration) throw ConfigFileError("camera: " + info.description + " sends stereo pairs but the board has no calibration");
    if (info.format != hal::PixelFormat::kMono8) throw ConfigFileError("camera: stereo pairs must be Mono8");
    left_.allocate(info.width, info.height, hal::PixelFormat::kMono8);
    right_.allocate(info.width, info.height, hal::PixelFormat::kMono8);
    frame_.left = left_.view();
    frame_.right = right_.view();
    stereo::StereoPipelineConfig sc = stereo_front_config(ports.stereo, cfg);
    sc.depth_filter = ports_.reproject.filter;
    stereo_front_ = std::make_unique<stereo::StereoPipeline>();
    stereo_front_->init(ports.calibration, sc, nullptr);
    cloud_.reserve_at_init(stereo_front_->points_capacity());
    used = stereo_front_->reproject_params();
  } else if (info.kind == hal::FrameKind::kDisparity) {
    disparity_.allocate(info.width, info.height, hal::PixelFormat::kDisparity16);
    frame_.disparity = disparity_.view();
    disparity_scale_ = static_cast<float>(info.disparity_scale);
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

bool Perception::process_frame(std::int64_t now_ns, double t_s, const Pose2& pose) {
  ++pc_.frames;
  if (frame_.timestamp_ns - now_ns > future_tolerance_ns_) {
    ++pc_.future_stamps;
    failed(now_ns, t_s, "stamped in the future");
    return false;
  }
  if (const char* what = perceive(now_ns, t_s, pose)) {
    failed(now_ns, t_s, what);
    return false;
  }
  have_frame_ = true;
  frame_stamp_ns_ = frame_.timestamp_ns;
  frame_seq_ = frame_.sequence;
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

void Perception::failed(std::int64_t now_ns, double t_s, const char* what) {
  ++pc_.failed;
  if (!failing_) {
    failing_ = true;
    failed_in_run_ = 0;
    failing_logged_ = now_ns >= next_failure_log_ns_;
    if (failing_logged_) {
      next_failure_log_ns_ = now_ns + 1000000000;
      std::snprintf(text_, sizeof text_,
                    "perception: frame %llu not used (%s) at t=%.2fs: held on the last perceived frame (counts: counters line)",
                    static_cast<unsigned long long>(frame_.sequence), what, t_s);
      log_line(text_);
    }
  }
  ++failed_in_run_;
}

void Perception::fall_back(double t_s) {
  // The device is gone for good (a CUDA fault): the CPU pipeline, sized at init, takes this frame
  // and every later one. The gate held nothing stale meanwhile: this frame is redone.
  on_cpu_fallback_ = true;
  ++pc_.compute_fallbacks;
  std::snprintf(text_, sizeof text_, "compute: the GPU pipeline failed (%s) at t=%.2fs: falling back to the CPU pipeline",
                accel_->error(), t_s);
  log_line(text_);
}

// A disparity frame to the compute's disparity entry (pixels converted into the buffer sized at
// init). Null when it went through (*out set), else the failed step; *out null: the CPU redoes it.
const char* Perception::disparity_to_core(const pipeline::CoreFrame** out, Status* s, double t_s) {
  const hal::ImageView& d = frame_.disparity;
  const std::size_t n = static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height);
  if (d.width <= 0 || d.height <= 0 || n > disparity_px_.size() || d.stride % 2 != 0) {
    ++pc_.failed_reprojection;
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
  ++pc_.disparity_on_device;
  *s = accel_->process_disparity(view, ports_.reproject, sensor_to_robot_);
  if (*s == Status::kInvalidArgument && !accel_->usable()) {
    fall_back(t_s);
    return nullptr;
  }
  *out = &accel_->frame();
  return nullptr;
}

// Returns nullptr when the frame went through, else the step that failed (counted here).
const char* Perception::perceive(std::int64_t now_ns, double t_s, const Pose2& pose) {
  Status s = Status::kOk;
  const pipeline::CoreFrame* f = nullptr;
  if (stereo_front_) {
    if (stereo_front_->process(frame_, cloud_) != Status::kOk) {
      ++pc_.failed_stereo;
      return "stereo front end failed";
    }
  } else if (accel_alive() && !disparity_px_.empty()) {
    if (const char* what = disparity_to_core(&f, &s, t_s)) return what;
  }
  if (f == nullptr && stereo_front_ == nullptr) {  // the CPU reprojects: the one path of stereo's
    if (stereo::reproject_camera_disparity(frame_.disparity, disparity_scale_, ports_.reproject, cloud_) != Status::kOk) {
      ++pc_.failed_reprojection;
      return "reprojection failed";
    }
  }
  if (f == nullptr && accel_alive()) {
    s = accel_->process(cloud_.view(), sensor_to_robot_);
    if (s == Status::kInvalidArgument && !accel_->usable()) {
      fall_back(t_s);
    } else {
      f = &accel_->frame();
    }
  }
  if (f == nullptr) {
    s = pipeline_->process(cloud_.view(), sensor_to_robot_);
    f = &pipeline_->frame();
  }
  if (f->degraded || s == Status::kCapacityExceeded) ++frames_degraded_;
  if (s == Status::kInvalidArgument) {
    ++pc_.failed_pipeline;
    return "core pipeline: invalid argument";
  }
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
