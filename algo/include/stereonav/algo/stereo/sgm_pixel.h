// The semi-global matcher's per-pixel rules, shared by the CPU matcher (app/stereo, the reference)
// and cuda/'s kernels (STEREONAV_HD, common/hd.h), so both compute the same integers by the same
// code: the census bit rules of both windows, the Hamming cost with its border rule, one path step
// for one disparity, the gradient-adapted P2, the uniqueness bound, the selection of one pixel with
// its sub-pixel parabola, the left-right tie rule and check, and the median of nine.
// docs/stereo.md ("The semi-global matcher") describes the algorithm; docs/cuda.md the kernels.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/algo/common/hd.h"

namespace stereonav::stereo::sgm_pixel {

// k5x5 = the 24 neighbours of a 5x5 window compared with the centre (Zabih & Woodfill 1994);
// kCs9x7 = the 31 centre-symmetric pairs of a 9x7 window (libSGM's default).
enum class CensusWindow : std::uint8_t { k5x5, kCs9x7 };

// Path costs and matching costs are bytes: a path value is at most C + P2 <= 32 + 223 = 255. A path
// buffer's entries just outside [0, nd) hold kSentinel: never below a real value, and x + P1
// saturates at it.
constexpr std::uint8_t kSentinel = 255;
// The cost of a disparity whose right pixel lies left of the image (d > x): above any Hamming cost.
constexpr std::uint8_t kBorderCost = 32;
constexpr int kMaxP2 = 255 - kBorderCost;
constexpr std::int16_t kNoMatch = -16;  // 1/16 px, as OpenCV with min disparity 0

STEREONAV_HD constexpr int min_of(int a, int b) { return a < b ? a : b; }
STEREONAV_HD constexpr int max_of(int a, int b) { return a < b ? b : a; }

// ---- Census --------------------------------------------------------------------------------------
// Bit `bit` of a pixel p's census is set where I(p + a) < I(p + b), offsets (dy, dx); pixels outside
// the image are the nearest edge pixel (rows and columns clamped).
struct CensusPair {
  int ay, ax, by, bx;
};
STEREONAV_HD constexpr int census_bits(CensusWindow w) { return w == CensusWindow::k5x5 ? 24 : 31; }
// 5x5: the neighbours o in row-major order (dy, then dx, from -2), the centre skipped; a = o, b = 0.
// 9x7: o over the upper half: dy = 0 with dx = 1..4, then dy = 1..3 with dx = -4..4; a = -o, b = o.
STEREONAV_HD constexpr CensusPair census_pair(CensusWindow w, int bit) {
  if (w == CensusWindow::k5x5) {
    const int i = bit < 12 ? bit : bit + 1;
    return CensusPair{i / 5 - 2, i % 5 - 2, 0, 0};
  }
  const int dy = bit < 4 ? 0 : 1 + (bit - 4) / 9;
  const int dx = bit < 4 ? bit + 1 : (bit - 4) % 9 - 4;
  return CensusPair{-dy, -dx, dy, dx};
}
// The census of one pixel; at(dy, dx) returns the (clamped) intensity at that offset from it.
template <typename At>
STEREONAV_HD inline std::uint32_t census_pixel(CensusWindow w, const At& at) {
  std::uint32_t c = 0;
  const int n = census_bits(w);
  for (int bit = 0; bit < n; ++bit) {
    const CensusPair q = census_pair(w, bit);
    c |= static_cast<std::uint32_t>(at(q.ay, q.ax) < at(q.by, q.bx)) << bit;
  }
  return c;
}

// ---- Matching cost -------------------------------------------------------------------------------
STEREONAV_HD inline int hamming(std::uint32_t a, std::uint32_t b) {
#if defined(__CUDA_ARCH__)
  return __popc(a ^ b);
#else
  return __builtin_popcount(a ^ b);
#endif
}
// The cost of left pixel x at disparity d: Hamming(census_l[x], census_r[x - d]) for d <= x, else
// kBorderCost. `right_row` is the right view's census row.
STEREONAV_HD inline int matching_cost(std::uint32_t left_census, const std::uint32_t* right_row, int x, int d) {
  return d <= x ? hamming(left_census, right_row[x - d]) : kBorderCost;
}

// ---- Path aggregation ----------------------------------------------------------------------------
// One step along a path (Hirschmüller 2008, eq. 13) for one d:
//   L[d] = C[d] + min(Lp[d], Lp[d-1] + P1, Lp[d+1] + P1, min_prev + P2) - min_prev
// with Lp[-1] = Lp[nd] = kSentinel and min_prev = min over d of Lp (0, with Lp all 0, at a path's
// start). The terms with P1 and P2 saturate at 255, which never changes the minimum (Lp[d] <= 255 is
// in it). `base` = path_base(min_prev, P2), the same for every d of the step.
STEREONAV_HD inline int path_base(int min_prev, int p2) { return min_of(min_prev + p2, 255); }
STEREONAV_HD inline int path_step(int cost, int lp_below, int lp_d, int lp_above, int p1, int base, int min_prev) {
  const int b = min_of(lp_below + p1, 255);
  const int e = min_of(lp_above + p1, 255);
  return cost + (min_of(min_of(lp_d, b), min_of(e, base)) - min_prev);
}
// P2 at an intensity step |dI| (grey levels) between a pixel and its path predecessor in the left
// view: max(P1 + 1, P2 * k / (k + |dI|)); k = 0: P2 unchanged.
STEREONAV_HD inline int adapted_p2(int p1, int p2, int k, int abs_grad) {
  return max_of(p1 + 1, k > 0 ? p2 * k / (k + abs_grad) : p2);
}

// ---- Selection -----------------------------------------------------------------------------------
// s is a rival of the best when s * (100 - u) < best * 100, i.e. s <= (best * 100 - 1) / (100 - u)
// (s >= 0); -1 (nothing) for best = 0 or u = 0.
STEREONAV_HD inline int rival_max(int best, int uniqueness) {
  return uniqueness > 0 && best > 0 ? (best * 100 - 1) / (100 - uniqueness) : -1;
}
// The parabola through (d-1, cm), (d, best), (d+1, cp): the offset of its vertex in 1/16 px,
// rounded half away from zero; 0 where the three do not make a valley.
STEREONAV_HD inline int subpixel16(int cm, int best, int cp) {
  const int denom = cm + cp - 2 * best;
  if (denom <= 0) return 0;
  return (8 * (cm - cp) + (cm > cp ? denom / 2 : -denom / 2)) / denom;
}
// A scan of one pixel's sums s[0..n): the lowest, the first d holding it, and how many d are at or
// below rival_max(best) (the selection discounts the best and its neighbours).
struct SumScan {
  int best, bd, rivals;
};
STEREONAV_HD inline SumScan scan_sums(const std::int16_t* s, int n, int uniqueness) {
  SumScan r{32767, 0, 0};
  for (int d = 0; d < n; ++d) {
    if (s[d] < r.best) {
      r.best = s[d];
      r.bd = d;
    }
  }
  const int thr = rival_max(r.best, uniqueness);
  for (int d = 0; d < n; ++d) r.rivals += s[d] <= thr ? 1 : 0;
  return r;
}
// The disparity (1/16 px) of a pixel whose sums s[0..dmax] scanned to `scan`, or kNoMatch: the
// winner must lie before the end of the range (the true disparity may lie beyond it), have no rival
// other than its two neighbours, and gets the parabola's sub-pixel offset.
STEREONAV_HD inline std::int16_t select_disparity(const std::int16_t* s, const SumScan& scan, int dmax, int uniqueness) {
  const int bd = scan.bd;
  if (bd >= dmax) return kNoMatch;
  if (uniqueness > 0) {
    const int thr = rival_max(scan.best, uniqueness);
    int rivals = scan.rivals;
    for (int d = max_of(bd - 1, 0); d <= bd + 1; ++d) rivals -= s[d] <= thr ? 1 : 0;  // bd + 1 <= dmax
    if (rivals != 0) return kNoMatch;
  }
  const int sub16 = bd > 0 ? subpixel16(s[bd - 1], scan.best, s[bd + 1]) : 0;
  return static_cast<std::int16_t>(bd * 16 + sub16);
}

// ---- Left-right check ----------------------------------------------------------------------------
// Right pixel xr takes, from the left pixels xr + d offering it sum s at d, the lowest sum; among
// equal sums the largest d (the rightmost left pixel). True where offer (s, d) replaces (cur_s, cur_d).
STEREONAV_HD inline bool right_offer_wins(int s, int d, int cur_s, int cur_d) {
  return s < cur_s || (s == cur_s && d > cur_d);
}
// A left match d16 (1/16 px, not kNoMatch) survives where the right pixel it lands on, matched the
// other way to `back` (integer d; < 0 = none), points back within max_diff pixels.
STEREONAV_HD inline int lr_disparity(int d16) { return (d16 + 8) >> 4; }
STEREONAV_HD inline bool lr_consistent(int d, int back, int max_diff) {
  return back >= 0 && (back > d ? back - d : d - back) <= max_diff;
}

// ---- Median --------------------------------------------------------------------------------------
// The median of nine values: Paeth's 19 compare-exchanges (Graphics Gems, "median of 9"). p is
// reordered.
STEREONAV_HD inline void sort2(std::int16_t& a, std::int16_t& b) {
  const std::int16_t lo = a < b ? a : b, hi = a < b ? b : a;
  a = lo;
  b = hi;
}
STEREONAV_HD inline std::int16_t median9(std::int16_t p[9]) {
  // Written out (no table) so the CPU's row loop stays a straight-line network it can vectorise.
  sort2(p[1], p[2]); sort2(p[4], p[5]); sort2(p[7], p[8]); sort2(p[0], p[1]); sort2(p[3], p[4]);
  sort2(p[6], p[7]); sort2(p[1], p[2]); sort2(p[4], p[5]); sort2(p[7], p[8]); sort2(p[0], p[3]);
  sort2(p[5], p[8]); sort2(p[4], p[7]); sort2(p[3], p[6]); sort2(p[1], p[4]); sort2(p[2], p[5]);
  sort2(p[4], p[7]); sort2(p[4], p[2]); sort2(p[6], p[4]); sort2(p[4], p[2]);
  return p[4];
}

// ---- One pixel of each stage, as the GPU's threads run them ---------------------------------------
// The CPU matcher computes the same values row by row (app/stereo); cuda/'s kernels run one of these
// per thread, and tests/unit/stereo/test_sgm_pixel.cpp runs them on the host against the CPU matcher.

// The census of pixel (x, y) of a w x h image (rows `stride` bytes apart), edges clamped.
STEREONAV_HD inline std::uint32_t census_at(const std::uint8_t* img, std::size_t stride, int w, int h, int x, int y,
                                            CensusWindow window) {
  const auto at = [=](int dy, int dx) -> int {
    const int yy = min_of(max_of(y + dy, 0), h - 1), xx = min_of(max_of(x + dx, 0), w - 1);
    return img[static_cast<std::size_t>(yy) * stride + static_cast<std::size_t>(xx)];
  };
  return census_pixel(window, at);
}

// Path lines: a direction walks (dx, dy) (each -1, 0 or 1, not both 0) and restarts wherever its
// predecessor (x - dx, y - dy) lies outside the image. Its lines: h rows, w columns, or w + h - 1
// diagonals; every pixel lies on exactly one. Line `line` starts at (*x, *y).
STEREONAV_HD inline int path_lines(int w, int h, int dx, int dy) { return dy == 0 ? h : dx == 0 ? w : w + h - 1; }
STEREONAV_HD inline void path_line_start(int line, int w, int h, int dx, int dy, int* x, int* y) {
  const int x_edge = dx > 0 ? 0 : w - 1, y_edge = dy > 0 ? 0 : h - 1;
  if (dy == 0) {
    *x = x_edge;
    *y = line;
  } else if (dx == 0 || line < w) {
    *x = line;
    *y = y_edge;
  } else {
    *x = x_edge;
    *y = y_edge + dy * (line - w + 1);
  }
}
// The walking directions of `paths` (4, 5 or 8) paths, (dx, dy) for k in [0, paths): 4 the
// horizontal and vertical ones, 8 also the diagonals, 5 every direction walking down or sideways
// (the paths that arrive from above: one top-to-bottom pass computes them all).
STEREONAV_HD inline void path_direction(int paths, int k, int* dx, int* dy) {
  const int t[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  const int five[5] = {0, 1, 2, 4, 5};
  const int i = paths == 5 ? five[k] : k;
  *dx = t[i][0];
  *dy = t[i][1];
}

// The selection of left pixel x from its complete sums s[0..nd): over d <= min(nd - 1, x).
STEREONAV_HD inline std::int16_t select_at(const std::int16_t* s, int x, int nd, int uniqueness) {
  const int dmax = min_of(nd - 1, x);
  return select_disparity(s, scan_sums(s, dmax + 1, uniqueness), dmax, uniqueness);
}
// The disparity of right pixel xr from the row's sums (`row_sums` + (x * nd + d) = S(x, d)): the
// winner of the offers S(xr + d, d) for d <= min(nd - 1, w - 1 - xr) under right_offer_wins.
STEREONAV_HD inline int right_disparity_at(const std::int16_t* row_sums, int w, int nd, int xr) {
  int best_s = 32767, best_d = -1;
  const int dmax = min_of(nd - 1, w - 1 - xr);
  for (int d = 0; d <= dmax; ++d) {
    const int s = row_sums[static_cast<std::size_t>(xr + d) * static_cast<std::size_t>(nd) + static_cast<std::size_t>(d)];
    if (right_offer_wins(s, d, best_s, best_d)) {
      best_s = s;
      best_d = d;
    }
  }
  return best_d;
}
// Left pixel x's result after the left-right check (`right_disp`: the row's right_disparity_at).
STEREONAV_HD inline std::int16_t lr_checked_at(std::int16_t d16, const std::int16_t* right_disp, int x, int max_diff) {
  if (max_diff < 0 || d16 == kNoMatch) return d16;
  const int d = lr_disparity(d16);
  const int back = x - d >= 0 ? right_disp[x - d] : -1;
  return lr_consistent(d, back, max_diff) ? d16 : kNoMatch;
}
// The 3x3 median at (x, y) of a w x h int16 image (`stride` elements), edges repeated.
STEREONAV_HD inline std::int16_t median_at(const std::int16_t* img, std::size_t stride, int w, int h, int x, int y) {
  std::int16_t p[9];
  int i = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    const std::int16_t* r = img + static_cast<std::size_t>(min_of(max_of(y + dy, 0), h - 1)) * stride;
    for (int dx = -1; dx <= 1; ++dx) p[i++] = r[min_of(max_of(x + dx, 0), w - 1)];
  }
  return median9(p);
}

}  // namespace stereonav::stereo::sgm_pixel
