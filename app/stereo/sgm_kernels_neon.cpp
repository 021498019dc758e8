// NEON version of the matcher's inner loops (sgm_kernels.h), aarch64 only (NEON is part of the
// base architecture there). Same integers as the scalar reference.
#include "sgm_kernels.h"

#if defined(__aarch64__)
#include <arm_neon.h>

#include <algorithm>

namespace stereonav::stereo::sgm {
namespace {

int step_neon(const std::int16_t* lp, const std::int16_t* c, std::int16_t* l, std::int16_t* acc, int nd, int p1, int p2,
              int min_prev, bool add) {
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
    vst1q_s16(acc + d, add ? vaddq_s16(vld1q_s16(acc + d), v) : v);
    vmn = vminq_s16(vmn, v);
  }
  int mn = vminvq_s16(vmn);
  for (; d < nd; ++d) {
    const int b = std::min(lp[d - 1] + p1, 32767), e = std::min(lp[d + 1] + p1, 32767);
    const int v = c[d] + std::min(std::min(static_cast<int>(lp[d]), b), std::min(e, base)) - min_prev;
    l[d] = static_cast<std::int16_t>(v);
    acc[d] = static_cast<std::int16_t>(add ? acc[d] + v : v);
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

}  // namespace

const Kernels* neon_kernels() {
  static const Kernels k{step_neon, cost_row_neon};
  return &k;
}
const Kernels* sse2_kernels() { return nullptr; }
const Kernels* avx2_kernels() { return nullptr; }

}  // namespace stereonav::stereo::sgm

#endif
