#include "stereonav/algo/filter/filter_voxel_pass.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace stereonav {
Status filter_and_voxelize(CloudView in, const RigidTransform& sensor_to_robot, const FilterConfig& c,
                           VoxelGrid& grid, PointCloud& out, FilterStats& fs, VoxelStats& vs) {
  fs = FilterStats{};
  vs = VoxelStats{};
  out.clear();
  if (validate(c) != nullptr) return Status::kInvalidArgument;
  const PointFilterKernel k = PointFilterKernel::make(sensor_to_robot, c);
  const float inv_leaf = grid.inverse_leaf();
  constexpr float kLim = static_cast<float>(VoxelGrid::kKeyBias);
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
    // Bitwise & (not &&) keeps this loop free of branches, so it vectorises.
    std::uint32_t block_valid = 0, block_kept = 0, block_oor = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const float x = px[i], y = py[i], z = pz[i];
      const float r2 = x * x + y * y + z * z;
      const bool ok = (r2 >= k.min_r2) & (r2 <= k.max_r2);
      const float rx = k.r[0] * x + k.r[1] * y + k.r[2] * z + k.t[0];
      const float ry = k.r[3] * x + k.r[4] * y + k.r[5] * z + k.t[1];
      const float rz = k.r[6] * x + k.r[7] * y + k.r[8] * z + k.t[2];
      const bool keep = ok & (rz >= k.z_min) & (rz <= k.z_max);
      const float fx = rx * inv_leaf, fy = ry * inv_leaf, fz = rz * inv_leaf;
      const bool in_key = (fx > -kLim) & (fx < kLim) & (fy > -kLim) & (fy < kLim) & (fz > -kLim) & (fz < kLim);
      // Clamp before converting so invalid lanes never hit an out-of-range float→int conversion.
      const float cx = in_key ? fx : 0.0f, cy = in_key ? fy : 0.0f, cz = in_key ? fz : 0.0f;
      blk.ix[i] = VoxelGrid::floor_to_int(cx);
      blk.iy[i] = VoxelGrid::floor_to_int(cy);
      blk.iz[i] = VoxelGrid::floor_to_int(cz);
      blk.p[i][0] = rx;
      blk.p[i][1] = ry;
      blk.p[i][2] = rz;
      blk.p[i][3] = 1.0f;
      blk.use[i] = static_cast<std::int32_t>(keep & in_key);
      block_valid += static_cast<std::uint32_t>(ok);
      block_kept += static_cast<std::uint32_t>(keep);
      block_oor += static_cast<std::uint32_t>(keep & !in_key);
    }
    valid += block_valid;
    kept += block_kept;
    out_of_range += block_oor;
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
