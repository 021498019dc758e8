// The fused pass from a rectified disparity image to voxels: reprojection (eq. 1-2, with the depth
// model and discontinuity test of reproject.h), sensor → robot transform, range, passthrough and
// the voxel hash, in one read of the disparity and with no intermediate cloud. At 1280×720 that is
// 1.8 MB of 16-bit disparity read once instead of an 11 MB cloud written and read back.
// The per-pixel and per-point code is the two-step path's (reproject_pixel, prepare_point), fed in
// the same blocks in the same order, so the voxels are bit-identical to reproject_disparity
// followed by filter_and_voxelize.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/algo/filter/point_filter.h"
#include "stereonav/algo/filter/voxel_grid.h"

namespace stereonav::filter {

enum class DisparityType : std::uint8_t {
  kFloat32,  // pixels; NaN or <= min_disparity: no match
  kInt16,    // value / scale pixels (OpenCV StereoBM/SGBM: CV_16S, scale 16, negative: no match)
  kUint16,   // value / scale pixels (cameras' Disparity16, a 16-bit PNG; 0: no match)
};

struct DisparityImage {
  const void* data = nullptr;
  DisparityType type = DisparityType::kUint16;
  std::size_t stride = 0;  // elements between row starts (>= width)
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  float scale = 1.f;  // fixed-point units per pixel (> 0); not used for kFloat32
};

// Writes the voxel centroids (robot frame) to `out` (capacity >= the grid's max_voxels).
// kCapacityExceeded: the frame is degraded (voxel_stats); kInvalidArgument: unusable parameters,
// an empty or null image, a stride below the width, a scale not > 0, or more than
// VoxelGrid::kMaxFramePoints pixels (out empty, stats zero). filter_stats count pixels as the
// two-step path counts its organized cloud's points; `reproject_stats` (optional) as
// reproject_disparity's. Never allocates.
Status disparity_to_voxels(const DisparityImage& d, const cloud::ReprojectParams& reproject,
                           const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c, VoxelGrid& grid,
                           cloud::PointCloud& out, FilterStats& filter_stats, VoxelStats& voxel_stats,
                           cloud::ReprojectStats* reproject_stats = nullptr);

}  // namespace stereonav::filter
