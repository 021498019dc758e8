// Setup of a run: the board and the run config -> each stage's config (camera extrinsics, the core
// pipeline, the occupancy map, the navigator, the kinematics, the safety gate), validated here so
// that a bad combination is refused at init naming what is wrong (ConfigFileError); the CPU/GPU
// choice of the core pipeline; loading a recorded map.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "run/config.h"
#include "run/loop.h"
#include "stereonav/algo/control/diff_drive_kinematics.h"
#include "stereonav/algo/control/setpoint_gate.h"
#include "stereonav/algo/map/occupancy_grid.h"
#include "stereonav/algo/plan/navigator.h"

namespace stereonav::app {

// Speed and acceleration limits: the run config's where it sets one (> 0), else the board's.
struct MotionLimits {
  double v_max_mps = 0.0, omega_max_radps = 0.0, acc_lin_mps2 = 0.0, acc_ang_radps2 = 0.0;
};
MotionLimits motion_limits(const BoardConfig& board, const RunConfig& cfg);

// The control period from control.rate_hz.
std::int64_t period_ns(const RunConfig& cfg);

cloud::RigidTransform camera_to_robot(const BoardConfig& board);
pipeline::CoreConfig core_config(const BoardConfig& board, std::size_t max_input_points);
// The map's extent when neither a recorded map nor the config gives one.
struct MapExtent {
  float min_x_m = -20.f, min_y_m = -20.f, max_x_m = 20.f, max_y_m = 20.f;
};
// A recorded map's geometry (prior non-null), the config's extent, or `fallback` on cell edges.
map::OccupancyConfig occupancy_config(const RunConfig& cfg, const MapExtent& fallback, const map::StateGrid* prior);
plan::NavigatorConfig navigator_config(const BoardConfig& board, const RunConfig& cfg, const MotionLimits& lim,
                                       double period_s, std::size_t map_cells);
control::DiffDriveConfig kinematics_config(const BoardConfig& board);
control::GateConfig gate_config(const RunConfig& cfg, const MotionLimits& lim, double period_s);

// compute: cuda -> the GPU pipeline when a device is usable, else null and *why says why.
std::unique_ptr<CoreCompute> make_gpu_compute(const pipeline::CoreConfig& core, std::size_t max_input_points, std::string* why);

}  // namespace stereonav::app
