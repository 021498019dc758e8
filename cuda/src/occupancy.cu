// Stage: occupancy grid rasterisation on the GPU. Obstacle points mark their cell as hit; one thread
// per point walks its ray with the CPU's own cell walk (grid_cell.h) and marks the cells it crosses
// as missed; then one thread per cell applies the frame once: hit, else miss, else decay. Marks are
// plain byte stores of the same value, so concurrent writers need no atomics; the result is the
// CPU's evidence, cell for cell (the CPU's ray sharing only skips duplicate walks).
#include <cmath>

#include "check.h"
#include "launch.h"

namespace stereonav::cuda::detail {
namespace {

constexpr unsigned kThreads = 256;
unsigned blocks_for(std::uint32_t n) { return (n + kThreads - 1) / kThreads; }

__global__ void hits_kernel(const float* __restrict__ x, const float* __restrict__ y, std::uint32_t n,
                            OccupancyFrame f, std::uint8_t* hit, OccupancyCounters* c) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  bool outside = false, invalid = false;
  if (k < n) {
    float gx, gy;
    f.m.to_grid(x[k], y[k], gx, gy);
    if (map::grid_cell::inside(gx, gy, static_cast<float>(f.width), static_cast<float>(f.height))) {
      hit[static_cast<std::size_t>(static_cast<int>(gy)) * f.width + static_cast<int>(gx)] = 1;
    } else if (isfinite(gx) && isfinite(gy)) {
      outside = true;
    } else {
      invalid = true;
    }
  }
  const int n_out = __syncthreads_count(outside), n_inv = __syncthreads_count(invalid);
  if (threadIdx.x == 0) {
    if (n_out != 0) atomicAdd(&c->points_outside, static_cast<unsigned int>(n_out));
    if (n_inv != 0) atomicAdd(&c->points_invalid, static_cast<unsigned int>(n_inv));
  }
}

__global__ void rays_kernel(const float* __restrict__ x, const float* __restrict__ y, std::uint32_t n,
                            OccupancyFrame f, bool floor, std::uint8_t* miss, OccupancyCounters* c) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  bool outside = false, invalid = false, cast = false, clipped = false;
  unsigned visited = 0;
  if (k < n) {
    float gx, gy;
    f.m.to_grid(x[k], y[k], gx, gy);
    const bool fin = isfinite(gx) && isfinite(gy);
    if (floor) {
      invalid = !fin;
      outside = fin && !map::grid_cell::inside(gx, gy, static_cast<float>(f.width), static_cast<float>(f.height));
    }
    if (fin && f.rays) {
      int ei, ej;
      clipped = map::grid_cell::ray_end(gx, gy, f.cx, f.cy, f.r2, f.r_cells, ei, ej);
      if (ei >= 0 && ej >= 0 && ei < f.width && ej < f.height) miss[static_cast<std::size_t>(ej) * f.width + ei] = 1;
      cast = true;
      const int w = f.width;
      visited = map::grid_cell::walk_ray_clipped(f.i0, f.j0, ei, ej, f.width, f.height, [&](int i, int j) {
        miss[static_cast<std::size_t>(j) * w + i] = 1;
      });
    }
  }
  const int n_out = __syncthreads_count(outside), n_inv = __syncthreads_count(invalid);
  const int n_cast = __syncthreads_count(cast), n_clip = __syncthreads_count(clipped);
  if (visited != 0) atomicAdd(&c->ray_cells, static_cast<unsigned long long>(visited));
  if (threadIdx.x == 0) {
    if (n_out != 0) atomicAdd(&c->points_outside, static_cast<unsigned int>(n_out));
    if (n_inv != 0) atomicAdd(&c->points_invalid, static_cast<unsigned int>(n_inv));
    if (n_cast != 0) atomicAdd(&c->rays_cast, static_cast<unsigned int>(n_cast));
    if (n_clip != 0) atomicAdd(&c->rays_clipped, static_cast<unsigned int>(n_clip));
  }
}

__global__ void update_kernel(std::int8_t* evidence, const std::int8_t* prior, std::uint8_t* hit, std::uint8_t* miss,
                              std::uint32_t cells, int width, const OccupancyLuts* luts, int decay_steps,
                              OccupancyCounters* c) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k >= cells) return;
  const std::int8_t e = evidence[k];
  const bool is_hit = hit[k] != 0, is_miss = miss[k] != 0;
  std::int8_t ne = e;
  if (is_hit) {
    ne = luts->hit[static_cast<std::uint8_t>(e)];
    atomicAdd(&c->hit_cells, 1u);
  } else if (is_miss) {
    ne = luts->miss[static_cast<std::uint8_t>(e)];
    atomicAdd(&c->miss_cells, 1u);
  } else if (decay_steps > 0 && e != prior[k]) {
    const int p = prior[k], n = decay_steps;
    ne = static_cast<std::int8_t>(e > p ? (e - n > p ? e - n : p) : (e + n < p ? e + n : p));
    atomicAdd(&c->decayed_cells, 1u);
  }
  hit[k] = 0;
  miss[k] = 0;
  if (ne == e) return;
  evidence[k] = ne;
  const std::uint8_t now = luts->state[static_cast<std::uint8_t>(ne)];
  if (now == luts->state[static_cast<std::uint8_t>(e)]) return;
  const int i = static_cast<int>(k % static_cast<std::uint32_t>(width)), j = static_cast<int>(k / static_cast<std::uint32_t>(width));
  atomicAdd(&c->changed_cells, 1u);
  if (now == 1) atomicAdd(&c->newly_occupied, 1u);  // map::CellState::kOccupied
  if (now == 0) atomicAdd(&c->newly_free, 1u);      // map::CellState::kFree
  atomicMin(&c->min_i, i);
  atomicMin(&c->min_j, j);
  atomicMax(&c->max_i, i);
  atomicMax(&c->max_j, j);
}

}  // namespace

cudaError_t launch_occupancy_hits(const float* x, const float* y, std::uint32_t n, const OccupancyFrame& f,
                                  std::uint8_t* hit, OccupancyCounters* c, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  hits_kernel<<<blocks_for(n), kThreads, 0, s>>>(x, y, n, f, hit, c);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_occupancy_rays(const float* x, const float* y, std::uint32_t n, const OccupancyFrame& f,
                                  bool floor, std::uint8_t* miss, OccupancyCounters* c, cudaStream_t s) {
  if (n == 0) return cudaSuccess;
  rays_kernel<<<blocks_for(n), kThreads, 0, s>>>(x, y, n, f, floor, miss, c);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_occupancy_update(std::int8_t* evidence, const std::int8_t* prior, std::uint8_t* hit,
                                    std::uint8_t* miss, std::uint32_t cells, int width, const OccupancyLuts* luts,
                                    int decay_steps, OccupancyCounters* c, cudaStream_t s) {
  if (cells == 0) return cudaSuccess;
  update_kernel<<<blocks_for(cells), kThreads, 0, s>>>(evidence, prior, hit, miss, cells, width, luts, decay_steps, c);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

}  // namespace stereonav::cuda::detail
