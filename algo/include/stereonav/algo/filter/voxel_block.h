// The inner step of both fused passes (from a cloud, filter_voxel_pass.cpp; from a disparity image,
// disparity_voxel_pass.cpp): one block of optical-frame points transformed, tested and indexed.
// One definition, so the two passes produce bit-identical voxels from the same points.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/filter/point_filter_kernel.h"
#include "stereonav/algo/filter/voxel_grid.h"

namespace stereonav::filter::detail {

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

// A frame's blocks into the grid: begin_frame() .. add() per block .. finish(). Both passes feed
// blocks of VoxelGrid::Block::kSize consecutive points (the last one shorter), in input order.
class BlockFeeder {
 public:
  BlockFeeder(const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c, VoxelGrid& grid);
  // n <= kSize optical-frame points.
  void add(const float* px, const float* py, const float* pz, std::size_t n) {
    BlockCounts counts;
    if (always_in_key_) {
      prepare_block<false>(k_, inv_leaf_, px, py, pz, n, blk_, counts);
    } else {
      prepare_block<true>(k_, inv_leaf_, px, py, pz, n, blk_, counts);
    }
    valid_ += counts.valid;
    kept_ += counts.kept;
    out_of_range_ += counts.out_of_range;
    blk_.n = n;
    grid_.add_block(blk_, runs_);
  }
  // Closes the frame: the centroids to `out`, the stats; kOk or kCapacityExceeded (degraded).
  Status finish(std::uint64_t points_in, cloud::PointCloud& out, FilterStats& fs, VoxelStats& vs);

 private:
  PointFilterKernel k_;
  float inv_leaf_;
  bool always_in_key_;
  VoxelGrid& grid_;
  VoxelGrid::Block blk_;  // 32-bit lanes only in the loop above, so it vectorises
  VoxelGrid::RunPair runs_;
  std::uint64_t valid_ = 0, kept_ = 0, out_of_range_ = 0;
};

}  // namespace stereonav::filter::detail
