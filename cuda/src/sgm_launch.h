// Internal to cuda/: the semi-global matcher's stage launches (sgm.cu), called from gpu_sgm.cpp.
// Pointers are device pointers; images are dense (width per row); volumes are pixel-major,
// (y * width + x) * nd + d. Every launch checks its launch error and returns it; none allocates.
#pragma once

#include <cuda_runtime_api.h>

#include <cstdint>

#include "stereonav/algo/stereo/sgm_pixel.h"

namespace stereonav::cuda::detail {

struct SgmDims {
  int width, height, nd;
};

// Both views' census (sgm_pixel::census_at), one thread per pixel.
cudaError_t launch_sgm_census(const std::uint8_t* left, const std::uint8_t* right, SgmDims dims,
                              stereo::sgm_pixel::CensusWindow window, std::uint32_t* census_l, std::uint32_t* census_r,
                              cudaStream_t s);
// The cost volume (sgm_pixel::matching_cost), one thread per (pixel, d).
cudaError_t launch_sgm_costs(const std::uint32_t* census_l, const std::uint32_t* census_r, SgmDims dims,
                             std::uint8_t* cost, cudaStream_t s);
// The paths of one direction (dx, dy) (sgm_pixel::path_direction), one warp per path line: each
// path value added into `sums` (written instead where !accumulate: the first direction).
// p2_lut[g] = sgm_pixel::adapted_p2 at |dI| = g.
cudaError_t launch_sgm_paths(const std::uint8_t* left, const std::uint8_t* cost, SgmDims dims, int dx, int dy, int p1,
                             int p2, const std::int16_t* p2_lut, bool accumulate, std::int16_t* sums, cudaStream_t s);
// Right pixels' disparities for the left-right check (sgm_pixel::right_disparity_at).
cudaError_t launch_sgm_right_disparity(const std::int16_t* sums, SgmDims dims, std::int16_t* right_disp, cudaStream_t s);
// Winner, uniqueness and sub-pixel fit per pixel (sgm_pixel::select_at) into `disp`.
cudaError_t launch_sgm_select(const std::int16_t* sums, SgmDims dims, int uniqueness, std::int16_t* disp,
                              cudaStream_t s);
// The left-right check of `disp` in place (sgm_pixel::lr_checked_at); nothing for max_diff < 0.
cudaError_t launch_sgm_lr_check(const std::int16_t* right_disp, SgmDims dims, int max_diff, std::int16_t* disp,
                                cudaStream_t s);
// 3x3 median (sgm_pixel::median_at) of `in` into `out`.
cudaError_t launch_sgm_median(const std::int16_t* in, SgmDims dims, std::int16_t* out, cudaStream_t s);

}  // namespace stereonav::cuda::detail
