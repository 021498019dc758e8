// Simulated stereo camera on simulated time.
#include "stereonav/sim/sim_camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>

#include "stereonav/sim/realtime_mark.h"

namespace stereonav::sim {

SimCamera::SimCamera(const SimCameraConfig& c, const World& world, const SimRobot& robot, const hal::Clock& clock)
    : config_(c), world_(world), robot_(robot), clock_(clock), scene_(new Scene), dropout_logged_(c.dropouts_s.size(), 0) {
  robot_from_optical_ = cloud::optical_to_robot(c.extrinsics);
  const Scenario& sc = world.scenario();
  watch_.assign(world.id_count(), 0);
  for (std::size_t k = 0; k < sc.boxes.size(); ++k) watch_[k] = sc.boxes[k].appear_s > 0.0 ? 1 : 0;
  for (std::size_t k = 0; k < sc.movers.size(); ++k) watch_[sc.boxes.size() + k] = 1;
  for (std::uint8_t w : watch_) watched_ += w;
  pixel_counts_.assign(Scene::kMaxBoxes, 0);
}

void SimCamera::find_shown(const Eigen::Isometry3f& world_from_optical) {
  shown_count_ = 0;
  if (watched_ == 0) return;
  const std::uint32_t step = std::max<std::uint32_t>(1, config_.camera.width / 80);
  renderer_.count_box_pixels(*scene_, world_from_optical, step, visibility_range_m_, pixel_counts_.data());
  const std::size_t movers_from = world_.scenario().boxes.size();
  for (std::size_t k = 0; k < scene_->box_count && k < world_.box_count() && shown_count_ < kMaxShown; ++k) {
    const std::uint32_t id = world_.box_id(k);
    if (!watch_[id] || pixel_counts_[k] < kMinSamples) continue;
    const Box& b = world_.boxes()[k].box;
    shown_list_[shown_count_++] = ShownBox{id, id >= movers_from, b.min_m.x(), b.min_m.y(), b.max_m.x(), b.max_m.y()};
  }
}

bool SimCamera::open(std::string* error) {
  const PinholeCamera& cam = config_.camera;
  if (cam.width < 16 || cam.height < 16 || !(cam.fx > 0.f) || !(cam.fy > 0.f) || !(cam.baseline_m > 0.f)) {
    if (error) *error = "sim camera: size below 16x16 or fx, fy, baseline not positive";
    return false;
  }
  if (!(config_.fps > 0.0) || !(config_.fps <= 1000.0)) {
    if (error) *error = "sim camera: fps must be in (0, 1000]";
    return false;
  }
  renderer_.init(cam);
  renderer_.set_sensor(config_.sensor);
  if (config_.pair_mode) renderer_.start_worker();  // the eyes in parallel: a pair costs one view's time
  info_.kind = config_.pair_mode ? hal::FrameKind::kStereoPair : hal::FrameKind::kDisparity;
  info_.width = static_cast<int>(cam.width);
  info_.height = static_cast<int>(cam.height);
  info_.format = config_.pair_mode ? hal::PixelFormat::kMono8 : hal::PixelFormat::kDisparity16;
  info_.rectified = true;
  info_.disparity_scale = config_.disparity_scale;
  info_.nominal_fps = config_.fps;
  info_.description = std::string("sim camera ") + (config_.pair_mode ? "pair" : "disparity") + " " +
                      std::to_string(cam.width) + "x" + std::to_string(cam.height);
  opened_ = true;
  return true;
}

bool SimCamera::start(std::string* error) {
  if (!opened_) {
    if (error) *error = "sim camera: start() before open()";
    return false;
  }
  streaming_ = true;
  next_frame_ns_ = clock_.now_ns();
  return true;
}

bool SimCamera::in_dropout(double t_s) const {
  for (const auto& w : config_.dropouts_s) {
    if (t_s >= w.first && t_s < w.second) return true;
  }
  return false;
}

void SimCamera::fill_scene() {
  Scene& s = *scene_;
  const Scenario& sc = world_.scenario();
  s.floor_z_m = sc.floor_z_m;
  s.has_ceiling = sc.has_ceiling;
  s.ceiling_z_m = sc.ceiling_z_m;
  s.floor_texture_strength = sc.floor_texture_strength;
  s.ceiling_texture_strength = sc.ceiling_texture_strength;
  std::size_t n = 0;
  for (std::size_t k = 0; k < world_.box_count() && n < Scene::kMaxBoxes; ++k) {
    s.boxes[n].box = world_.boxes()[k].box;
    s.boxes[n].texture_seed = world_.boxes()[k].texture_seed;
    s.boxes[n].texture_strength = world_.boxes()[k].texture_strength;
    ++n;
  }
  s.box_count = n;
  s.floor_patch_count = std::min(sc.floor_patches.size(), Scene::kMaxFloorPatches);
  for (std::size_t k = 0; k < s.floor_patch_count; ++k) s.floor_patches[k] = sc.floor_patches[k];
}

hal::FrameStatus SimCamera::grab(hal::StereoFrame& frame, std::int64_t /*timeout_ns*/) {
  const hal::FrameStatus s = grab_frame(frame);
  if (config_.log_dropouts) log_dropout(s, frame);
  return s;
}

void SimCamera::log_dropout(hal::FrameStatus s, const hal::StereoFrame& frame) {
  if (s == hal::FrameStatus::kOk) {
    last_t_s_ = static_cast<double>(frame.timestamp_ns) * 1e-9;
    last_rt_s_ = realtime_s();
    last_seq_ = frame.sequence;
    have_frame_ = true;
    return;
  }
  const double t = static_cast<double>(clock_.now_ns()) * 1e-9;
  for (std::size_t k = 0; k < config_.dropouts_s.size(); ++k) {
    const auto& w = config_.dropouts_s[k];
    if (dropout_logged_[k] == 0 && t >= w.first && t < w.second && have_frame_) {
      dropout_logged_[k] = 1;
      std::printf("sim camera: dropout at t=%.3fs; last frame seq %llu at t=%.3fs realtime=%.6f\n", t,
                  static_cast<unsigned long long>(last_seq_), last_t_s_, last_rt_s_);
    }
  }
}

hal::FrameStatus SimCamera::grab_frame(hal::StereoFrame& frame) {
  const std::int64_t now = clock_.now_ns();
  if (!streaming_ || now < next_frame_ns_) return hal::FrameStatus::kTimeout;  // no frame due yet
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(1e9 / config_.fps));
  while (next_frame_ns_ <= now) next_frame_ns_ += period_ns;
  if (in_dropout(static_cast<double>(now) * 1e-9)) {
    ++counters_.frames_timeout;
    return hal::FrameStatus::kTimeout;
  }
  fill_scene();
  last_pose_ = robot_.pose();
  // world <- robot (planar pose) <- left optical (extrinsics).
  Eigen::Isometry3f world_from_robot = Eigen::Isometry3f::Identity();
  world_from_robot.linear() = Eigen::AngleAxisf(last_pose_.yaw_rad, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  world_from_robot.translation() = Eigen::Vector3f(last_pose_.x_m, last_pose_.y_m, world_.scenario().floor_z_m);
  Eigen::Isometry3f robot_from_optical = Eigen::Isometry3f::Identity();
  robot_from_optical.linear() = robot_from_optical_.R;
  robot_from_optical.translation() = robot_from_optical_.t;
  const Eigen::Isometry3f world_from_optical = world_from_robot * robot_from_optical;
  if (config_.pair_mode) {
    renderer_.render_pair(*scene_, world_from_optical, frame.left, frame.right, sequence_);
  } else {
    renderer_.render_disparity(*scene_, world_from_optical, frame.disparity, config_.disparity_scale);
  }
  find_shown(world_from_optical);
  frame.timestamp_ns = now;
  frame.sequence = sequence_++;
  ++counters_.frames_ok;
  return hal::FrameStatus::kOk;
}

}  // namespace stereonav::sim
