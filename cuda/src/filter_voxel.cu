// Stage: the fused filter + voxel pass on the GPU. One thread per input point runs the CPU's own
// per-point math (prepare_point, point_filter_kernel.h: transform, range, passthrough, voxel index)
// and inserts kept points into the voxel hash (filter_voxel_point, voxel_hash.cuh).
#include "check.h"
#include "launch.h"
#include "voxel_hash.cuh"

namespace stereonav::cuda::detail {
namespace {

constexpr unsigned kThreads = 256;

__global__ void filter_voxel_kernel(const float* __restrict__ x, const float* __restrict__ y,
                                    const float* __restrict__ z, std::uint32_t n, filter::PointFilterKernel k,
                                    float inv_leaf, VoxelTable t, FrameCounters* counters) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool active = i < n;
  filter_voxel_point(active, active ? x[i] : 0.0f, active ? y[i] : 0.0f, active ? z[i] : 0.0f, i, k, inv_leaf, t,
                     counters);
}

}  // namespace

cudaError_t launch_filter_voxel(const float* x, const float* y, const float* z, std::uint32_t n,
                                const filter::PointFilterKernel& k, float inv_leaf, const VoxelTable& t,
                                FrameCounters* counters, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  const unsigned blocks = (n + kThreads - 1) / kThreads;
  filter_voxel_kernel<<<blocks, kThreads, 0, s>>>(x, y, z, n, k, inv_leaf, t, counters);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

}  // namespace stereonav::cuda::detail
