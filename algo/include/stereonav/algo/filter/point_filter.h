// Per-point filtering: sensor → robot frame, NaN/Inf and range limits, passthrough (eq. 6).
// The per-element math (point_filter_kernel.h) is shared with the fused voxel pass and cuda/.
#pragma once

#include <cstdint>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/filter/point_filter_kernel.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::filter {

struct FilterConfig {
  float min_range_m = 0.1f;   // distance from the sensor origin, input frame; nearer is dropped
  float max_range_m = 20.0f;  // farther is dropped (stereo depth is noise there)
  bool passthrough = true;    // needs a known camera height (robot z = 0 on the floor)
  float ceiling_m = 1.2f;     // drop points higher than this above the floor (robot z)
  float floor_tolerance_m = 0.15f;  // drop points lower than this below the floor
};

// The first invalid field (`.field`); false when the config is usable.
ConfigError validate(const FilterConfig& c);

struct FilterStats {
  std::uint64_t points_in = 0;     // points offered
  std::uint64_t points_valid = 0;  // finite and within the range limits
  std::uint64_t points_kept = 0;   // valid and inside the passthrough band
};

// PointFilterKernel (the per-point math, shared with cuda/) is in point_filter_kernel.h.

// Unfused filter: writes the kept points, in the robot frame, to `out`. Points beyond out's
// capacity are refused and counted (kCapacityExceeded), never silently dropped.
Status filter_points(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c,
                     cloud::PointCloud& out, FilterStats& stats);

}  // namespace stereonav::filter
