// Stage: RANSAC for the floor on the GPU. Hypotheses are drawn in parallel (one PCG32 stream per
// sample, every other sample local in index order as on the CPU), built with the CPU's own
// segment::plane_math::from_points, oriented and tilt-tested; then every hypothesis is scored on every point
// in one pass over the points; the refinement's inlier sums are block-reduced in double.
#include <cmath>

#include "check.h"
#include "launch.h"
#include "stereonav/algo/segment/plane_math.h"

namespace stereonav::cuda::detail {
namespace {

constexpr unsigned kThreads = 256;

unsigned blocks_for(std::uint32_t n) { return (n + kThreads - 1) / kThreads; }

struct PlaneArg {
  float a, b, c, d;
};

// PCG32 (pcg-random.org), the CPU's generator; here one independent stream per sample.
struct DevicePcg {
  unsigned long long state;
  __device__ unsigned int next() {
    const unsigned long long old = state;
    state = old * 6364136223846793005ull + 1442695040888963407ull;
    const unsigned int xorshifted = static_cast<unsigned int>(((old >> 18u) ^ old) >> 27u);
    const unsigned int rot = static_cast<unsigned int>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  __device__ unsigned int below(unsigned int n) {
    return static_cast<unsigned int>((static_cast<unsigned long long>(next()) * n) >> 32);
  }
};

__global__ void hypotheses_kernel(const float* __restrict__ x, const float* __restrict__ y,
                                  const float* __restrict__ z, std::uint32_t n, HypothesisConfig c,
                                  std::uint32_t samples, float4* planes, unsigned int* usable) {
  const std::uint32_t h = blockIdx.x * blockDim.x + threadIdx.x;
  if (h >= samples) return;
  DevicePcg rng{0};
  rng.next();
  rng.state += c.seed + 0x9E3779B97F4A7C15ull * (h + 1ull);
  rng.next();
  const unsigned int i0 = rng.below(n);
  unsigned int i1, i2;
  if ((h & 1u) == 1u && n > 2 * c.local_span) {
    const unsigned int lo = i0 > c.local_span ? i0 - c.local_span : 0;
    const unsigned int hi = (i0 + c.local_span < n) ? i0 + c.local_span : n - 1;
    i1 = lo + rng.below(hi - lo + 1);
    i2 = lo + rng.below(hi - lo + 1);
  } else {
    i1 = rng.below(n);
    i2 = rng.below(n);
  }
  const float p0[3] = {x[i0], y[i0], z[i0]};
  const float p1[3] = {x[i1], y[i1], z[i1]};
  const float p2[3] = {x[i2], y[i2], z[i2]};
  float nrm[3], d = 0.0f;
  float4 out = make_float4(0.0f, 0.0f, 0.0f, INFINITY);  // no point is within any threshold of it
  if (segment::plane_math::from_points(p0, p1, p2, nrm, d)) {
    float cosang = nrm[0] * c.up[0] + nrm[1] * c.up[1] + nrm[2] * c.up[2];
    if (cosang < 0.0f) {
      nrm[0] = -nrm[0];
      nrm[1] = -nrm[1];
      nrm[2] = -nrm[2];
      d = -d;
      cosang = -cosang;
    }
    if (cosang >= c.cos_max_tilt) {
      out = make_float4(nrm[0], nrm[1], nrm[2], d);
      atomicAdd(usable, 1u);
    }
  }
  planes[h] = out;
}

// Each block: kThreads points, every hypothesis (staged through shared memory in chunks); a warp
// counts its inliers with one ballot, a block sums its warps in shared memory, then one global
// atomic per hypothesis and block.
__global__ void score_kernel(const float* __restrict__ x, const float* __restrict__ y, const float* __restrict__ z,
                             std::uint32_t n, const float4* __restrict__ planes, std::uint32_t hypotheses,
                             float threshold, unsigned int* counts) {
  __shared__ float4 sh_plane[kThreads];
  __shared__ unsigned int sh_count[kThreads];
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  const bool have = i < n;
  const float px = have ? x[i] : 0.0f, py = have ? y[i] : 0.0f, pz = have ? z[i] : 0.0f;
  const unsigned lane = threadIdx.x & 31u;
  for (std::uint32_t base = 0; base < hypotheses; base += kThreads) {
    const std::uint32_t chunk = min(kThreads, hypotheses - base);
    if (threadIdx.x < chunk) sh_plane[threadIdx.x] = planes[base + threadIdx.x];
    sh_count[threadIdx.x] = 0;
    __syncthreads();
    for (std::uint32_t h = 0; h < chunk; ++h) {
      const float4 p = sh_plane[h];
      const bool in = have && segment::plane_math::inlier(p.x, p.y, p.z, p.w, threshold, px, py, pz);
      const unsigned int votes = __popc(__ballot_sync(0xFFFFFFFFu, in));
      if (lane == 0 && votes != 0) atomicAdd(&sh_count[h], votes);
    }
    __syncthreads();
    if (threadIdx.x < chunk && sh_count[threadIdx.x] != 0) atomicAdd(&counts[base + threadIdx.x], sh_count[threadIdx.x]);
    __syncthreads();
  }
}

__device__ double warp_sum(double v) {
  for (int off = 16; off > 0; off >>= 1) v += __shfl_down_sync(0xFFFFFFFFu, v, off);
  return v;
}

// Sums kValues doubles over the block and adds them to out[0..kValues).
template <int kValues>
__device__ void block_add(double (&v)[kValues], double* out) {
  __shared__ double sh[kThreads / 32][kValues];
  const unsigned lane = threadIdx.x & 31u, warp = threadIdx.x >> 5;
  for (int k = 0; k < kValues; ++k) v[k] = warp_sum(v[k]);
  if (lane == 0) {
    for (int k = 0; k < kValues; ++k) sh[warp][k] = v[k];
  }
  __syncthreads();
  if (threadIdx.x < kValues) {
    double s = 0.0;
    for (unsigned w = 0; w < kThreads / 32; ++w) s += sh[w][threadIdx.x];
    if (s != 0.0) atomicAdd(&out[threadIdx.x], s);
  }
}

__global__ void mean_sums_kernel(const float* __restrict__ x, const float* __restrict__ y,
                                 const float* __restrict__ z, std::uint32_t n, PlaneArg p, float threshold,
                                 double* sums) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  double v[4] = {0.0, 0.0, 0.0, 0.0};
  if (i < n && segment::plane_math::inlier(p.a, p.b, p.c, p.d, threshold, x[i], y[i], z[i])) {
    v[0] = 1.0;
    v[1] = x[i];
    v[2] = y[i];
    v[3] = z[i];
  }
  block_add<4>(v, sums);
}

__global__ void covariance_sums_kernel(const float* __restrict__ x, const float* __restrict__ y,
                                       const float* __restrict__ z, std::uint32_t n, PlaneArg p, float threshold,
                                       double* sums) {
  const double cnt = sums[0];
  // The float mean, as the CPU's refine centres on it.
  const float mx = cnt > 0.0 ? static_cast<float>(sums[1] / cnt) : 0.0f;
  const float my = cnt > 0.0 ? static_cast<float>(sums[2] / cnt) : 0.0f;
  const float mz = cnt > 0.0 ? static_cast<float>(sums[3] / cnt) : 0.0f;
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (i < n && segment::plane_math::inlier(p.a, p.b, p.c, p.d, threshold, x[i], y[i], z[i])) {
    const double qx = x[i] - mx, qy = y[i] - my, qz = z[i] - mz;
    v[0] = qx * qx;
    v[1] = qx * qy;
    v[2] = qx * qz;
    v[3] = qy * qy;
    v[4] = qy * qz;
    v[5] = qz * qz;
  }
  block_add<6>(v, sums + 4);
}

__global__ void mask_kernel(const float* __restrict__ x, const float* __restrict__ y, const float* __restrict__ z,
                            std::uint32_t n, PlaneArg p, float threshold, std::uint8_t* mask) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  mask[i] = segment::plane_math::inlier(p.a, p.b, p.c, p.d, threshold, x[i], y[i], z[i]) ? 1 : 0;
}

}  // namespace

cudaError_t launch_ransac_hypotheses(const float* x, const float* y, const float* z, std::uint32_t n,
                                     const HypothesisConfig& c, std::uint32_t samples, float* planes,
                                     FrameCounters* counters, cudaStream_t s) {
  if (n == 0 || samples == 0) return cudaSuccess;
  hypotheses_kernel<<<blocks_for(samples), kThreads, 0, s>>>(x, y, z, n, c, samples, reinterpret_cast<float4*>(planes),
                                                             &counters->hypotheses);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_ransac_score(const float* x, const float* y, const float* z, std::uint32_t n,
                                const float* planes, std::uint32_t hypotheses, float threshold,
                                unsigned int* counts, cudaStream_t s) {
  STEREONAV_CUDA_TRY(cudaMemsetAsync(counts, 0, hypotheses * sizeof(unsigned int), s));
  if (n == 0 || hypotheses == 0) return cudaSuccess;
  score_kernel<<<blocks_for(n), kThreads, 0, s>>>(x, y, z, n, reinterpret_cast<const float4*>(planes), hypotheses,
                                                  threshold, counts);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_plane_sums(const float* x, const float* y, const float* z, std::uint32_t n,
                              const float plane[4], float threshold, double* sums, cudaStream_t s) {
  STEREONAV_CUDA_TRY(cudaMemsetAsync(sums, 0, 10 * sizeof(double), s));
  if (n == 0) return cudaSuccess;
  const PlaneArg p{plane[0], plane[1], plane[2], plane[3]};
  mean_sums_kernel<<<blocks_for(n), kThreads, 0, s>>>(x, y, z, n, p, threshold, sums);
  STEREONAV_CUDA_LAUNCHED();
  covariance_sums_kernel<<<blocks_for(n), kThreads, 0, s>>>(x, y, z, n, p, threshold, sums);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_inlier_mask(const float* x, const float* y, const float* z, std::uint32_t n,
                               const float plane[4], float threshold, std::uint8_t* mask, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  const PlaneArg p{plane[0], plane[1], plane[2], plane[3]};
  mask_kernel<<<blocks_for(n), kThreads, 0, s>>>(x, y, z, n, p, threshold, mask);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

}  // namespace stereonav::cuda::detail
