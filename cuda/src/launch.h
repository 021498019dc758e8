// Internal to cuda/: the kernel launches of each stage (one .cu per stage) as plain host functions,
// callable from the host-only orchestration (gpu_pipeline.cpp, compiled by the C++ compiler).
// Pointers are device pointers unless named h_…. Every launch checks its launch error and returns
// it (cudaSuccess when fine); none allocates.
#pragma once

#include <cuda_runtime_api.h>

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/filter/point_filter_kernel.h"

namespace stereonav::cuda::detail {

// The GPU voxel hash: open addressing on the packed voxel key (voxel_key.h), fixed capacity.
// Sums are fixed point: the fraction of each coordinate inside its voxel in units of 2^-24 voxel,
// added with 64-bit integer atomics, so they are exact and independent of thread order.
struct VoxelTable {
  unsigned long long* keys = nullptr;  // filter::voxel_key::kEmpty when free
  unsigned long long* qx = nullptr;    // Σ fraction · 2^24 per axis
  unsigned long long* qy = nullptr;
  unsigned long long* qz = nullptr;
  unsigned int* count = nullptr;       // points in the voxel
  unsigned int* first = nullptr;       // smallest input index in the voxel (output order)
  std::uint32_t slots = 0;             // a power of two
  std::uint32_t shift = 0;             // 64 - log2(slots), for filter::voxel_key::home_slot
};

// Per-frame counters, summed by the kernels (reset by launch_voxel_reset).
struct FrameCounters {
  unsigned long long points_valid;
  unsigned long long points_kept;
  unsigned long long out_of_range;     // kept, but the voxel index does not fit the key
  unsigned long long probe_overflow;   // kept, but the table had no free slot
  unsigned long long capacity_overflow;  // points of voxels beyond max_voxels
  unsigned int occupied;               // slots claimed
  unsigned int hypotheses;             // RANSAC samples that gave a plane within the tilt limit
};

constexpr float kFixedScale = 16777216.0f;  // 2^24

// filter_voxel.cu — points (sensor frame, SoA) → transform, range, passthrough → voxel insert.
cudaError_t launch_filter_voxel(const float* x, const float* y, const float* z, std::uint32_t n,
                                const filter::PointFilterKernel& k, float inv_leaf, const VoxelTable& t,
                                FrameCounters* counters, cudaStream_t s);

// voxel_hash.cu
cudaError_t launch_voxel_reset(const VoxelTable& t, FrameCounters* counters, cudaStream_t s);
// Occupied slots → (first index, slot) pairs for sorting; counts them in counters->occupied.
cudaError_t launch_voxel_compact(const VoxelTable& t, unsigned int* sort_keys, unsigned int* sort_slots,
                                 FrameCounters* counters, cudaStream_t s);
// Bytes of scratch the sort needs for up to max_items pairs (init time).
std::size_t voxel_sort_scratch_bytes(std::uint32_t max_items);
cudaError_t launch_voxel_sort(void* scratch, std::size_t scratch_bytes, const unsigned int* keys_in,
                              unsigned int* keys_out, const unsigned int* slots_in, unsigned int* slots_out,
                              std::uint32_t n, int key_bits, cudaStream_t s);
// Centroids of the first min(n, max_voxels) sorted slots; the points of the rest are counted in
// counters->capacity_overflow.
cudaError_t launch_voxel_centroids(const VoxelTable& t, const unsigned int* sorted_slots, std::uint32_t n,
                                   std::uint32_t max_voxels, float leaf_m, float* out_x, float* out_y,
                                   float* out_z, FrameCounters* counters, cudaStream_t s);

// ransac.cu
struct HypothesisConfig {
  std::uint64_t seed;
  float up[3];
  float cos_max_tilt;
  std::uint32_t local_span;  // NAPSAC neighbourhood in index order (as the CPU's kLocalSpan)
};
// One plane per sample (a, b, c, d) as 4 floats; an unusable sample gets (0, 0, 0, +inf), which
// has no inliers. Counts usable ones in counters->hypotheses.
cudaError_t launch_ransac_hypotheses(const float* x, const float* y, const float* z, std::uint32_t n,
                                     const HypothesisConfig& c, std::uint32_t samples, float* planes,
                                     FrameCounters* counters, cudaStream_t s);
// counts[h] = inliers of plane h over all n points, every hypothesis in one pass over the points.
cudaError_t launch_ransac_score(const float* x, const float* y, const float* z, std::uint32_t n,
                                const float* planes, std::uint32_t hypotheses, float threshold,
                                unsigned int* counts, cudaStream_t s);
// Inlier statistics of one plane: sums[0] = count, [1..3] = Σ x, y, z, [4..9] = Σ of the centred
// products xx, xy, xz, yy, yz, zz (centred on the float mean, as the CPU's refine). Two kernels;
// `sums` is zeroed first.
cudaError_t launch_plane_sums(const float* x, const float* y, const float* z, std::uint32_t n,
                              const float plane[4], float threshold, double* sums, cudaStream_t s);
cudaError_t launch_inlier_mask(const float* x, const float* y, const float* z, std::uint32_t n,
                               const float plane[4], float threshold, std::uint8_t* mask, cudaStream_t s);

}  // namespace stereonav::cuda::detail

#include "stereonav/algo/cloud/reproject.h"

namespace stereonav::cuda::detail {

// reproject.cu — disparity (float pixels, row-major, `width` per row on the device) → eq. 1–2
// (reproject_pixel, reproject.h) → the filter + voxel insert of launch_filter_voxel, fused: the
// cloud itself is never written. cudaErrorNotSupported when reproject.h's per-pixel function is not
// yet marked STEREONAV_HD (then nvcc cannot call it; see docs/cuda.md).
cudaError_t launch_disparity_voxel(const float* disparity, std::uint32_t width, std::uint32_t height,
                                   const cloud::ReprojectConstants& rk, const filter::PointFilterKernel& k, float inv_leaf,
                                   const VoxelTable& t, FrameCounters* counters, cudaStream_t s);
bool reprojection_on_gpu();

}  // namespace stereonav::cuda::detail
