// Internal to cuda/: inserting one point into the GPU voxel hash (launch.h's VoxelTable). Device
// code only; included by the .cu files whose kernels insert points.
#pragma once

#include "launch.h"
#include "stereonav/algo/filter/voxel_key.h"

namespace stereonav::cuda::detail {

// Adds a kept point (robot frame) whose voxel index is (ix, iy, iz) and whose scaled coordinates
// are (fx, fy, fz) = p · inv_leaf. Linear probing from the same home slot as the CPU's table;
// false when every slot is taken by other voxels (the caller counts it as overflow).
__device__ inline bool voxel_insert(const VoxelTable& t, std::int32_t ix, std::int32_t iy, std::int32_t iz,
                                    float fx, float fy, float fz, unsigned int index, unsigned int* claimed) {
  const unsigned long long key = filter::voxel_key::pack(ix, iy, iz);
  const std::uint32_t mask = t.slots - 1;
  std::uint32_t s = static_cast<std::uint32_t>(filter::voxel_key::home_slot(key, t.shift));
  for (std::uint32_t probe = 0; probe < t.slots; ++probe, s = (s + 1) & mask) {
    unsigned long long k = t.keys[s];
    if (k == filter::voxel_key::kEmpty) {
      k = atomicCAS(&t.keys[s], filter::voxel_key::kEmpty, key);
      if (k == filter::voxel_key::kEmpty) {
        atomicAdd(claimed, 1u);
        k = key;
      }
    }
    if (k != key) continue;
    // The fraction inside the voxel, in [0, 1]: exact for fx >= 0, within 2^-24 otherwise.
    const float ux = fx - static_cast<float>(ix), uy = fy - static_cast<float>(iy), uz = fz - static_cast<float>(iz);
    atomicAdd(&t.qx[s], static_cast<unsigned long long>(ux * kFixedScale));
    atomicAdd(&t.qy[s], static_cast<unsigned long long>(uy * kFixedScale));
    atomicAdd(&t.qz[s], static_cast<unsigned long long>(uz * kFixedScale));
    atomicAdd(&t.count[s], 1u);
    atomicMin(&t.first[s], index);
    return true;
  }
  return false;
}

// One input point of a fused pass (filter_voxel.cu, reproject.cu): the CPU's per-point math
// (prepare_point, always with the key-range test: the CPU skips it only where it cannot fail), the
// insert, and the block's counts added once per block to the frame counters. Every thread of the
// block calls it (the counts synchronise the block); `active` is false past the end of the input.
__device__ inline void filter_voxel_point(bool active, float x, float y, float z, std::uint32_t index,
                                          const filter::PointFilterKernel& k, float inv_leaf, const VoxelTable& t,
                                          FrameCounters* counters) {
  bool valid = false, kept = false, oor = false, refused = false;
  if (active) {
    const filter::PreparedPoint p = filter::prepare_point<true>(k, inv_leaf, x, y, z);
    valid = p.valid;
    kept = p.kept;
    oor = p.kept && !p.in_key;
    if (p.kept && p.in_key) {
      refused = !voxel_insert(t, p.ix, p.iy, p.iz, p.x * inv_leaf, p.y * inv_leaf, p.z * inv_leaf, index,
                              &counters->occupied);
    }
  }
  const int n_valid = __syncthreads_count(valid);
  const int n_kept = __syncthreads_count(kept);
  const int n_oor = __syncthreads_count(oor);
  const int n_refused = __syncthreads_count(refused);
  if (threadIdx.x == 0) {
    if (n_valid != 0) atomicAdd(&counters->points_valid, static_cast<unsigned long long>(n_valid));
    if (n_kept != 0) atomicAdd(&counters->points_kept, static_cast<unsigned long long>(n_kept));
    if (n_oor != 0) atomicAdd(&counters->out_of_range, static_cast<unsigned long long>(n_oor));
    if (n_refused != 0) atomicAdd(&counters->probe_overflow, static_cast<unsigned long long>(n_refused));
  }
}

}  // namespace stereonav::cuda::detail
