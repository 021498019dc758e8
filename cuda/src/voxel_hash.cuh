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
  const unsigned long long key = voxel_key::pack(ix, iy, iz);
  const std::uint32_t mask = t.slots - 1;
  std::uint32_t s = static_cast<std::uint32_t>(voxel_key::home_slot(key, t.shift));
  for (std::uint32_t probe = 0; probe < t.slots; ++probe, s = (s + 1) & mask) {
    unsigned long long k = t.keys[s];
    if (k == voxel_key::kEmpty) {
      k = atomicCAS(&t.keys[s], voxel_key::kEmpty, key);
      if (k == voxel_key::kEmpty) {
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

}  // namespace stereonav::cuda::detail
