// The simulated stereo camera: a hal::StereoCamera that renders the simulated world from the
// simulated robot's pose with StereoRenderer, on SIMULATED time (the injected clock). Pair mode
// delivers textured rectified Mono8 left/right images through a real module's sensor model (noise,
// gain difference between the eyes; the real stereo matching runs on them); disparity mode
// delivers the exact kDisparity16 image ("ideal depth", fast). Frames come at `fps` of clock time;
// grab() between frames, or inside a scripted dropout window, answers kTimeout at once (the
// simulated clock only moves between control cycles, so waiting would not help).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/hal/camera.h"
#include "stereonav/hal/clock.h"
#include "stereonav/sim/sim_robot.h"
#include "stereonav/sim/sim_world.h"
#include "stereonav/sim/stereo_renderer.h"

namespace stereonav::sim {

// The sensor of the module the pair camera mimics (docs/simulator.md): an 8-bit global-shutter
// pair (Sony ICX424-class, as in a Point Grey Bumblebee2): 1.5 DN read noise, 40 e-/DN (shot
// noise ~1.8 DN at mid grey), the right eye 4 % brighter with a 3 DN higher black level.
inline SensorModel module_sensor() {
  return SensorModel{/*read_noise_dn=*/1.5f, /*electrons_per_dn=*/40.f, /*right_gain=*/1.04f, /*right_offset_dn=*/3.f,
                     /*seed=*/1};
}

struct SimCameraConfig {
  PinholeCamera camera{320, 240, 160.f, 160.f, 159.5f, 119.5f, 0.12f};
  cloud::Extrinsics extrinsics{0.5f, deg_to_rad(15.f)};  // camera on the robot
  bool pair_mode = false;   // false: disparity mode
  SensorModel sensor = module_sensor();  // pair mode's sensor; frame k's noise is frame k's alone
  double fps = 10.0;        // of the injected clock's time
  float disparity_scale = 16.f;
  // Windows [from, to) in clock seconds in which nothing is delivered (scripted dropouts).
  std::vector<std::pair<double, double>> dropouts_s;
  // On a real bus (HIL): print, once per dropout window, the last frame delivered before it with
  // the CLOCK_REALTIME of that grab (into the line buffer stdout got at init: no allocation).
  bool log_dropouts = false;
};

// A box the last frame shows (summary.json `reaction`): of the boxes that appear during the run
// (add_box events) and the moving boxes, those at least kMinSamples of an 80-column lattice of
// left pixels see within the visibility range.
struct ShownBox {
  std::uint32_t box_id = 0;           // World::box_id
  bool moving = false;
  float min_x_m = 0.f, min_y_m = 0.f, max_x_m = 0.f, max_y_m = 0.f;  // its footprint then (world)
};

class SimCamera final : public hal::StereoCamera {
 public:
  SimCamera(const SimCameraConfig& c, const World& world, const SimRobot& robot, const hal::Clock& clock);

  bool open(std::string* error) override;
  const hal::CameraInfo& info() const override { return info_; }
  bool start(std::string* error) override;
  void stop() override { streaming_ = false; }
  hal::FrameStatus grab(hal::StereoFrame& frame, std::int64_t timeout_ns) override;
  hal::CameraCounters counters() const override { return counters_; }

  // The pose the last frame was rendered from (robot, world frame), for tests.
  const Pose2& last_pose() const { return last_pose_; }

  static constexpr std::uint32_t kMinSamples = 3;
  static constexpr std::size_t kMaxShown = 32;
  // Shown boxes count pixels nearer than this (optical depth): the range perception keeps.
  void set_visibility_range(float max_depth_m) { visibility_range_m_ = max_depth_m; }
  // The watched boxes the last delivered frame shows (at most kMaxShown). Never allocates.
  const ShownBox* shown() const { return shown_list_; }
  std::size_t shown_count() const { return shown_count_; }

 private:
  hal::FrameStatus grab_frame(hal::StereoFrame& frame);
  void log_dropout(hal::FrameStatus s, const hal::StereoFrame& frame);
  void fill_scene();
  bool in_dropout(double t_s) const;
  void find_shown(const Eigen::Isometry3f& world_from_optical);

  SimCameraConfig config_;
  const World& world_;
  const SimRobot& robot_;
  const hal::Clock& clock_;
  hal::CameraInfo info_;
  StereoRenderer renderer_;
  std::unique_ptr<Scene> scene_;  // large (kMaxBoxes): on the heap, once
  cloud::RigidTransform robot_from_optical_;
  bool opened_ = false, streaming_ = false;
  std::int64_t next_frame_ns_ = 0;
  std::uint64_t sequence_ = 0;
  hal::CameraCounters counters_;
  Pose2 last_pose_;
  // log_dropouts: which windows were logged, and the last frame delivered.
  std::vector<std::uint8_t> dropout_logged_;
  bool have_frame_ = false;
  double last_t_s_ = 0.0, last_rt_s_ = 0.0;
  std::uint64_t last_seq_ = 0;
  // Shown boxes: per box id 1 when watched (appears during the run, or moves); the last frame's.
  std::vector<std::uint8_t> watch_;
  std::size_t watched_ = 0;
  std::vector<std::uint32_t> pixel_counts_;
  float visibility_range_m_ = 5.f;
  ShownBox shown_list_[kMaxShown];
  std::size_t shown_count_ = 0;
};

}  // namespace stereonav::sim
