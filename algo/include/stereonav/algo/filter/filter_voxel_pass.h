// The fused pass: sensor → robot transform, NaN/range, passthrough and voxel accumulation in one
// read of the input. The input cloud is the largest thing in the loop (11 MB at 1280×720), so
// reading it once is what makes the filter fast.
#pragma once

#include "stereonav/algo/filter/point_filter.h"
#include "stereonav/algo/filter/voxel_grid.h"

namespace stereonav::filter {

// Writes voxel centroids (robot frame) to `out`. kCapacityExceeded: the frame is degraded
// (see voxel_stats); kInvalidArgument: the filter config is unusable or the frame has more than
// VoxelGrid::kMaxFramePoints points.
Status filter_and_voxelize(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c,
                           VoxelGrid& grid, cloud::PointCloud& out, FilterStats& filter_stats,
                           VoxelStats& voxel_stats);

}  // namespace stereonav::filter
