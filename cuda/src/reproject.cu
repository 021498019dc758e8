// Stage: disparity → points (eq. 1–2) fused with the frame transform, NaN/range, passthrough and
// the voxel insert. One thread per pixel runs reproject_pixel (algo/cloud/reproject.h, shared with
// the CPU; with the depth-discontinuity test continuous_disparity first) and then the same per-point code as filter_voxel.cu (filter_voxel_point). Built only when reproject.h marks
// its per-pixel function STEREONAV_HD (CMake checks: STEREONAV_REPROJECT_ON_GPU).
#include "check.h"
#include "launch.h"
#include "voxel_hash.cuh"

namespace stereonav::cuda::detail {

#if STEREONAV_REPROJECT_ON_GPU
namespace {

constexpr unsigned kThreads = 256;

__global__ void disparity_voxel_kernel(const float* __restrict__ disparity, std::uint32_t width, std::uint32_t n,
                                       cloud::ReprojectConstants rk, filter::PointFilterKernel k, float inv_leaf, VoxelTable t,
                                       FrameCounters* counters) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  float x = 0.0f, y = 0.0f, z = 0.0f;
  if (i < n) {
    const std::uint32_t ui = i % width, vi = i / width;
    float d = disparity[i];
    if (rk.max_jump > 0.0f) {  // the discontinuity test, as on the CPU (clamped at the border)
      const std::uint32_t r = rk.jump_radius, h = n / width;
      const std::uint32_t l = ui >= r ? ui - r : ui, rt = ui + r < width ? ui + r : ui;
      const std::uint32_t up = vi >= r ? vi - r : vi, dn = vi + r < h ? vi + r : vi;
      d = cloud::continuous_disparity(rk, d, disparity[vi * width + l], disparity[vi * width + rt],
                                      disparity[up * width + ui], disparity[dn * width + ui]);
    }
    cloud::reproject_pixel(rk, static_cast<float>(ui), static_cast<float>(vi), d, &x, &y, &z);  // invalid: NaN, refused by the filter
  }
  filter_voxel_point(i < n, x, y, z, i, k, inv_leaf, t, counters);
}

}  // namespace

bool reprojection_on_gpu() { return true; }

cudaError_t launch_disparity_voxel(const float* disparity, std::uint32_t width, std::uint32_t height,
                                   const cloud::ReprojectConstants& rk, const filter::PointFilterKernel& k, float inv_leaf,
                                   const VoxelTable& t, FrameCounters* counters, cudaStream_t s) {
  const std::uint32_t n = width * height;
  if (n == 0) return cudaSuccess;
  disparity_voxel_kernel<<<(n + kThreads - 1) / kThreads, kThreads, 0, s>>>(disparity, width, n, rk, k, inv_leaf, t,
                                                                           counters);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

#else

bool reprojection_on_gpu() { return false; }

cudaError_t launch_disparity_voxel(const float*, std::uint32_t, std::uint32_t, const cloud::ReprojectConstants&,
                                   const filter::PointFilterKernel&, float, const VoxelTable&, FrameCounters*, cudaStream_t) {
  return cudaErrorNotSupported;
}

#endif

}  // namespace stereonav::cuda::detail
