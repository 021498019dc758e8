// The scalar reference of the matcher's inner loops (sgm_kernels.h), and the census transform.
#include <algorithm>

#include "sgm_kernels.h"

namespace stereonav::stereo::sgm {
namespace {

int step_scalar(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
                std::int16_t* acc_out, int nd, int p1, int p2, int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  int mn = 255;
  for (int d = 0; d < nd; ++d) {
    const int a = lp[d];
    const int b = std::min(lp[d - 1] + p1, 255);
    const int e = std::min(lp[d + 1] + p1, 255);
    const int v = c[d] + (std::min(std::min(a, b), std::min(e, base)) - min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    acc_out[d] = static_cast<std::int16_t>(acc_in[d] + v);
    mn = std::min(mn, v);
  }
  return mn;
}

// step8 and finish: one loop, the sums only when out is given.
int step8_scalar_impl(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                      const std::uint8_t* b, const std::uint8_t* e, std::int16_t* out, int nd, int p1, int p2,
                      int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  int mn = 255;
  for (int d = 0; d < nd; ++d) {
    const int lo = d > 0 ? std::min(lp[d - 1] + p1, 255) : 255;
    const int hi = d + 1 < nd ? std::min(lp[d + 1] + p1, 255) : 255;
    const int v = c[d] + (std::min(std::min(static_cast<int>(lp[d]), lo), std::min(hi, base)) - min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    if (out != nullptr) out[d] = static_cast<std::int16_t>(a[d] + b[d] + e[d] + v);
    mn = std::min(mn, v);
  }
  return mn;
}

int step8_scalar(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd, int p1, int p2, int min_prev) {
  return step8_scalar_impl(lp, c, l, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}

int finish_scalar(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                  const std::uint8_t* b, const std::uint8_t* e, std::int16_t* out, int nd, int p1, int p2,
                  int min_prev) {
  return step8_scalar_impl(lp, c, l, a, b, e, out, nd, p1, p2, min_prev);
}

void cost_row_scalar(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost) {
  const std::uint32_t *l = row.l, *r = row.r;
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const int dmax = std::min(nd - 1, x);
    for (int d = 0; d <= dmax; ++d) c[d] = static_cast<std::uint8_t>(__builtin_popcount(l[x] ^ r[x - d]));
    for (int d = dmax + 1; d < nd; ++d) c[d] = kBorderCost;
  }
}

Pick pick_scalar(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  Pick p{32767, 0, 0};
  for (int d = 0; d < n; ++d) {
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
  for (int d = 0; d < n; ++d) p.rivals += s[d] <= thr ? 1 : 0;
  return p;
}

}  // namespace

const Kernels& scalar_kernels() {
  static const Kernels k{step_scalar, cost_row_scalar, pick_scalar, step8_scalar, finish_scalar};
  return k;
}

void census_row(const std::uint8_t* const rows[7], int width, SgmCensus window, std::uint32_t* out) {
  for (int x = 0; x < width; ++x) out[x] = 0;
  int bit = 0;
  if (window == SgmCensus::k5x5) {
    // The 24 neighbours of the 5x5 window against the centre: bit set where I(p + o) < I(p).
    const std::uint8_t* centre = rows[3];
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        if (dy == 0 && dx == 0) continue;
        const std::uint8_t* a = rows[3 + dy] + dx;
        for (int x = 0; x < width; ++x) out[x] |= static_cast<std::uint32_t>(a[x] < centre[x]) << bit;
        ++bit;
      }
    }
    return;
  }
  // Centre-symmetric 9x7: o = (dy, dx) over the upper half of the window: dy = 0 with dx = 1..4,
  // then dy = 1..3 with dx = -4..4 (31 pairs); bit set where I(p - o) < I(p + o).
  for (int dy = 0; dy <= 3; ++dy) {
    for (int dx = dy == 0 ? 1 : -4; dx <= 4; ++dx, ++bit) {
      const std::uint8_t* a = rows[3 - dy] - dx;
      const std::uint8_t* b = rows[3 + dy] + dx;
      for (int x = 0; x < width; ++x) out[x] |= static_cast<std::uint32_t>(a[x] < b[x]) << bit;
    }
  }
}

#if !defined(__x86_64__) || !defined(__GNUC__)
const Kernels* sse2_kernels() { return nullptr; }
const Kernels* avx2_kernels() { return nullptr; }
const Kernels* avx512_kernels() { return nullptr; }
#endif
#if !defined(__aarch64__)
const Kernels* neon_kernels() { return nullptr; }
#endif

}  // namespace stereonav::stereo::sgm
