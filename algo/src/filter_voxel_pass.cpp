#include "stereonav/algo/filter/filter_voxel_pass.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace stereonav {
namespace {

struct BlockCounts {
  std::uint32_t valid = 0, kept = 0, out_of_range = 0;
};

// Transform, test and index one block. Bitwise & (not &&) keeps the loop free of branches, so it
// vectorises. kCheckKeyRange: whether a valid point can fall outside the 21-bit voxel key (only
// with extreme translations or tiny leaves); when it cannot, the six range tests are skipped.
template <bool kCheckKeyRange>
void prepare_block(const PointFilterKernel& k, float inv_leaf, const float* px, const float* py, const float* pz,
                   std::size_t n, VoxelGrid::Block& blk, BlockCounts& counts) {
  constexpr float kLim = static_cast<float>(VoxelGrid::kKeyBias);
  std::uint32_t valid = 0, kept = 0, oor = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = px[i], y = py[i], z = pz[i];
    const float r2 = x * x + y * y + z * z;
    const bool ok = (r2 >= k.min_r2) & (r2 <= k.max_r2);
    const float rx = k.r[0] * x + k.r[1] * y + k.r[2] * z + k.t[0];
    const float ry = k.r[3] * x + k.r[4] * y + k.r[5] * z + k.t[1];
    const float rz = k.r[6] * x + k.r[7] * y + k.r[8] * z + k.t[2];
    const bool keep = ok & (rz >= k.z_min) & (rz <= k.z_max);
    const float fx = rx * inv_leaf, fy = ry * inv_leaf, fz = rz * inv_leaf;
    const bool in_key =
        !kCheckKeyRange || ((fx > -kLim) & (fx < kLim) & (fy > -kLim) & (fy < kLim) & (fz > -kLim) & (fz < kLim));
    // Zero the lanes that cannot be converted (NaN, huge) so no float→int conversion overflows.
    const bool convertible = kCheckKeyRange ? in_key : ok;
    blk.ix[i] = VoxelGrid::floor_to_int(convertible ? fx : 0.0f);
    blk.iy[i] = VoxelGrid::floor_to_int(convertible ? fy : 0.0f);
    blk.iz[i] = VoxelGrid::floor_to_int(convertible ? fz : 0.0f);
    blk.x[i] = rx;
    blk.y[i] = ry;
    blk.z[i] = rz;
    blk.use[i] = static_cast<std::int32_t>(keep & in_key);
    valid += static_cast<std::uint32_t>(ok);
    kept += static_cast<std::uint32_t>(keep);
    oor += static_cast<std::uint32_t>(keep & !in_key);
  }
  counts = BlockCounts{valid, kept, oor};
}

}  // namespace
Status filter_and_voxelize(CloudView in, const RigidTransform& sensor_to_robot, const FilterConfig& c,
                           VoxelGrid& grid, PointCloud& out, FilterStats& fs, VoxelStats& vs) {
  fs = FilterStats{};
  vs = VoxelStats{};
  out.clear();
  if (validate(c) != nullptr || in.size > VoxelGrid::kMaxFramePoints) return Status::kInvalidArgument;
  const PointFilterKernel k = PointFilterKernel::make(sensor_to_robot, c);
  const float inv_leaf = grid.inverse_leaf();
  // Valid points lie within max_range of the sensor, so within |t| + max_range of the origin:
  // when that (with a voxel of margin) fits the key, no point needs the per-point range test.
  const float reach_m = sensor_to_robot.t.norm() + c.max_range_m;
  const bool always_in_key = (reach_m * inv_leaf + 2.0f) < static_cast<float>(VoxelGrid::kKeyBias);
  grid.begin_frame();
  fs.points_in = in.size;

  VoxelGrid::Block blk;  // 32-bit lanes only in the loop below, so it vectorises

  std::uint64_t valid = 0, kept = 0, out_of_range = 0;
  VoxelGrid::RunPair runs;
  for (std::size_t base = 0; base < in.size; base += VoxelGrid::Block::kSize) {
    const std::size_t n = std::min(VoxelGrid::Block::kSize, in.size - base);
    const float* px = in.x + base;
    const float* py = in.y + base;
    const float* pz = in.z + base;
    BlockCounts counts;
    if (always_in_key) {
      prepare_block<false>(k, inv_leaf, px, py, pz, n, blk, counts);
    } else {
      prepare_block<true>(k, inv_leaf, px, py, pz, n, blk, counts);
    }
    valid += counts.valid;
    kept += counts.kept;
    out_of_range += counts.out_of_range;
    blk.n = n;
    grid.add_block(blk, runs);
  }
  grid.close_runs(runs);
  fs.points_valid = valid;
  fs.points_kept = kept;
  const Status st = grid.finish(out, vs);
  vs.out_of_range_points += out_of_range;
  return (st == Status::kOk && !vs.degraded()) ? Status::kOk : Status::kCapacityExceeded;
}

}  // namespace stereonav
