#include "stereonav/algo/filter/filter_voxel_pass.h"

#include <algorithm>
#include <cstddef>

#include "stereonav/algo/filter/voxel_block.h"

namespace stereonav::filter {
namespace detail {

BlockFeeder::BlockFeeder(const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c, VoxelGrid& grid)
    : k_(PointFilterKernel::make(sensor_to_robot, c)), inv_leaf_(grid.inverse_leaf()), grid_(grid) {
  // Valid points lie within max_range of the sensor, so within |t| + max_range of the origin:
  // when that (with a voxel of margin) fits the key, no point needs the per-point range test.
  const float reach_m = sensor_to_robot.t.norm() + c.max_range_m;
  always_in_key_ = (reach_m * inv_leaf_ + 2.0f) < static_cast<float>(VoxelGrid::kKeyBias);
  grid_.begin_frame();
}

Status BlockFeeder::finish(std::uint64_t points_in, cloud::PointCloud& out, FilterStats& fs, VoxelStats& vs) {
  grid_.close_runs(runs_);
  fs.points_in = points_in;
  fs.points_valid = valid_;
  fs.points_kept = kept_;
  const Status st = grid_.finish(out, vs);
  vs.out_of_range_points += out_of_range_;
  return (st == Status::kOk && !vs.degraded()) ? Status::kOk : Status::kCapacityExceeded;
}

}  // namespace detail

Status filter_and_voxelize(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c,
                           VoxelGrid& grid, cloud::PointCloud& out, FilterStats& fs, VoxelStats& vs) {
  fs = FilterStats{};
  vs = VoxelStats{};
  out.clear();
  if (validate(c) || in.size > VoxelGrid::kMaxFramePoints) return Status::kInvalidArgument;
  detail::BlockFeeder feed(sensor_to_robot, c, grid);
  for (std::size_t base = 0; base < in.size; base += VoxelGrid::Block::kSize) {
    const std::size_t n = std::min(VoxelGrid::Block::kSize, in.size - base);
    feed.add(in.x + base, in.y + base, in.z + base, n);
  }
  return feed.finish(in.size, out, fs, vs);
}

}  // namespace stereonav::filter
