// NEON version of the matcher's inner loops (sgm_kernels.h), aarch64 only (NEON is part of the
// base architecture there). Same integers as the scalar reference.
#include "sgm_kernels.h"

#if defined(__aarch64__)
#include <arm_neon.h>

#include <algorithm>

namespace stereonav::stereo::sgm {
namespace {

int step_neon(const std::int16_t* lp, const std::int16_t* c, std::int16_t* l, const std::int16_t* acc_in,
              std::int16_t* acc_out, int nd, int p1, int p2, int min_prev) {
  const int base = min_prev + p2;
  const int16x8_t vp1 = vdupq_n_s16(static_cast<std::int16_t>(p1));
  const int16x8_t vbase = vdupq_n_s16(static_cast<std::int16_t>(base));
  const int16x8_t vprev = vdupq_n_s16(static_cast<std::int16_t>(min_prev));
  int16x8_t vmn = vdupq_n_s16(kSentinel);
  int d = 0;
  for (; d + 8 <= nd; d += 8) {
    const int16x8_t a = vld1q_s16(lp + d);
    const int16x8_t b = vqaddq_s16(vld1q_s16(lp + d - 1), vp1);
    const int16x8_t e = vqaddq_s16(vld1q_s16(lp + d + 1), vp1);
    const int16x8_t m = vminq_s16(vminq_s16(a, b), vminq_s16(e, vbase));
    const int16x8_t v = vsubq_s16(vaddq_s16(vld1q_s16(c + d), m), vprev);
    vst1q_s16(l + d, v);
    vst1q_s16(acc_out + d, vaddq_s16(vld1q_s16(acc_in + d), v));
    vmn = vminq_s16(vmn, v);
  }
  int mn = vminvq_s16(vmn);
  for (; d < nd; ++d) {
    const int b = std::min(lp[d - 1] + p1, 32767), e = std::min(lp[d + 1] + p1, 32767);
    const int v = c[d] + std::min(std::min(static_cast<int>(lp[d]), b), std::min(e, base)) - min_prev;
    l[d] = static_cast<std::int16_t>(v);
    acc_out[d] = static_cast<std::int16_t>(acc_in[d] + v);
    mn = std::min(mn, v);
  }
  return mn;
}

// Hamming costs: GCC turns __builtin_popcount into NEON's cnt + addv on aarch64.
void cost_row_neon(const std::uint32_t* l, const std::uint32_t* r, int x0, int x1, int nd, std::int16_t* cost) {
  for (int x = x0; x < x1; ++x) {
    std::int16_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const int dmax = std::min(nd - 1, x);
    const std::uint32_t lx = l[x];
    for (int d = 0; d <= dmax; ++d) c[d] = static_cast<std::int16_t>(__builtin_popcount(lx ^ r[x - d]));
    for (int d = dmax + 1; d < nd; ++d) c[d] = kBorderCost;
  }
}

Pick pick_neon(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  static const std::int16_t kLanes[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  int16x8_t dv = vld1q_s16(kLanes);
  const int16x8_t step8 = vdupq_n_s16(8);
  int16x8_t vmin = vdupq_n_s16(kSentinel);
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

}  // namespace

const Kernels* neon_kernels() {
  static const Kernels k{step_neon, cost_row_neon, pick_neon};
  return &k;
}

}  // namespace stereonav::stereo::sgm

#endif
