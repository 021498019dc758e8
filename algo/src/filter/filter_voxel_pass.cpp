#include "stereonav/algo/filter/filter_voxel_pass.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace stereonav::filter {
namespace {

struct BlockCounts {
  std::uint32_t valid = 0, kept = 0, out_of_range = 0;
};

// Transform, test and index one block (the per-point math is prepare_point, shared with cuda/).
template <bool kCheckKeyRange>
void prepare_block(const PointFilterKernel& k, float inv_leaf, const float* px, const float* py, const float* pz,
                   std::size_t n, VoxelGrid::Block& blk, BlockCounts& counts) {
  std::uint32_t valid = 0, kept = 0, oor = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const PreparedPoint p = prepare_point<kCheckKeyRange>(k, inv_leaf, px[i], py[i], pz[i]);
    blk.ix[i] = p.ix;
    blk.iy[i] = p.iy;
    blk.iz[i] = p.iz;
    blk.x[i] = p.x;
    blk.y[i] = p.y;
    blk.z[i] = p.z;
    blk.use[i] = static_cast<std::int32_t>(p.kept & p.in_key);
    valid += static_cast<std::uint32_t>(p.valid);
    kept += static_cast<std::uint32_t>(p.kept);
    oor += static_cast<std::uint32_t>(p.kept & !p.in_key);
  }
  counts = BlockCounts{valid, kept, oor};
}

}  // namespace
Status filter_and_voxelize(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c,
                           VoxelGrid& grid, cloud::PointCloud& out, FilterStats& fs, VoxelStats& vs) {
  fs = FilterStats{};
  vs = VoxelStats{};
  out.clear();
  if (validate(c) || in.size > VoxelGrid::kMaxFramePoints) return Status::kInvalidArgument;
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

}  // namespace stereonav::filter
