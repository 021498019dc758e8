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
inline int step_tail(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
                     std::int16_t* acc_out, int d0, int nd, int p1, int base, int min_prev, int mn) {
  for (int d = d0; d < nd; ++d) {
    const int b = std::min(lp[d - 1] + p1, 255), e = std::min(lp[d + 1] + p1, 255);
    const int v = c[d] + (std::min(std::min(static_cast<int>(lp[d]), b), std::min(e, base)) - min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    acc_out[d] = static_cast<std::int16_t>(acc_in[d] + v);
    mn = std::min(mn, v);
  }
  return mn;
}

inline int hmin_epu8(__m128i v) {
  v = _mm_min_epu8(v, _mm_srli_si128(v, 8));
  v = _mm_min_epu8(v, _mm_srli_si128(v, 4));
  v = _mm_min_epu8(v, _mm_srli_si128(v, 2));
  v = _mm_min_epu8(v, _mm_srli_si128(v, 1));
  return _mm_cvtsi128_si32(v) & 0xFF;
}

inline int hmin_sse2(__m128i v) {
  v = _mm_min_epi16(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_min_epi16(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
  v = _mm_min_epi16(v, _mm_srli_epi32(v, 16));
  return static_cast<std::int16_t>(_mm_cvtsi128_si32(v) & 0xFFFF);
}

int step_sse2(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
              std::int16_t* acc_out, int nd, int p1, int p2, int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  const __m128i vp1 = _mm_set1_epi8(static_cast<char>(p1));
  const __m128i vbase = _mm_set1_epi8(static_cast<char>(base));
  const __m128i vprev = _mm_set1_epi8(static_cast<char>(min_prev));
  const __m128i zero = _mm_setzero_si128();
  __m128i vmn = _mm_set1_epi8(static_cast<char>(255));
  int d = 0;
  for (; d + 16 <= nd; d += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d));
    const __m128i b = _mm_adds_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d - 1)), vp1);
    const __m128i e = _mm_adds_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d + 1)), vp1);
    const __m128i m = _mm_min_epu8(_mm_min_epu8(a, b), _mm_min_epu8(e, vbase));
    const __m128i v = _mm_add_epi8(_mm_subs_epu8(m, vprev), _mm_loadu_si128(reinterpret_cast<const __m128i*>(c + d)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(l + d), v);
    const __m128i in0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc_in + d));
    const __m128i in1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(acc_in + d + 8));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc_out + d), _mm_add_epi16(in0, _mm_unpacklo_epi8(v, zero)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc_out + d + 8), _mm_add_epi16(in1, _mm_unpackhi_epi8(v, zero)));
    vmn = _mm_min_epu8(vmn, v);
  }
  return step_tail(lp, c, l, acc_in, acc_out, d, nd, p1, base, min_prev, hmin_epu8(vmn));
}

void cost_row_generic(const std::uint32_t* l, const std::uint32_t* r, int x0, int x1, int nd, std::uint8_t* cost) {
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const int dmax = std::min(nd - 1, x);
    for (int d = 0; d <= dmax; ++d) c[d] = static_cast<std::uint8_t>(__builtin_popcount(l[x] ^ r[x - d]));
    for (int d = dmax + 1; d < nd; ++d) c[d] = kBorderCost;
  }
}

__attribute__((target("avx2"))) int step_avx2(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l,
                                              const std::int16_t* acc_in, std::int16_t* acc_out, int nd, int p1,
                                              int p2, int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  const __m256i vp1 = _mm256_set1_epi8(static_cast<char>(p1));
  const __m256i vbase = _mm256_set1_epi8(static_cast<char>(base));
  const __m256i vprev = _mm256_set1_epi8(static_cast<char>(min_prev));
  __m256i vmn = _mm256_set1_epi8(static_cast<char>(255));
  int d = 0;
  for (; d + 32 <= nd; d += 32) {
    const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d));
    const __m256i b = _mm256_adds_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d - 1)), vp1);
    const __m256i e = _mm256_adds_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d + 1)), vp1);
    const __m256i m = _mm256_min_epu8(_mm256_min_epu8(a, b), _mm256_min_epu8(e, vbase));
    const __m256i v =
        _mm256_add_epi8(_mm256_subs_epu8(m, vprev), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + d)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(l + d), v);
    const __m256i in0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc_in + d));
    const __m256i in1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc_in + d + 16));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc_out + d),
                        _mm256_add_epi16(in0, _mm256_cvtepu8_epi16(_mm256_castsi256_si128(v))));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc_out + d + 16),
                        _mm256_add_epi16(in1, _mm256_cvtepu8_epi16(_mm256_extracti128_si256(v, 1))));
    vmn = _mm256_min_epu8(vmn, v);
  }
  const int mn = hmin_epu8(_mm_min_epu8(_mm256_castsi256_si128(vmn), _mm256_extracti128_si256(vmn, 1)));
  return step_tail(lp, c, l, acc_in, acc_out, d, nd, p1, base, min_prev, mn);
}

// Popcount of eight 32-bit lanes: a nibble table per byte (pshufb), then bytes summed per lane.
__attribute__((target("avx2"))) inline __m256i popcount32_avx2(__m256i v) {
  const __m256i lut = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3,
                                       2, 3, 3, 4);
  const __m256i low = _mm256_set1_epi8(0x0F);
  const __m256i bytes = _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(v, low)),
                                        _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(v, 4), low)));
  return _mm256_madd_epi16(_mm256_maddubs_epi16(bytes, _mm256_set1_epi8(1)), _mm256_set1_epi16(1));
}

// Hamming costs: 16 disparities at a time where every right pixel exists (x >= nd - 1), the right
// census read backwards (eight words, reversed in the register); POPCNT elsewhere.
__attribute__((target("avx2,popcnt"))) void cost_row_avx2(const std::uint32_t* l, const std::uint32_t* r, int x0,
                                                          int x1, int nd, std::uint8_t* cost) {
  const __m256i reverse = _mm256_setr_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const int dmax = std::min(nd - 1, x);
    const std::uint32_t lx = l[x];
    int d = 0;
    if (dmax == nd - 1) {
      const __m256i vl = _mm256_set1_epi32(static_cast<int>(lx));
      for (; d + 16 <= nd; d += 16) {
        // r[x - d - 7 .. x - d] reversed = r[x - d], r[x - d - 1], ...
        const __m256i a = _mm256_permutevar8x32_epi32(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + x - d - 7)), reverse);
        const __m256i b = _mm256_permutevar8x32_epi32(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r + x - d - 15)), reverse);
        const __m256i pa = popcount32_avx2(_mm256_xor_si256(vl, a));
        const __m256i pb = popcount32_avx2(_mm256_xor_si256(vl, b));
        // packs interleaves the 128-bit halves: a0-3 b0-3 a4-7 b4-7 -> a0-7 b0-7; then to bytes
        // (packus doubles each half: quads 0 and 2 hold the 16 values).
        const __m256i packed = _mm256_permute4x64_epi64(_mm256_packs_epi32(pa, pb), 0xD8);
        const __m256i bytes = _mm256_permute4x64_epi64(_mm256_packus_epi16(packed, packed), 0x08);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(c + d), _mm256_castsi256_si128(bytes));
      }
    }
    for (; d <= dmax; ++d) c[d] = static_cast<std::uint8_t>(__builtin_popcount(lx ^ r[x - d]));
    for (; d < nd; ++d) c[d] = kBorderCost;
  }
}

// The scalar pick (sgm_kernels_scalar.cpp's) continued from d0 with the state so far.
inline void pick_tail(const std::int16_t* s, int d0, int n, std::int16_t* rc, std::int16_t* rd, Pick& p) {
  for (int d = d0; d < n; ++d) {
    if (s[d] < p.best) {
      p.best = s[d];
      p.bd = d;
    }
    if (s[d] < rc[d]) {
      rc[d] = s[d];
      rd[d] = static_cast<std::int16_t>(d);
    }
  }
}

Pick pick_sse2(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  const __m128i step8 = _mm_set1_epi16(8);
  __m128i dv = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
  __m128i vmin = _mm_set1_epi16(32767);
  int d = 0;
  for (; d + 8 <= n; d += 8) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + d));
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rc + d));
    const __m128i r = _mm_loadu_si128(reinterpret_cast<const __m128i*>(rd + d));
    const __m128i better = _mm_cmplt_epi16(v, c);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(rc + d), _mm_min_epi16(v, c));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(rd + d), _mm_or_si128(_mm_and_si128(better, dv), _mm_andnot_si128(better, r)));
    vmin = _mm_min_epi16(vmin, v);
    dv = _mm_add_epi16(dv, step8);
  }
  Pick p{hmin_sse2(vmin), n, 0};
  // The first d at the minimum among the vector part, then the tail (which only takes a smaller one).
  const __m128i vb = _mm_set1_epi16(static_cast<short>(p.best));
  for (int e = 0; e < d; e += 8) {
    const int m = _mm_movemask_epi8(_mm_cmpeq_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s + e)), vb));
    if (m != 0) {
      p.bd = e + __builtin_ctz(static_cast<unsigned>(m)) / 2;
      break;
    }
  }
  if (d == 0) p = Pick{32767, 0, 0};
  pick_tail(s, d, n, rc, rd, p);
  const int thr = rival_max(p.best, uniqueness);
  const __m128i vt = _mm_set1_epi16(static_cast<short>(thr + 1));  // s <= thr  <=>  s < thr + 1
  int e = 0;
  for (; e + 8 <= n; e += 8) {
    const int m = _mm_movemask_epi8(_mm_cmplt_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(s + e)), vt));
    p.rivals += __builtin_popcount(static_cast<unsigned>(m)) / 2;
  }
  for (; e < n; ++e) p.rivals += s[e] <= thr ? 1 : 0;
  return p;
}

__attribute__((target("avx2,popcnt,bmi"))) Pick pick_avx2(const std::int16_t* s, int n, int uniqueness,
                                                          std::int16_t* rc, std::int16_t* rd) {
  const __m256i step16 = _mm256_set1_epi16(16);
  __m256i dv = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  __m256i vmin = _mm256_set1_epi16(32767);
  int d = 0;
  for (; d + 16 <= n; d += 16) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + d));
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rc + d));
    const __m256i r = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rd + d));
    const __m256i better = _mm256_cmpgt_epi16(c, v);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rc + d), _mm256_min_epi16(v, c));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(rd + d), _mm256_blendv_epi8(r, dv, better));
    vmin = _mm256_min_epi16(vmin, v);
    dv = _mm256_add_epi16(dv, step16);
  }
  __m128i m128 = _mm_min_epi16(_mm256_castsi256_si128(vmin), _mm256_extracti128_si256(vmin, 1));
  Pick p{hmin_sse2(m128), n, 0};
  const __m256i vb = _mm256_set1_epi16(static_cast<short>(p.best));
  for (int e = 0; e < d; e += 16) {
    const unsigned m = static_cast<unsigned>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + e)), vb)));
    if (m != 0) {
      p.bd = e + static_cast<int>(__builtin_ctz(m)) / 2;
      break;
    }
  }
  if (d == 0) p = Pick{32767, 0, 0};
  pick_tail(s, d, n, rc, rd, p);
  const int thr = rival_max(p.best, uniqueness);
  const __m256i vt = _mm256_set1_epi16(static_cast<short>(thr + 1));
  int e = 0;
  for (; e + 16 <= n; e += 16) {
    const unsigned m = static_cast<unsigned>(
        _mm256_movemask_epi8(_mm256_cmpgt_epi16(vt, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + e)))));
    p.rivals += __builtin_popcount(m) / 2;
  }
  for (; e < n; ++e) p.rivals += s[e] <= thr ? 1 : 0;
  return p;
}

}  // namespace

const Kernels* sse2_kernels() {
  static const Kernels k{step_sse2, cost_row_generic, pick_sse2};
  return &k;
}
const Kernels* avx2_kernels() {
  static const Kernels k{step_avx2, cost_row_avx2, pick_avx2};
  return &k;
}

}  // namespace stereonav::stereo::sgm

#endif
