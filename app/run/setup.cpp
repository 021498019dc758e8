// Board + run config -> stage configs, each validated (see setup.h).
#include "run/setup.h"

#include <cmath>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"

namespace stereonav::app {

namespace {

// The GPU pipeline (compute: cuda) behind the loop's CoreCompute port; its disparity entry where
// the build reprojects on the GPU (the stub does not: the loop then reprojects on the CPU).
class GpuCompute final : public CoreCompute {
 public:
  explicit GpuCompute(std::unique_ptr<cuda::GpuPipeline> p) : p_(std::move(p)) {}
  Status process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot) override { return p_->process(in, sensor_to_robot); }
  bool takes_disparity() const override { return cuda::GpuPipeline::reprojection_on_gpu(); }
  Status process_disparity(const DisparityView& d, const cloud::ReprojectParams& params,
                           const cloud::RigidTransform& sensor_to_robot) override {
    return p_->process_disparity(d.pixels, d.stride, d.width, d.height, params, sensor_to_robot);
  }
  const pipeline::CoreFrame& frame() const override { return p_->frame(); }
  bool usable() const override { return p_->ready(); }
  const char* error() const override { return p_->error().c_str(); }

 private:
  std::unique_ptr<cuda::GpuPipeline> p_;
};

}  // namespace

MotionLimits motion_limits(const BoardConfig& board, const RunConfig& cfg) {
  MotionLimits m;
  m.v_max_mps = cfg.v_max_mps > 0.0 ? cfg.v_max_mps : board.v_max_mps;
  m.omega_max_radps = cfg.omega_max_radps > 0.0 ? cfg.omega_max_radps : board.omega_max_radps;
  m.acc_lin_mps2 = cfg.acc_lin_mps2 > 0.0 ? cfg.acc_lin_mps2 : board.acc_lin_mps2;
  m.acc_ang_radps2 = cfg.acc_ang_radps2 > 0.0 ? cfg.acc_ang_radps2 : board.acc_ang_radps2;
  return m;
}

std::int64_t period_ns(const RunConfig& cfg) { return static_cast<std::int64_t>(std::llround(1e9 / cfg.rate_hz)); }

cloud::RigidTransform camera_to_robot(const BoardConfig& board) {
  cloud::Extrinsics ext;
  ext.height_m = board.camera_height_m;
  ext.pitch_rad = deg_to_rad(board.camera_pitch_deg);
  ext.roll_rad = deg_to_rad(board.camera_roll_deg);
  ext.yaw_rad = deg_to_rad(board.camera_yaw_deg);
  ext.x_m = board.camera_x_m;
  ext.y_m = board.camera_y_m;
  return cloud::optical_to_robot(ext);
}

pipeline::CoreConfig core_config(const BoardConfig& board, std::size_t max_input_points) {
  pipeline::CoreConfig core;
  core.filter.max_range_m = 12.f;
  core.obstacle.ceiling_m = board.robot_height_m + 0.2f;
  core.filter.ceiling_m = core.obstacle.ceiling_m;
  core.max_input_points = max_input_points;
  if (const ::stereonav::ConfigError e = validate(core)) {
    throw ConfigFileError(std::string("core pipeline settings: ") + e.section + "." + e.field);
  }
  return core;
}

map::OccupancyConfig occupancy_config(const RunConfig& cfg, const MapExtent& fallback, const map::StateGrid* prior) {
  map::OccupancyConfig occ;
  if (prior != nullptr) {
    const map::GridGeometry& g = prior->geometry();
    occ.resolution_m = g.resolution_m;
    occ.width_m = static_cast<float>(g.width) * g.resolution_m;
    occ.height_m = static_cast<float>(g.height) * g.resolution_m;
    occ.origin_x_m = g.origin_x_m;
    occ.origin_y_m = g.origin_y_m;
  } else if (cfg.map_width_m > 0.0) {
    occ.resolution_m = static_cast<float>(cfg.resolution_m);
    occ.width_m = static_cast<float>(cfg.map_width_m);
    occ.height_m = static_cast<float>(cfg.map_height_m);
    occ.origin_x_m = static_cast<float>(cfg.map_origin_x_m);
    occ.origin_y_m = static_cast<float>(cfg.map_origin_y_m);
  } else {
    const float r = static_cast<float>(cfg.resolution_m);
    // Cell edges on multiples of the resolution, so a recorded map of this run lines up next time.
    occ.resolution_m = r;
    occ.origin_x_m = std::floor(fallback.min_x_m / r) * r;
    occ.origin_y_m = std::floor(fallback.min_y_m / r) * r;
    occ.width_m = std::ceil((fallback.max_x_m - occ.origin_x_m) / r) * r;
    occ.height_m = std::ceil((fallback.max_y_m - occ.origin_y_m) / r) * r;
  }
  occ.max_ray_m = 8.f;
  occ.hit = cfg.map_hit;
  occ.miss = cfg.map_miss;
  occ.occupied_above = cfg.map_occupied_above;
  occ.free_below = cfg.map_free_below;
  occ.stale_radius_m = static_cast<float>(cfg.map_stale_radius_m);
  occ.min_support = cfg.min_support;
  if (const char* f = map::validate(occ).field) throw ConfigFileError(std::string("map: invalid occupancy setting ") + f);
  return occ;
}

plan::NavigatorConfig navigator_config(const BoardConfig& board, const RunConfig& cfg, const MotionLimits& lim,
                                       double period_s, std::size_t map_cells) {
  plan::NavigatorConfig nc;
  nc.inflation.robot_radius_m = board.robot_radius_m;
  nc.inflation.drift_margin_m = static_cast<float>(cfg.drift_margin_m);
  nc.inflation.min_passage_width_m = static_cast<float>(cfg.min_passage_width_m);
  nc.inflation.inflation_m = static_cast<float>(cfg.inflation_m);
  nc.inflation.allow_unknown = cfg.allow_unknown;
  nc.inflation.unknown_shadow_m = static_cast<float>(cfg.unknown_shadow_m);
  nc.teb.robot_radius_m = board.robot_radius_m;
  nc.teb.collision_margin_m = static_cast<float>(cfg.collision_margin_m);
  nc.teb.v_max_mps = static_cast<float>(lim.v_max_mps);
  nc.teb.omega_max_radps = static_cast<float>(lim.omega_max_radps);
  nc.teb.acc_lin_mps2 = static_cast<float>(lim.acc_lin_mps2);
  nc.teb.acc_ang_radps2 = static_cast<float>(lim.acc_ang_radps2);
  nc.teb.control_period_s = static_cast<float>(period_s);
  nc.max_path_points = static_cast<std::uint32_t>(map_cells < 16384 ? 16384 : map_cells);
  if (const char* f = plan::validate(nc).field) throw ConfigFileError(std::string("planner: invalid setting ") + f);
  return nc;
}

control::DiffDriveConfig kinematics_config(const BoardConfig& board) {
  control::DiffDriveConfig k;
  k.wheel_radius_m = board.wheel_radius_m;
  k.track_width_m = board.track_m;
  k.gear_ratio = board.gear_ratio;
  k.direction[0] = board.direction_left;
  k.direction[1] = board.direction_right;
  if (const char* f = control::validate(k).field) {
    throw ConfigFileError(std::string("board robot geometry: invalid for the kinematics (") + f + ")");
  }
  return k;
}

control::GateConfig gate_config(const RunConfig& cfg, const MotionLimits& lim, double period_s) {
  control::GateConfig g;
  g.max_frame_age_ms = cfg.max_frame_age_ms;
  g.fresh_frames_to_resume = cfg.resume_frames;
  g.v_max_mps = lim.v_max_mps;
  g.omega_max_radps = lim.omega_max_radps;
  g.a_max_mps2 = lim.acc_lin_mps2;
  g.alpha_max_radps2 = lim.acc_ang_radps2;
  g.max_dt_ms = 2000.0 * period_s;
  if (const char* f = control::validate(g).field) {
    throw ConfigFileError(std::string("control: invalid limits for the safety gate (") + f + ")");
  }
  return g;
}

std::unique_ptr<CoreCompute> make_gpu_compute(const pipeline::CoreConfig& core, std::size_t max_input_points, std::string* why) {
  if (!cuda::available(why)) return nullptr;
  auto p = std::make_unique<cuda::GpuPipeline>(core, max_input_points);
  if (!p->ready()) {
    *why = p->error();
    return nullptr;
  }
  return std::make_unique<GpuCompute>(std::move(p));
}

}  // namespace stereonav::app
