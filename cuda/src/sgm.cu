// Stage kernels of the semi-global matcher (sgm_launch.h), one kernel per stage as in libSGM. Each
// thread runs one of sgm_pixel.h's per-pixel functions, the code the CPU matcher and the host tests
// run; the path kernel runs sgm_pixel::path_step for a line's disparities across one warp. All
// integer arithmetic, so the result is the CPU's bit for bit (the sums are exact in any order).
#include "check.h"
#include "sgm_launch.h"

namespace stereonav::cuda::detail {
namespace {

namespace px = stereo::sgm_pixel;

constexpr int kTileX = 32, kTileY = 8;  // per-pixel kernels: 256 threads over a 32 x 8 tile
constexpr int kPathWarps = 4;            // path lines per block of the path kernel
constexpr unsigned kFullMask = 0xffffffffu;

dim3 pixel_grid(SgmDims d, int layers = 1) {
  return dim3(static_cast<unsigned>((d.width + kTileX - 1) / kTileX), static_cast<unsigned>((d.height + kTileY - 1) / kTileY),
              static_cast<unsigned>(layers));
}

__global__ void census_kernel(const std::uint8_t* __restrict__ left, const std::uint8_t* __restrict__ right, SgmDims d,
                              px::CensusWindow window, std::uint32_t* __restrict__ census_l,
                              std::uint32_t* __restrict__ census_r) {
  const int x = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  const int y = static_cast<int>(blockIdx.y * blockDim.y + threadIdx.y);
  if (x >= d.width || y >= d.height) return;
  const bool is_right = blockIdx.z == 1;
  const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(d.width) + static_cast<std::size_t>(x);
  (is_right ? census_r : census_l)[i] =
      px::census_at(is_right ? right : left, static_cast<std::size_t>(d.width), d.width, d.height, x, y, window);
}

__global__ void cost_kernel(const std::uint32_t* __restrict__ census_l, const std::uint32_t* __restrict__ census_r,
                            SgmDims d, std::uint8_t* __restrict__ cost) {
  const std::size_t nd = static_cast<std::size_t>(d.nd), w = static_cast<std::size_t>(d.width);
  const std::size_t n = w * static_cast<std::size_t>(d.height) * nd;
  const std::size_t step = static_cast<std::size_t>(gridDim.x) * blockDim.x;
  for (std::size_t i = static_cast<std::size_t>(blockIdx.x) * blockDim.x + threadIdx.x; i < n; i += step) {
    const std::size_t pix = i / nd, y = pix / w;
    const int x = static_cast<int>(pix - y * w), disp = static_cast<int>(i - pix * nd);
    cost[i] = static_cast<std::uint8_t>(px::matching_cost(census_l[pix], census_r + y * w, x, disp));
  }
}

// One warp per path line. The previous pixel's path values live in shared memory with a sentinel
// on each side ([0] and [nd + 1]); two slots ping-pong. Lane l computes d = l, l + 32, ...; the
// minimum over d (the next step's min_prev) is a warp reduction.
__global__ void path_kernel(const std::uint8_t* __restrict__ left, const std::uint8_t* __restrict__ cost, SgmDims d,
                            int dx, int dy, int p1, int p2, const std::int16_t* __restrict__ p2_lut, bool accumulate,
                            std::int16_t* __restrict__ sums) {
  extern __shared__ std::uint8_t path_smem[];
  const int warp = static_cast<int>(threadIdx.x) / 32, lane = static_cast<int>(threadIdx.x) % 32;
  const int line = static_cast<int>(blockIdx.x) * kPathWarps + warp;
  if (line >= px::path_lines(d.width, d.height, dx, dy)) return;  // the whole warp: no block-wide sync follows
  const int nd = d.nd, slot = nd + 2;
  std::uint8_t* prev = path_smem + static_cast<std::size_t>(warp) * 2 * static_cast<std::size_t>(slot);
  std::uint8_t* cur = prev + slot;
  // A path's start: Lp = 0 with the sentinels around it, min_prev = 0 (as the CPU's zero path).
  for (int i = lane; i < slot; i += 32) {
    const std::uint8_t v = i == 0 || i == slot - 1 ? px::kSentinel : 0;
    prev[i] = v;
    cur[i] = v;
  }
  __syncwarp();
  int x = 0, y = 0;
  px::path_line_start(line, d.width, d.height, dx, dy, &x, &y);
  const std::size_t w = static_cast<std::size_t>(d.width);
  int min_prev = 0;
  for (bool start = true; x >= 0 && x < d.width && y >= 0 && y < d.height; start = false) {
    int p2_here = p2;
    if (!start) {
      const int g = static_cast<int>(left[static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)]) -
                    static_cast<int>(left[static_cast<std::size_t>(y - dy) * w + static_cast<std::size_t>(x - dx)]);
      p2_here = p2_lut[g < 0 ? -g : g];
    }
    const int base = px::path_base(min_prev, p2_here);
    const std::size_t pix = (static_cast<std::size_t>(y) * w + static_cast<std::size_t>(x)) * static_cast<std::size_t>(nd);
    int local_min = 255;
    for (int k = lane; k < nd; k += 32) {
      const int v = px::path_step(cost[pix + k], prev[k], prev[k + 1], prev[k + 2], p1, base, min_prev);
      cur[k + 1] = static_cast<std::uint8_t>(v);
      sums[pix + k] = static_cast<std::int16_t>(accumulate ? sums[pix + k] + v : v);
      local_min = px::min_of(local_min, v);
    }
    for (int o = 16; o > 0; o >>= 1) local_min = px::min_of(local_min, __shfl_xor_sync(kFullMask, local_min, o));
    __syncwarp();  // every lane's reads of prev and writes of cur are done before the slots swap
    min_prev = local_min;
    std::uint8_t* t = prev;
    prev = cur;
    cur = t;
    x += dx;
    y += dy;
  }
}

__global__ void right_disparity_kernel(const std::int16_t* __restrict__ sums, SgmDims d,
                                       std::int16_t* __restrict__ right_disp) {
  const int x = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  const int y = static_cast<int>(blockIdx.y * blockDim.y + threadIdx.y);
  if (x >= d.width || y >= d.height) return;
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(d.width);
  right_disp[row + static_cast<std::size_t>(x)] =
      static_cast<std::int16_t>(px::right_disparity_at(sums + row * static_cast<std::size_t>(d.nd), d.width, d.nd, x));
}

__global__ void select_kernel(const std::int16_t* __restrict__ sums, SgmDims d, int uniqueness,
                              std::int16_t* __restrict__ disp) {
  const int x = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  const int y = static_cast<int>(blockIdx.y * blockDim.y + threadIdx.y);
  if (x >= d.width || y >= d.height) return;
  const std::size_t pix = static_cast<std::size_t>(y) * static_cast<std::size_t>(d.width) + static_cast<std::size_t>(x);
  disp[pix] = px::select_at(sums + pix * static_cast<std::size_t>(d.nd), x, d.nd, uniqueness);
}

__global__ void lr_check_kernel(const std::int16_t* __restrict__ right_disp, SgmDims d, int max_diff,
                                std::int16_t* __restrict__ disp) {
  const int x = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  const int y = static_cast<int>(blockIdx.y * blockDim.y + threadIdx.y);
  if (x >= d.width || y >= d.height) return;
  const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(d.width);
  disp[row + static_cast<std::size_t>(x)] = px::lr_checked_at(disp[row + static_cast<std::size_t>(x)], right_disp + row, x, max_diff);
}

__global__ void median_kernel(const std::int16_t* __restrict__ in, SgmDims d, std::int16_t* __restrict__ out) {
  const int x = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
  const int y = static_cast<int>(blockIdx.y * blockDim.y + threadIdx.y);
  if (x >= d.width || y >= d.height) return;
  out[static_cast<std::size_t>(y) * static_cast<std::size_t>(d.width) + static_cast<std::size_t>(x)] =
      px::median_at(in, static_cast<std::size_t>(d.width), d.width, d.height, x, y);
}

}  // namespace

cudaError_t launch_sgm_census(const std::uint8_t* left, const std::uint8_t* right, SgmDims dims,
                              stereo::sgm_pixel::CensusWindow window, std::uint32_t* census_l, std::uint32_t* census_r,
                              cudaStream_t s) {
  census_kernel<<<pixel_grid(dims, 2), dim3(kTileX, kTileY), 0, s>>>(left, right, dims, window, census_l, census_r);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_sgm_costs(const std::uint32_t* census_l, const std::uint32_t* census_r, SgmDims dims,
                             std::uint8_t* cost, cudaStream_t s) {
  constexpr unsigned kThreads = 256, kMaxBlocks = 1u << 20;  // grid-stride beyond 2^28 elements
  const std::size_t n = static_cast<std::size_t>(dims.width) * static_cast<std::size_t>(dims.height) *
                        static_cast<std::size_t>(dims.nd);
  const std::size_t blocks = (n + kThreads - 1) / kThreads;
  cost_kernel<<<static_cast<unsigned>(blocks < kMaxBlocks ? blocks : kMaxBlocks), kThreads, 0, s>>>(census_l, census_r,
                                                                                                  dims, cost);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_sgm_paths(const std::uint8_t* left, const std::uint8_t* cost, SgmDims dims, int dx, int dy, int p1,
                             int p2, const std::int16_t* p2_lut, bool accumulate, std::int16_t* sums, cudaStream_t s) {
  const int lines = px::path_lines(dims.width, dims.height, dx, dy);
  const unsigned blocks = static_cast<unsigned>((lines + kPathWarps - 1) / kPathWarps);
  const std::size_t smem = static_cast<std::size_t>(kPathWarps) * 2 * static_cast<std::size_t>(dims.nd + 2);
  path_kernel<<<blocks, kPathWarps * 32, smem, s>>>(left, cost, dims, dx, dy, p1, p2, p2_lut, accumulate, sums);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_sgm_right_disparity(const std::int16_t* sums, SgmDims dims, std::int16_t* right_disp, cudaStream_t s) {
  right_disparity_kernel<<<pixel_grid(dims), dim3(kTileX, kTileY), 0, s>>>(sums, dims, right_disp);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_sgm_select(const std::int16_t* sums, SgmDims dims, int uniqueness, std::int16_t* disp,
                              cudaStream_t s) {
  select_kernel<<<pixel_grid(dims), dim3(kTileX, kTileY), 0, s>>>(sums, dims, uniqueness, disp);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_sgm_lr_check(const std::int16_t* right_disp, SgmDims dims, int max_diff, std::int16_t* disp,
                                cudaStream_t s) {
  if (max_diff < 0) return cudaSuccess;
  lr_check_kernel<<<pixel_grid(dims), dim3(kTileX, kTileY), 0, s>>>(right_disp, dims, max_diff, disp);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

cudaError_t launch_sgm_median(const std::int16_t* in, SgmDims dims, std::int16_t* out, cudaStream_t s) {
  median_kernel<<<pixel_grid(dims), dim3(kTileX, kTileY), 0, s>>>(in, dims, out);
  STEREONAV_CUDA_LAUNCHED();
  return cudaSuccess;
}

}  // namespace stereonav::cuda::detail
