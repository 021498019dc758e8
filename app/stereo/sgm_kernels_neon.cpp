// NEON version of the matcher's inner loops (sgm_kernels.h), aarch64 only (NEON is part of the
// base architecture there). Same integers as the scalar reference.
#include "sgm_kernels.h"

#if defined(__aarch64__)
#include <arm_neon.h>

#include <algorithm>

namespace stereonav::stereo::sgm {
namespace {

int step_neon(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
              std::int16_t* acc_out, int nd, int p1, int p2, int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  const uint8x16_t vp1 = vdupq_n_u8(static_cast<std::uint8_t>(p1));
  const uint8x16_t vbase = vdupq_n_u8(static_cast<std::uint8_t>(base));
  const uint8x16_t vprev = vdupq_n_u8(static_cast<std::uint8_t>(min_prev));
  uint8x16_t vmn = vdupq_n_u8(255);
  int d = 0;
  for (; d + 16 <= nd; d += 16) {
    const uint8x16_t a = vld1q_u8(lp + d);
    const uint8x16_t b = vqaddq_u8(vld1q_u8(lp + d - 1), vp1);
    const uint8x16_t e = vqaddq_u8(vld1q_u8(lp + d + 1), vp1);
    const uint8x16_t m = vminq_u8(vminq_u8(a, b), vminq_u8(e, vbase));
    const uint8x16_t v = vaddq_u8(vsubq_u8(m, vprev), vld1q_u8(c + d));
    vst1q_u8(l + d, v);
    // int16 + widened byte: the same bits as unsigned 16-bit arithmetic.
    const uint16x8_t in0 = vreinterpretq_u16_s16(vld1q_s16(acc_in + d));
    const uint16x8_t in1 = vreinterpretq_u16_s16(vld1q_s16(acc_in + d + 8));
    vst1q_s16(acc_out + d, vreinterpretq_s16_u16(vaddw_u8(in0, vget_low_u8(v))));
    vst1q_s16(acc_out + d + 8, vreinterpretq_s16_u16(vaddw_u8(in1, vget_high_u8(v))));
    vmn = vminq_u8(vmn, v);
  }
  int mn = vminvq_u8(vmn);
  for (; d < nd; ++d) {
    const int b = std::min(lp[d - 1] + p1, 255), e = std::min(lp[d + 1] + p1, 255);
    const int v = c[d] + (std::min(std::min(static_cast<int>(lp[d]), b), std::min(e, base)) - min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    acc_out[d] = static_cast<std::int16_t>(acc_in[d] + v);
    mn = std::min(mn, v);
  }
  return mn;
}

// Hamming costs, 16 disparities at a time: per census byte plane, the reversed right bytes XOR the
// left byte, counted by cnt and added as bytes; lanes with d > x (no right pixel: the planes' zero
// padding was read) become kBorderCost.
void cost_row_neon(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost) {
  static const std::uint8_t kLanes[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  const uint8x16_t lanes = vld1q_u8(kLanes), border = vdupq_n_u8(kBorderCost);
  const std::uint32_t *l = row.l, *r = row.r;
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const std::uint32_t lx = l[x];
    const std::ptrdiff_t base = row.width - 1 - x;
    uint8x16_t lb[4];
    for (int k = 0; k < row.planes; ++k) lb[k] = vdupq_n_u8(static_cast<std::uint8_t>((lx >> (8 * k)) & 0xFF));
    int d = 0;
    for (; d + 16 <= nd; d += 16) {
      uint8x16_t acc = vdupq_n_u8(0);
      for (int k = 0; k < row.planes; ++k) acc = vaddq_u8(acc, vcntq_u8(veorq_u8(vld1q_u8(row.rrev[k] + base + d), lb[k])));
      const int t = x - d;  // lanes above t have no right pixel
      if (t < 0) {
        acc = border;
      } else if (t < 15) {
        acc = vbslq_u8(vcgtq_u8(lanes, vdupq_n_u8(static_cast<std::uint8_t>(t))), border, acc);
      }
      vst1q_u8(c + d, acc);
    }
    for (; d < nd; ++d) c[d] = d <= x ? static_cast<std::uint8_t>(__builtin_popcount(lx ^ r[x - d])) : kBorderCost;
  }
}

Pick pick_neon(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  static const std::int16_t kLanes[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  int16x8_t dv = vld1q_s16(kLanes);
  const int16x8_t step8 = vdupq_n_s16(8);
  int16x8_t vmin = vdupq_n_s16(32767);
  int d = 0;
  for (; d + 8 <= n; d += 8) {
    const int16x8_t v = vld1q_s16(s + d), c = vld1q_s16(rc + d), r = vld1q_s16(rd + d);
    const uint16x8_t better = vcltq_s16(v, c);
    vst1q_s16(rc + d, vminq_s16(v, c));
    vst1q_s16(rd + d, vbslq_s16(better, dv, r));
    vmin = vminq_s16(vmin, v);
    dv = vaddq_s16(dv, step8);
  }
  Pick p{d > 0 ? vminvq_s16(vmin) : 32767, 0, 0};
  if (d > 0) {
    for (int e = 0; e < d; ++e) {
      if (s[e] == p.best) {
        p.bd = e;
        break;
      }
    }
  }
  for (; d < n; ++d) {
    if (s[d] < p.best) {
      p.best = s[d];
      p.bd = d;
    }
    if (s[d] < rc[d]) {
      rc[d] = s[d];
      rd[d] = static_cast<std::int16_t>(d);
    }
  }
  const int thr = rival_max(p.best, uniqueness);
  const int16x8_t vt = vdupq_n_s16(static_cast<std::int16_t>(thr));
  uint16x8_t count = vdupq_n_u16(0);
  int e = 0;
  for (; e + 8 <= n; e += 8) count = vsubq_u16(count, vcleq_s16(vld1q_s16(s + e), vt));  // all-ones = -1
  p.rivals = static_cast<int>(vaddvq_u16(count));
  for (; e < n; ++e) p.rivals += s[e] <= thr ? 1 : 0;
  return p;
}

// step8 / finish: the edge terms (d - 1 < 0, d + 1 >= nd) forced to 255 in the first and last
// vectors instead of sentinels in memory; the scalar tail does the same.
// kSums: 0 none, 3 out = a + b + e + L, 4 out = a + b + e + f + L.
template <int kSums>
int step8_neon_impl(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                    const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out, int nd,
                    int p1, int p2, int min_prev) {
  static const std::uint8_t kFirst[16] = {255, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  static const std::uint8_t kLast[16] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 255};
  const int base = std::min(min_prev + p2, 255);
  const uint8x16_t vp1 = vdupq_n_u8(static_cast<std::uint8_t>(p1));
  const uint8x16_t vbase = vdupq_n_u8(static_cast<std::uint8_t>(base));
  const uint8x16_t vprev = vdupq_n_u8(static_cast<std::uint8_t>(min_prev));
  const uint8x16_t first = vld1q_u8(kFirst), last = vld1q_u8(kLast);
  uint8x16_t vmn = vdupq_n_u8(255);
  int d = 0;
  for (; d + 16 <= nd; d += 16) {
    const uint8x16_t va = vld1q_u8(lp + d);
    uint8x16_t lo = vqaddq_u8(vld1q_u8(lp + d - 1), vp1);
    uint8x16_t hi = vqaddq_u8(vld1q_u8(lp + d + 1), vp1);
    if (d == 0) lo = vorrq_u8(lo, first);
    if (d + 16 == nd) hi = vorrq_u8(hi, last);
    const uint8x16_t m = vminq_u8(vminq_u8(va, lo), vminq_u8(hi, vbase));
    const uint8x16_t v = vaddq_u8(vsubq_u8(m, vprev), vld1q_u8(c + d));
    vst1q_u8(l + d, v);
    if constexpr (kSums != 0) {
      const uint8x16_t x = vld1q_u8(a + d), y = vld1q_u8(b + d), z = vld1q_u8(e + d);
      uint16x8_t s0 = vaddq_u16(vaddl_u8(vget_low_u8(x), vget_low_u8(y)), vaddl_u8(vget_low_u8(z), vget_low_u8(v)));
      uint16x8_t s1 = vaddq_u16(vaddl_u8(vget_high_u8(x), vget_high_u8(y)), vaddl_u8(vget_high_u8(z), vget_high_u8(v)));
      if constexpr (kSums == 4) {
        const uint8x16_t u = vld1q_u8(f + d);
        s0 = vaddw_u8(s0, vget_low_u8(u));
        s1 = vaddw_u8(s1, vget_high_u8(u));
      }
      vst1q_s16(out + d, vreinterpretq_s16_u16(s0));
      vst1q_s16(out + d + 8, vreinterpretq_s16_u16(s1));
    }
    vmn = vminq_u8(vmn, v);
  }
  int mn = vminvq_u8(vmn);
  for (; d < nd; ++d) {
    const int lo = d > 0 ? std::min(lp[d - 1] + p1, 255) : 255;
    const int hi = d + 1 < nd ? std::min(lp[d + 1] + p1, 255) : 255;
    const int v = c[d] + (std::min(std::min(static_cast<int>(lp[d]), lo), std::min(hi, base)) - min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    if constexpr (kSums != 0) out[d] = static_cast<std::int16_t>(a[d] + b[d] + e[d] + (kSums == 4 ? f[d] : 0) + v);
    mn = std::min(mn, v);
  }
  return mn;
}

int step8_neon(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd, int p1, int p2, int min_prev) {
  return step8_neon_impl<0>(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}
int finish_neon(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out, int nd, int p1,
                int p2, int min_prev) {
  return f != nullptr ? step8_neon_impl<4>(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev)
                      : step8_neon_impl<3>(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev);
}

void step8_columns_neon(const std::uint8_t* lp_row, std::size_t lp_stride, const std::uint8_t* c_row,
                        std::uint8_t* l_row, const std::int16_t* prev_min, std::int16_t* cur_min, const std::uint8_t* row,
                        const std::uint8_t* prow, const std::int16_t* p2_lut, int n, int nd, int p1) {
  step8_columns(step8_neon, lp_row, lp_stride, c_row, l_row, prev_min, cur_min, row, prow, p2_lut, n, nd, p1);
}

}  // namespace

const Kernels* neon_kernels() {
  static const Kernels k{step_neon, cost_row_neon, pick_neon, step8_neon, finish_neon, step8_columns_neon};
  return &k;
}

}  // namespace stereonav::stereo::sgm

#endif
