// The semi-global matcher's inner loops, behind a table of function pointers so that the scalar
// reference and each SIMD version (SSE2 / AVX2 on x86-64, NEON on aarch64) can be chosen at init and
// compared in tests. All integer arithmetic: every version computes exactly the same values.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/stereo/sgm_pixel.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo::sgm {

// Path costs and matching costs are bytes (int16 sums); the constants and per-pixel rules are
// algo's, shared with the CUDA kernels (stereonav/algo/stereo/sgm_pixel.h).
constexpr std::uint8_t kSentinel = sgm_pixel::kSentinel;
constexpr std::uint8_t kBorderCost = sgm_pixel::kBorderCost;
constexpr int kMaxP2 = sgm_pixel::kMaxP2;

// One step along a path (Hirschmüller 2008, eq. 13), for d in [0, nd):
//   L[d] = C[d] + min(Lp[d], Lp[d-1] + P1, Lp[d+1] + P1, min_prev + P2) - min_prev
// where Lp[-1] and Lp[nd] are kSentinel and min_prev = min over d of Lp. Then
// acc_out[d] = acc_in[d] + L[d] (int16; acc_in may be acc_out). Returns min over d of L. The terms
// Lp + P1 and min_prev + P2 saturate at 255, which never changes the minimum (Lp[d] <= 255 is in it).
using StepFn = int (*)(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
                       std::int16_t* acc_out, int nd, int p1, int p2, int min_prev);
// The same step in buffers without sentinels (4-path route: the volume, a block's paths from above,
// a row's left-to-right path): the terms Lp[-1] + P1 and Lp[nd] + P1 are left out (as if 255).
// lp[-1] and lp[nd] must be readable; their values are ignored.
using Step8Fn = int (*)(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd, int p1, int p2,
                        int min_prev);
// That step as the last path of a pixel: out[d] = a[d] + b[d] + e[d] (+ f[d]) + L[d] (int16), the
// pixel's complete sums with 4 paths (a, b, e: the other three paths' bytes; f null) or 5 (f too).
using FinishFn = int (*)(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                         const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out,
                         int nd, int p1, int p2, int min_prev);
// One row's census as the cost kernels read it: the left and right words, and the right words'
// bytes in planes, each reversed (plane k at index width - 1 - x holds byte k of r[x]), so that the
// right pixels x - d for d = 0, 1, ... lie at ascending addresses (SIMD kernels count bits per byte).
// Each plane row is followed by zero bytes up to index width + round_up(nd, 64) - 1, so a kernel may
// read the bytes of d > x (no right pixel) and replace their counts by kBorderCost.
struct CensusRow {
  const std::uint32_t* l;
  const std::uint32_t* r;
  const std::uint8_t* rrev[4];
  int planes;  // bytes per census word that hold bits: 3 (5x5, 24 bits) or 4 (9x7, 31 bits)
  int width;
};
// step8 for the pixels x in [0, n) of a row along a vertical path, each independent of the
// others: lp = lp_row + x * lp_stride (0: one start vector for all), c = c_row + x * nd,
// l = l_row + x * nd, P2 = p2_lut[|row[x] - prow[x]|], min_prev = prev_min[x]; cur_min[x] = the
// step's minimum. One call per row, so the steps overlap in the core.
using Step8ColumnsFn = void (*)(const std::uint8_t* lp_row, std::size_t lp_stride, const std::uint8_t* c_row,
                                std::uint8_t* l_row, const std::int16_t* prev_min, std::int16_t* cur_min,
                                const std::uint8_t* row, const std::uint8_t* prow, const std::int16_t* p2_lut, int n,
                                int nd, int p1);
// The loop of every Step8ColumnsFn, around that version's step8.
template <typename Step>
inline void step8_columns(Step step, const std::uint8_t* lp_row, std::size_t lp_stride, const std::uint8_t* c_row,
                          std::uint8_t* l_row, const std::int16_t* prev_min, std::int16_t* cur_min,
                          const std::uint8_t* row, const std::uint8_t* prow, const std::int16_t* p2_lut, int n, int nd,
                          int p1) {
  for (int x = 0; x < n; ++x) {
    const std::size_t at = static_cast<std::size_t>(x) * static_cast<std::size_t>(nd);
    const int g = row[x] > prow[x] ? row[x] - prow[x] : prow[x] - row[x];
    cur_min[x] = static_cast<std::int16_t>(step(lp_row + x * lp_stride, c_row + at, l_row + at, nd, p1, p2_lut[g], prev_min[x]));
  }
}

// Hamming costs of one row's left pixels [x0, x1): cost[(x - x0) * nd + d] = popcount(l[x] ^ r[x - d])
// for d <= x, kBorderCost for d > x.
using CostRowFn = void (*)(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost);

// The selection at one pixel over its sums s[0..n): best = min s, bd = the first d with s[d] = best,
// rivals = how many d have s[d] <= rival_max(best) (the caller discounts bd and its neighbours);
// and the left-right offers: for each d, rc[d] = s[d], rd[d] = d where s[d] < rc[d].
struct Pick {
  int best, bd, rivals;
};
using PickFn = Pick (*)(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd);

using sgm_pixel::rival_max;  // the uniqueness bound (sgm_pixel.h)

struct Kernels {
  StepFn step;
  CostRowFn cost_row;
  PickFn pick;
  Step8Fn step8;
  FinishFn finish;
  Step8ColumnsFn step8_columns;
};

const Kernels& scalar_kernels();
// Null where this build has no such version (the CPU check is sgm_simd_available()).
const Kernels* sse2_kernels();
const Kernels* avx2_kernels();
const Kernels* avx512_kernels();
const Kernels* neon_kernels();

// The census transform of one row (the windows: SgmCensus). rows[0..6]: the source rows y-3..y+3
// (clamped at the image edge), each padded by 4 replicated pixels on both sides (rows[k][-4..width+3]
// readable). Loops over x innermost so the compiler vectorizes them; integer compares only.
void census_row(const std::uint8_t* const rows[7], int width, SgmCensus window, std::uint32_t* out);

}  // namespace stereonav::stereo::sgm
