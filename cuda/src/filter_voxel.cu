// Stage: the fused filter + voxel pass on the GPU. One thread per input point runs the CPU's own
// per-point math (prepare_point, point_filter_kernel.h: transform, range, passthrough, voxel index)
// and inserts kept points into the voxel hash; counts are summed per block, then once per block
// into the frame counters.
#include "check.h"
#include "launch.h"
#include "voxel_hash.cuh"

namespace stereonav::cuda::detail {
namespace {

constexpr unsigned kThreads = 256;

__global__ void filter_voxel_kernel(const float* __restrict__ x, const float* __restrict__ y,
                                    const float* __restrict__ z, std::uint32_t n, PointFilterKernel k,
                                    float inv_leaf, VoxelTable t, FrameCounters* counters) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  bool valid = false, kept = false, oor = false, refused = false;
  if (i < n) {
    // Always with the key-range test: the CPU skips it only where it cannot fail.
    const PreparedPoint p = prepare_point<true>(k, inv_leaf, x[i], y[i], z[i]);
    valid = p.valid;
    kept = p.kept;
    oor = p.kept && !p.in_key;
    if (p.kept && p.in_key) {
      refused = !voxel_insert(t, p.ix, p.iy, p.iz, p.x * inv_leaf, p.y * inv_leaf, p.z * inv_leaf, i,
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

}  // namespace

cudaError_t launch_filter_voxel(const float* x, const float* y, const float* z, std::uint32_t n,
                                const PointFilterKernel& k, float inv_leaf, const VoxelTable& t,
                                FrameCounters* counters, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  const unsigned blocks = (n + kThreads - 1) / kThreads;
  filter_voxel_kernel<<<blocks, kThreads, 0, s>>>(x, y, z, n, k, inv_leaf, t, counters);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

}  // namespace stereonav::cuda::detail
