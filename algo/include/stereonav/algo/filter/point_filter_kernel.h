// The per-point math of the filter (eq. 6) and of the fused filter + voxel pass: sensor → robot
// transform, NaN/Inf and range test, passthrough band, voxel index. Shared by the CPU stages and the
// CUDA kernels (cuda/), so it is Eigen-free and library-call-free; PointFilterKernel::make (host
// only) lives in point_filter.cpp.
#pragma once

#include <cstdint>

#include "stereonav/algo/common/hd.h"
#include "stereonav/algo/filter/voxel_key.h"

namespace stereonav::cloud {
struct RigidTransform;
}  // namespace stereonav::cloud

namespace stereonav::filter {

struct FilterConfig;

// Precomputed constants for the per-point test; build once per frame (cheap).
struct PointFilterKernel {
  float r[9];  // row-major rotation sensor → robot
  float t[3];  // metres
  float min_r2, max_r2;
  float z_min, z_max;  // passthrough band in robot z; ±inf when passthrough is off

  static PointFilterKernel make(const cloud::RigidTransform& T, const FilterConfig& c);

  // Valid: finite and within range. NaN and Inf fail the comparisons, and so do
  // coordinates whose square overflows (e.g. 1e30), so one test covers them all.
  STEREONAV_HD bool valid(float x, float y, float z) const {
    const float r2 = x * x + y * y + z * z;
    return r2 >= min_r2 && r2 <= max_r2;
  }
  STEREONAV_HD void to_robot(float x, float y, float z, float& ox, float& oy, float& oz) const {
    ox = r[0] * x + r[1] * y + r[2] * z + t[0];
    oy = r[3] * x + r[4] * y + r[5] * z + t[1];
    oz = r[6] * x + r[7] * y + r[8] * z + t[2];
  }
  STEREONAV_HD bool in_band(float robot_z) const { return robot_z >= z_min && robot_z <= z_max; }
};

// One input point through the fused pass: robot-frame position, voxel index and the three tests.
struct PreparedPoint {
  float x, y, z;             // robot frame, metres (computed for every point, used only when kept)
  std::int32_t ix, iy, iz;   // voxel index; 0 when the point cannot be converted
  bool valid;                // finite and within the range limits
  bool kept;                 // valid and inside the passthrough band
  bool in_key;               // its voxel index fits the key (always true unless kCheckKeyRange)
};

// kCheckKeyRange: whether a valid point can fall outside the 21-bit voxel key (only with extreme
// translations or tiny leaves); when it cannot, the six range tests are skipped. Bitwise & (not
// &&) keeps the CPU loop free of branches, so it vectorises.
template <bool kCheckKeyRange>
STEREONAV_HD inline PreparedPoint prepare_point(const PointFilterKernel& k, float inv_leaf, float x, float y,
                                                float z) {
  const float r2 = x * x + y * y + z * z;
  const bool ok = (r2 >= k.min_r2) & (r2 <= k.max_r2);
  const float rx = k.r[0] * x + k.r[1] * y + k.r[2] * z + k.t[0];
  const float ry = k.r[3] * x + k.r[4] * y + k.r[5] * z + k.t[1];
  const float rz = k.r[6] * x + k.r[7] * y + k.r[8] * z + k.t[2];
  const bool keep = ok & (rz >= k.z_min) & (rz <= k.z_max);
  const float fx = rx * inv_leaf, fy = ry * inv_leaf, fz = rz * inv_leaf;
  const bool in_key = !kCheckKeyRange || voxel_key::in_key_range(fx, fy, fz);
  // Zero the lanes that cannot be converted (NaN, huge) so no float→int conversion overflows.
  const bool convertible = kCheckKeyRange ? in_key : ok;
  PreparedPoint p;
  p.x = rx;
  p.y = ry;
  p.z = rz;
  p.ix = voxel_key::floor_to_int(convertible ? fx : 0.0f);
  p.iy = voxel_key::floor_to_int(convertible ? fy : 0.0f);
  p.iz = voxel_key::floor_to_int(convertible ? fz : 0.0f);
  p.valid = ok;
  p.kept = keep;
  p.in_key = in_key;
  return p;
}

}  // namespace stereonav::filter
