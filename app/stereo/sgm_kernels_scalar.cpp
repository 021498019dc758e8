// The scalar reference of the matcher's inner loops (sgm_kernels.h), and the census transform.
#include <algorithm>

#include "sgm_kernels.h"

namespace stereonav::stereo::sgm {
namespace {

int step_scalar(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
                std::int16_t* acc_out, int nd, int p1, int p2, int min_prev) {
  const int base = sgm_pixel::path_base(min_prev, p2);
  int mn = 255;
  for (int d = 0; d < nd; ++d) {
    const int v = sgm_pixel::path_step(c[d], lp[d - 1], lp[d], lp[d + 1], p1, base, min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    acc_out[d] = static_cast<std::int16_t>(acc_in[d] + v);
    mn = std::min(mn, v);
  }
  return mn;
}

// step8 and finish: one loop, the sums only when out is given.
int step8_scalar_impl(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                      const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out, int nd,
                      int p1, int p2, int min_prev) {
  const int base = sgm_pixel::path_base(min_prev, p2);
  int mn = 255;
  for (int d = 0; d < nd; ++d) {
    // No neighbour beyond the range: 255, as a sentinel would be.
    const int v = sgm_pixel::path_step(c[d], d > 0 ? lp[d - 1] : 255, lp[d], d + 1 < nd ? lp[d + 1] : 255, p1, base,
                                       min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    if (out != nullptr) out[d] = static_cast<std::int16_t>(a[d] + b[d] + e[d] + (f != nullptr ? f[d] : 0) + v);
    mn = std::min(mn, v);
  }
  return mn;
}

int step8_scalar(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd, int p1, int p2, int min_prev) {
  return step8_scalar_impl(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}

int finish_scalar(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                  const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out, int nd,
                  int p1, int p2, int min_prev) {
  return step8_scalar_impl(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev);
}

void step8_columns_scalar(const std::uint8_t* lp_row, std::size_t lp_stride, const std::uint8_t* c_row,
                          std::uint8_t* l_row, const std::int16_t* prev_min, std::int16_t* cur_min, const std::uint8_t* row,
                          const std::uint8_t* prow, const std::int16_t* p2_lut, int n, int nd, int p1) {
  step8_columns(step8_scalar, lp_row, lp_stride, c_row, l_row, prev_min, cur_min, row, prow, p2_lut, n, nd, p1);
}

void cost_row_scalar(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost) {
  const std::uint32_t *l = row.l, *r = row.r;
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    for (int d = 0; d < nd; ++d) c[d] = static_cast<std::uint8_t>(sgm_pixel::matching_cost(l[x], r, x, d));
  }
}

Pick pick_scalar(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  for (int d = 0; d < n; ++d) {
    // Offers arrive by decreasing d (pick_pixel walks x down), so the tie rule never fires here.
    if (sgm_pixel::right_offer_wins(s[d], d, rc[d], rd[d])) {
      rc[d] = s[d];
      rd[d] = static_cast<std::int16_t>(d);
    }
  }
  const sgm_pixel::SumScan scan = sgm_pixel::scan_sums(s, n, uniqueness);
  return Pick{scan.best, scan.bd, scan.rivals};
}

}  // namespace

const Kernels& scalar_kernels() {
  static const Kernels k{step_scalar, cost_row_scalar, pick_scalar, step8_scalar, finish_scalar, step8_columns_scalar};
  return k;
}

// The census loops are plain integer code: on x86-64 the compiler also builds AVX2 and AVX-512
// clones of them, picked at load time (the same bits; the baseline build is SSE2 only).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define SGM_CENSUS_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define SGM_CENSUS_CLONES
#endif

SGM_CENSUS_CLONES void census_row(const std::uint8_t* const rows[7], int width, SgmCensus window, std::uint32_t* out) {
  for (int x = 0; x < width; ++x) out[x] = 0;
  // Bit rules: sgm_pixel::census_pair (I(p + a) < I(p + b)); the row loops run over x.
  const sgm_pixel::CensusWindow w =
      window == SgmCensus::k5x5 ? sgm_pixel::CensusWindow::k5x5 : sgm_pixel::CensusWindow::kCs9x7;
  for (int bit = 0; bit < sgm_pixel::census_bits(w); ++bit) {
    const sgm_pixel::CensusPair q = sgm_pixel::census_pair(w, bit);
    const std::uint8_t* a = rows[3 + q.ay] + q.ax;
    const std::uint8_t* b = rows[3 + q.by] + q.bx;
    for (int x = 0; x < width; ++x) out[x] |= static_cast<std::uint32_t>(a[x] < b[x]) << bit;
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
