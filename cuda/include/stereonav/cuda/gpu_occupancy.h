// The occupancy grid update (eq. 9: obstacle hits, free evidence along the rays, decay) on a CUDA
// GPU, with the evidence of stereonav::map::OccupancyGrid cell for cell. Host-only header.
// Fixed maps only for now (a rolling window or a loaded prior: not ready(), use the CPU grid).
// All device and pinned memory is allocated in the constructor; integrate() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/algo/map/occupancy_grid.h"

namespace stereonav::cuda {

class GpuOccupancy {
 public:
  // Room for up to `max_points` obstacle and `max_points` floor points per frame.
  GpuOccupancy(const map::OccupancyConfig& c, std::size_t max_points);
  ~GpuOccupancy();
  GpuOccupancy(const GpuOccupancy&) = delete;
  GpuOccupancy& operator=(const GpuOccupancy&) = delete;

  bool ready() const;
  const std::string& error() const;
  const map::GridGeometry& geometry() const;

  // As OccupancyGrid::integrate: the same evidence afterwards. In the stats, rays_cast counts every
  // ray walked (the GPU does not share rays: rays_shared stays 0); the other counts match.
  // kCapacityExceeded when a view has more than max_points points (nothing changes).
  Status integrate(CloudView obstacles_robot, CloudView floor_robot, const map::Pose2& robot_in_map,
                   float sensor_x_m, float sensor_y_m, float dt_s, map::UpdateStats* stats = nullptr);
  const map::ChangeSummary& last_change() const;

  // Copies the evidence (row-major, geometry()) into `out`, which must hold cell_count() cells.
  Status download(map::Grid<std::int8_t>* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::cuda
