// The voxel index of a point and its packed 63-bit key (paper eq. 3): shared by VoxelGrid, the fused
// filter pass and the GPU voxel hash (cuda/), so all of them put every point in the same cell.
// Eigen-free and library-call-free so nvcc compiles it for the device.
#pragma once

#include <cstdint>

#include "stereonav/algo/common/hd.h"

namespace stereonav::filter::voxel_key {

constexpr std::int32_t kKeyBits = 21;  // per axis: ±2^20 voxels (±52 km at 5 cm)
constexpr std::int32_t kKeyBias = 1 << (kKeyBits - 1);
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // never a packed key (63 bits max)

// floor(v) exactly as std::floor for |v| < 2^31, without a library call.
STEREONAV_HD inline std::int32_t floor_to_int(float v) {
  const std::int32_t i = static_cast<std::int32_t>(v);  // truncates toward zero
  return i - (v < static_cast<float>(i) ? 1 : 0);
}

STEREONAV_HD inline std::uint64_t pack(std::int32_t ix, std::int32_t iy, std::int32_t iz) {
  return (static_cast<std::uint64_t>(ix + kKeyBias) << (2 * kKeyBits)) |
         (static_cast<std::uint64_t>(iy + kKeyBias) << kKeyBits) | static_cast<std::uint64_t>(iz + kKeyBias);
}

// Whether p * inv_leaf (already multiplied: fx, fy, fz) fits the key; NaN fails.
STEREONAV_HD inline bool in_key_range(float fx, float fy, float fz) {
  constexpr float kLim = static_cast<float>(kKeyBias);
  return (fx > -kLim) & (fx < kLim) & (fy > -kLim) & (fy < kLim) & (fz > -kLim) & (fz < kLim);
}

// floor(p * inv_leaf) per axis; false (indices untouched) when out of key range.
STEREONAV_HD inline bool index_of(float inv_leaf, float x, float y, float z, std::int32_t& ix, std::int32_t& iy,
                                  std::int32_t& iz) {
  const float fx = x * inv_leaf, fy = y * inv_leaf, fz = z * inv_leaf;
  if (!in_key_range(fx, fy, fz)) return false;
  ix = floor_to_int(fx);
  iy = floor_to_int(fy);
  iz = floor_to_int(fz);
  return true;
}

// Fibonacci hashing: the top bits of key × 2^64/φ; shift = 64 - log2(table slots).
STEREONAV_HD inline std::uint64_t home_slot(std::uint64_t key, std::uint32_t shift) {
  return (key * 0x9E3779B97F4A7C15ull) >> shift;
}

}  // namespace stereonav::filter::voxel_key
