// Obstacle extraction: voxels that are not floor inliers and stand between min_obstacle_height
// and the ceiling above the floor are obstacles; floor inliers are kept as free-space evidence.
#pragma once

#include <cstdint>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/segment/ransac_plane.h"

namespace stereonav::segment {

struct ObstacleConfig {
  float min_obstacle_height_m = 0.05f;  // lower bumps are driven over
  float ceiling_m = 1.2f;               // higher points pass over the robot
};

ConfigError validate(const ObstacleConfig& c);

struct SplitStats {
  std::uint32_t floor_points = 0;
  std::uint32_t obstacle_points = 0;
  // Neither: below min_obstacle_height (near, or below, the floor but not an inlier) or above the
  // ceiling; with no floor found, every point below min_obstacle_height too.
  std::uint32_t ignored_points = 0;
};

// Height above the floor is the distance to the fitted plane when there is one, else robot z
// (the floor the extrinsics predict). Outputs must each hold as many points as `voxels`.
Status split_obstacles(cloud::CloudView voxels, const FloorFit& floor, const std::uint8_t* inlier_mask,
                       const ObstacleConfig& c, cloud::PointCloud& floor_out, cloud::PointCloud& obstacles_out,
                       SplitStats& stats);

}  // namespace stereonav::segment
