// Per-point filtering: sensor → robot frame, NaN/Inf and range limits, passthrough (eq. 6).
// The per-element math is inline and free of library calls so the fused voxel pass and a GPU
// kernel can share it.
#pragma once

#include <cstdint>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav {

struct FilterConfig {
  float min_range_m = 0.1f;   // distance from the sensor origin, input frame; nearer is dropped
  float max_range_m = 20.0f;  // farther is dropped (stereo depth is noise there)
  bool passthrough = true;    // needs a known camera height (robot z = 0 on the floor)
  float ceiling_m = 1.2f;     // drop points higher than this above the floor (robot z)
  float floor_tolerance_m = 0.15f;  // drop points lower than this below the floor
};

// Returns the name of the first invalid field, or nullptr when the config is usable.
const char* validate(const FilterConfig& c);

struct FilterStats {
  std::uint64_t points_in = 0;     // points offered
  std::uint64_t points_valid = 0;  // finite and within the range limits
  std::uint64_t points_kept = 0;   // valid and inside the passthrough band
};

// Precomputed constants for the per-point test; build once per frame (cheap).
struct PointFilterKernel {
  float r[9];  // row-major rotation sensor → robot
  float t[3];  // metres
  float min_r2, max_r2;
  float z_min, z_max;  // passthrough band in robot z; ±inf when passthrough is off

  static PointFilterKernel make(const RigidTransform& T, const FilterConfig& c);

  // Valid: finite and within range. NaN and Inf fail the comparisons, and so do
  // coordinates whose square overflows (e.g. 1e30), so one test covers them all.
  bool valid(float x, float y, float z) const {
    const float r2 = x * x + y * y + z * z;
    return r2 >= min_r2 && r2 <= max_r2;
  }
  void to_robot(float x, float y, float z, float& ox, float& oy, float& oz) const {
    ox = r[0] * x + r[1] * y + r[2] * z + t[0];
    oy = r[3] * x + r[4] * y + r[5] * z + t[1];
    oz = r[6] * x + r[7] * y + r[8] * z + t[2];
  }
  bool in_band(float robot_z) const { return robot_z >= z_min && robot_z <= z_max; }
};

// Unfused filter: writes the kept points, in the robot frame, to `out`. Points beyond out's
// capacity are refused and counted (kCapacityExceeded), never silently dropped.
Status filter_points(CloudView in, const RigidTransform& sensor_to_robot, const FilterConfig& c,
                     PointCloud& out, FilterStats& stats);

}  // namespace stereonav
