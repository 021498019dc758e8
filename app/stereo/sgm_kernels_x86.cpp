// SSE2 and AVX2 versions of the matcher's inner loops (sgm_kernels.h), x86-64 only. SSE2 is the
// x86-64 baseline; the AVX2 functions are compiled for AVX2 (+ POPCNT) through target attributes
// and only called when the CPU has it (sgm_simd_available). Same integers as the scalar reference:
// signed 16-bit lanes, saturating only in Lp + P1 (as the reference's min(.., 32767)).
#include "sgm_kernels.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include <algorithm>

namespace stereonav::stereo::sgm {
namespace {

// The scalar tail for d in [d0, nd), after the vector part.
inline int step_tail(const std::int16_t* lp, const std::int16_t* c, std::int16_t* l, std::int16_t* acc, int d0,
                     int nd, int p1, int base, int min_prev, bool add, int mn) {
  for (int d = d0; d < nd; ++d) {
    const int b = std::min(lp[d - 1] + p1, 32767), e = std::min(lp[d + 1] + p1, 32767);
    const int v = c[d] + std::min(std::min(static_cast<int>(lp[d]), b), std::min(e, base)) - min_prev;
    l[d] = static_cast<std::int16_t>(v);
    acc[d] = static_cast<std::int16_t>(add ? acc[d] + v : v);
    mn = std::min(mn, v);
  }
  return mn;
}

inline int hmin_sse2(__m128i v) {
  v = _mm_min_epi16(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_min_epi16(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
  v = _mm_min_epi16(v, _mm_srli_epi32(v, 16));
  return static_cast<std::int16_t>(_mm_cvtsi128_si32(v) & 0xFFFF);
}

int step_sse2(const std::int16_t* lp, const std::int16_t* c, std::int16_t* l, std::int16_t* acc, int nd, int p1, int p2,
              int min_prev, bool add) {
  const int base = min_prev + p2;
  const __m128i vp1 = _mm_set1_epi16(static_cast<short>(p1));
  const __m128i vbase = _mm_set1_epi16(static_cast<short>(base));
  const __m128i vprev = _mm_set1_epi16(static_cast<short>(min_prev));
  __m128i vmn = _mm_set1_epi16(kSentinel);
  int d = 0;
  for (; d + 8 <= nd; d += 8) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d));
    const __m128i b = _mm_adds_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d - 1)), vp1);
    const __m128i e = _mm_adds_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d + 1)), vp1);
    const __m128i m = _mm_min_epi16(_mm_min_epi16(a, b), _mm_min_epi16(e, vbase));
    const __m128i v = _mm_sub_epi16(_mm_add_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(c + d)), m), vprev);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(l + d), v);
    __m128i* ap = reinterpret_cast<__m128i*>(acc + d);
    _mm_storeu_si128(ap, add ? _mm_add_epi16(_mm_loadu_si128(ap), v) : v);
    vmn = _mm_min_epi16(vmn, v);
  }
  return step_tail(lp, c, l, acc, d, nd, p1, base, min_prev, add, hmin_sse2(vmn));
}

void cost_row_generic(const std::uint32_t* l, const std::uint32_t* r, int x0, int x1, int nd, std::int16_t* cost) {
  for (int x = x0; x < x1; ++x) {
    std::int16_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const int dmax = std::min(nd - 1, x);
    for (int d = 0; d <= dmax; ++d) c[d] = static_cast<std::int16_t>(__builtin_popcount(l[x] ^ r[x - d]));
    for (int d = dmax + 1; d < nd; ++d) c[d] = kBorderCost;
  }
}

__attribute__((target("avx2"))) int step_avx2(const std::int16_t* lp, const std::int16_t* c, std::int16_t* l,
                                              std::int16_t* acc, int nd, int p1, int p2, int min_prev, bool add) {
  const int base = min_prev + p2;
  const __m256i vp1 = _mm256_set1_epi16(static_cast<short>(p1));
  const __m256i vbase = _mm256_set1_epi16(static_cast<short>(base));
  const __m256i vprev = _mm256_set1_epi16(static_cast<short>(min_prev));
  __m256i vmn = _mm256_set1_epi16(kSentinel);
  int d = 0;
  for (; d + 16 <= nd; d += 16) {
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d));
    const __m256i b = _mm256_adds_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d - 1)), vp1);
    const __m256i e = _mm256_adds_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d + 1)), vp1);
    const __m256i m = _mm256_min_epi16(_mm256_min_epi16(a, b), _mm256_min_epi16(e, vbase));
    const __m256i v =
        _mm256_sub_epi16(_mm256_add_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + d)), m), vprev);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(l + d), v);
    __m256i* ap = reinterpret_cast<__m256i*>(acc + d);
    _mm256_storeu_si256(ap, add ? _mm256_add_epi16(_mm256_loadu_si256(ap), v) : v);
    vmn = _mm256_min_epi16(vmn, v);
  }
  __m128i m128 = _mm_min_epi16(_mm256_castsi256_si128(vmn), _mm256_extracti128_si256(vmn, 1));
  m128 = _mm_min_epi16(m128, _mm_shuffle_epi32(m128, _MM_SHUFFLE(1, 0, 3, 2)));
  m128 = _mm_min_epi16(m128, _mm_shuffle_epi32(m128, _MM_SHUFFLE(2, 3, 0, 1)));
  m128 = _mm_min_epi16(m128, _mm_srli_epi32(m128, 16));
  const int mn = static_cast<std::int16_t>(_mm_cvtsi128_si32(m128) & 0xFFFF);
  return step_tail(lp, c, l, acc, d, nd, p1, base, min_prev, add, mn);
}

// Hamming costs with the POPCNT instruction (every AVX2 CPU has it); 8 disparities at a time with
// AVX2 would need a nibble-table popcount, which is not faster for 32-bit words.
__attribute__((target("avx2,popcnt"))) void cost_row_avx2(const std::uint32_t* l, const std::uint32_t* r, int x0,
                                                          int x1, int nd, std::int16_t* cost) {
  for (int x = x0; x < x1; ++x) {
    std::int16_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const int dmax = std::min(nd - 1, x);
    const std::uint32_t lx = l[x];
    for (int d = 0; d <= dmax; ++d) c[d] = static_cast<std::int16_t>(__builtin_popcount(lx ^ r[x - d]));
    for (int d = dmax + 1; d < nd; ++d) c[d] = kBorderCost;
  }
}

}  // namespace

const Kernels* sse2_kernels() {
  static const Kernels k{step_sse2, cost_row_generic};
  return &k;
}
const Kernels* avx2_kernels() {
  static const Kernels k{step_avx2, cost_row_avx2};
  return &k;
}

}  // namespace stereonav::stereo::sgm

#endif
