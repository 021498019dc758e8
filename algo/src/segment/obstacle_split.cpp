#include "stereonav/algo/segment/obstacle_split.h"

namespace stereonav::segment {

ConfigError validate(const ObstacleConfig& c) {
  if (!(c.min_obstacle_height_m >= 0.0f) || !(c.min_obstacle_height_m < 10.0f)) return "min_obstacle_height_m";
  if (!(c.ceiling_m > c.min_obstacle_height_m) || !(c.ceiling_m < 1000.0f)) return "ceiling_m";
  return nullptr;
}

Status split_obstacles(cloud::CloudView voxels, const FloorFit& floor, const std::uint8_t* inlier_mask,
                       const ObstacleConfig& c, cloud::PointCloud& floor_out, cloud::PointCloud& obstacles_out,
                       SplitStats& stats) {
  stats = SplitStats{};
  floor_out.clear();
  obstacles_out.clear();
  if (floor_out.capacity() < voxels.size || obstacles_out.capacity() < voxels.size) {
    return Status::kCapacityExceeded;
  }
  const cloud::Plane plane = floor.found ? floor.plane : cloud::Plane{};  // default plane: z = 0
  for (std::size_t i = 0; i < voxels.size; ++i) {
    const float x = voxels.x[i], y = voxels.y[i], z = voxels.z[i];
    if (floor.found && inlier_mask[i] != 0) {
      floor_out.push_back(x, y, z);
      continue;
    }
    const float h = plane.n.x() * x + plane.n.y() * y + plane.n.z() * z + plane.d;
    if (h >= c.min_obstacle_height_m && h <= c.ceiling_m) {
      obstacles_out.push_back(x, y, z);
    } else {
      ++stats.ignored_points;
    }
  }
  stats.floor_points = static_cast<std::uint32_t>(floor_out.size());
  stats.obstacle_points = static_cast<std::uint32_t>(obstacles_out.size());
  return Status::kOk;
}

}  // namespace stereonav::segment
