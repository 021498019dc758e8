// Stage: the GPU voxel hash around the insert kernel: per-frame reset, compaction of the occupied
// slots, their sort by first point (a deterministic, scan-like output order, close to the CPU's
// first-use order), the capacity cut and the centroids.
#include <cub/device/device_radix_sort.cuh>

#include "check.h"
#include "launch.h"
#include "stereonav/algo/filter/voxel_key.h"

namespace stereonav::cuda::detail {
namespace {

constexpr unsigned kThreads = 256;

unsigned blocks_for(std::uint32_t n) { return (n + kThreads - 1) / kThreads; }

__global__ void compact_kernel(VoxelTable t, unsigned int* sort_keys, unsigned int* sort_slots,
                               unsigned int* n_out) {
  const std::uint32_t s = blockIdx.x * blockDim.x + threadIdx.x;
  if (s >= t.slots || t.keys[s] == filter::voxel_key::kEmpty) return;
  const unsigned int pos = atomicAdd(n_out, 1u);
  sort_keys[pos] = t.first[s];
  sort_slots[pos] = s;
}

__device__ std::int32_t unpack_axis(unsigned long long key, int shift) {
  constexpr unsigned long long kMask = (1ull << filter::voxel_key::kKeyBits) - 1;
  return static_cast<std::int32_t>((key >> shift) & kMask) - filter::voxel_key::kKeyBias;
}

__global__ void centroid_kernel(VoxelTable t, const unsigned int* sorted_slots, std::uint32_t n,
                                std::uint32_t max_voxels, double leaf, float* out_x, float* out_y, float* out_z,
                                unsigned long long* capacity_overflow) {
  const std::uint32_t v = blockIdx.x * blockDim.x + threadIdx.x;
  if (v >= n) return;
  const unsigned int s = sorted_slots[v];
  const unsigned int c = t.count[s];
  if (v >= max_voxels) {  // refused voxels: their points are lost, the frame is degraded
    atomicAdd(capacity_overflow, static_cast<unsigned long long>(c));
    return;
  }
  const unsigned long long key = t.keys[s];
  const double inv_n = 1.0 / (static_cast<double>(c) * static_cast<double>(kFixedScale));
  const int kb = filter::voxel_key::kKeyBits;
  out_x[v] = static_cast<float>((unpack_axis(key, 2 * kb) + static_cast<double>(t.qx[s]) * inv_n) * leaf);
  out_y[v] = static_cast<float>((unpack_axis(key, kb) + static_cast<double>(t.qy[s]) * inv_n) * leaf);
  out_z[v] = static_cast<float>((unpack_axis(key, 0) + static_cast<double>(t.qz[s]) * inv_n) * leaf);
}

}  // namespace

cudaError_t launch_voxel_reset(const VoxelTable& t, FrameCounters* counters, cudaStream_t s) {
  const std::size_t n = t.slots;
  STEREONAV_CUDA_TRY(cudaMemsetAsync(t.keys, 0xFF, n * sizeof(unsigned long long), s));  // kEmpty
  STEREONAV_CUDA_TRY(cudaMemsetAsync(t.qx, 0, n * sizeof(unsigned long long), s));
  STEREONAV_CUDA_TRY(cudaMemsetAsync(t.qy, 0, n * sizeof(unsigned long long), s));
  STEREONAV_CUDA_TRY(cudaMemsetAsync(t.qz, 0, n * sizeof(unsigned long long), s));
  STEREONAV_CUDA_TRY(cudaMemsetAsync(t.count, 0, n * sizeof(unsigned int), s));
  STEREONAV_CUDA_TRY(cudaMemsetAsync(t.first, 0xFF, n * sizeof(unsigned int), s));
  STEREONAV_CUDA_TRY(cudaMemsetAsync(counters, 0, sizeof(FrameCounters), s));
  return cudaSuccess;
}

cudaError_t launch_voxel_compact(const VoxelTable& t, unsigned int* sort_keys, unsigned int* sort_slots,
                                 FrameCounters* counters, cudaStream_t s) {
  // `occupied` was counted by the inserts; the compaction recounts into the same field, so zero it.
  STEREONAV_CUDA_TRY(cudaMemsetAsync(&counters->occupied, 0, sizeof(unsigned int), s));
  compact_kernel<<<blocks_for(t.slots), kThreads, 0, s>>>(t, sort_keys, sort_slots, &counters->occupied);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

std::size_t voxel_sort_scratch_bytes(std::uint32_t max_items) {
  std::size_t bytes = 0;
  cub::DeviceRadixSort::SortPairs(nullptr, bytes, static_cast<const unsigned int*>(nullptr),
                                  static_cast<unsigned int*>(nullptr), static_cast<const unsigned int*>(nullptr),
                                  static_cast<unsigned int*>(nullptr), static_cast<int>(max_items), 0, 32);
  return bytes;
}

cudaError_t launch_voxel_sort(void* scratch, std::size_t scratch_bytes, const unsigned int* keys_in,
                              unsigned int* keys_out, const unsigned int* slots_in, unsigned int* slots_out,
                              std::uint32_t n, int key_bits, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  std::size_t bytes = scratch_bytes;
  STEREONAV_CUDA_TRY(cub::DeviceRadixSort::SortPairs(scratch, bytes, keys_in, keys_out, slots_in, slots_out,
                                                     static_cast<int>(n), 0, key_bits, s));
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_voxel_centroids(const VoxelTable& t, const unsigned int* sorted_slots, std::uint32_t n,
                                   std::uint32_t max_voxels, float leaf_m, float* out_x, float* out_y,
                                   float* out_z, FrameCounters* counters, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  centroid_kernel<<<blocks_for(n), kThreads, 0, s>>>(t, sorted_slots, n, max_voxels, static_cast<double>(leaf_m),
                                                     out_x, out_y, out_z, &counters->capacity_overflow);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

}  // namespace stereonav::cuda::detail
