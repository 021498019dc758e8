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

// The same with SSE4.1's phminposuw (AVX2 CPUs have it): bytes paired into 16-bit lanes, then one
// instruction for the minimum of eight; a shorter chain (the left-to-right path waits on it).
__attribute__((target("avx2"))) inline int hmin_epu8_minpos(__m128i v) {
  v = _mm_min_epu8(v, _mm_srli_epi16(v, 8));
  return _mm_cvtsi128_si32(_mm_minpos_epu16(_mm_and_si128(v, _mm_set1_epi16(0x00FF)))) & 0xFF;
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

void cost_row_generic(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost) {
  const std::uint32_t *l = row.l, *r = row.r;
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
  const int mn = hmin_epu8_minpos(_mm_min_epu8(_mm256_castsi256_si128(vmn), _mm256_extracti128_si256(vmn, 1)));
  return step_tail(lp, c, l, acc_in, acc_out, d, nd, p1, base, min_prev, mn);
}

// Hamming costs, 32 disparities at a time: per census byte plane, the reversed right bytes XOR the
// left byte, bits counted with a nibble table (pshufb), the planes' counts added as bytes (at most
// 32); lanes with d > x (no right pixel: the planes' zero padding was read) become kBorderCost.
template <int kPlanes>
__attribute__((target("avx2,popcnt"))) void cost_row_avx2_planes(const CensusRow& row, int x0, int x1, int nd,
                                                                 std::uint8_t* cost) {
  const __m256i lut = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3,
                                       2, 3, 3, 4);
  const __m256i lanes = _mm256_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21,
                                         22, 23, 24, 25, 26, 27, 28, 29, 30, 31);
  const __m256i low = _mm256_set1_epi8(0x0F);
  const __m256i border = _mm256_set1_epi8(static_cast<char>(kBorderCost));
  const std::uint32_t *l = row.l, *r = row.r;
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const std::uint32_t lx = l[x];
    const std::ptrdiff_t base = row.width - 1 - x;
    __m256i lb[kPlanes];
    for (int k = 0; k < kPlanes; ++k) lb[k] = _mm256_set1_epi8(static_cast<char>((lx >> (8 * k)) & 0xFF));
    int d = 0;
    for (; d + 32 <= nd; d += 32) {
      __m256i acc = _mm256_setzero_si256();
      for (int k = 0; k < kPlanes; ++k) {
        const __m256i v =
            _mm256_xor_si256(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row.rrev[k] + base + d)), lb[k]);
        acc = _mm256_add_epi8(acc, _mm256_add_epi8(_mm256_shuffle_epi8(lut, _mm256_and_si256(v, low)),
                                                   _mm256_shuffle_epi8(lut, _mm256_and_si256(_mm256_srli_epi16(v, 4), low))));
      }
      const int t = x - d;  // lanes above t have no right pixel
      if (t < 31) acc = _mm256_blendv_epi8(acc, border, _mm256_cmpgt_epi8(lanes, _mm256_set1_epi8(static_cast<char>(t < 0 ? -1 : t))));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(c + d), acc);
    }
    for (; d < nd; ++d) c[d] = d <= x ? static_cast<std::uint8_t>(__builtin_popcount(lx ^ r[x - d])) : kBorderCost;
  }
}

__attribute__((target("avx2,popcnt"))) void cost_row_avx2(const CensusRow& row, int x0, int x1, int nd,
                                                          std::uint8_t* cost) {
  if (row.planes == 3) {
    cost_row_avx2_planes<3>(row, x0, x1, nd, cost);
  } else {
    cost_row_avx2_planes<4>(row, x0, x1, nd, cost);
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

// step8 / finish: the edge terms (d - 1 < 0, d + 1 >= nd) forced to 255 in the first and last
// vectors instead of sentinels in memory; the scalar tail does the same.
inline int step8_tail(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                      const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out, int d0,
                      int nd, int p1, int base, int min_prev, int mn) {
  for (int d = d0; d < nd; ++d) {
    const int lo = d > 0 ? std::min(lp[d - 1] + p1, 255) : 255;
    const int hi = d + 1 < nd ? std::min(lp[d + 1] + p1, 255) : 255;
    const int v = c[d] + (std::min(std::min(static_cast<int>(lp[d]), lo), std::min(hi, base)) - min_prev);
    l[d] = static_cast<std::uint8_t>(v);
    if (out != nullptr) out[d] = static_cast<std::int16_t>(a[d] + b[d] + e[d] + (f != nullptr ? f[d] : 0) + v);
    mn = std::min(mn, v);
  }
  return mn;
}

// kSums: 0 none, 3 out = a + b + e + L, 4 out = a + b + e + f + L.
template <int kSums>
inline int step8_sse2_impl(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                           const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out,
                           int nd, int p1, int p2, int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  const __m128i vp1 = _mm_set1_epi8(static_cast<char>(p1));
  const __m128i vbase = _mm_set1_epi8(static_cast<char>(base));
  const __m128i vprev = _mm_set1_epi8(static_cast<char>(min_prev));
  const __m128i first = _mm_setr_epi8(-1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
  const __m128i last = _mm_setr_epi8(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -1);
  const __m128i zero = _mm_setzero_si128();
  __m128i vmn = _mm_set1_epi8(static_cast<char>(255));
  int d = 0;
  for (; d + 16 <= nd; d += 16) {
    const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d));
    __m128i lo = _mm_adds_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d - 1)), vp1);
    __m128i hi = _mm_adds_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lp + d + 1)), vp1);
    if (d == 0) lo = _mm_or_si128(lo, first);
    if (d + 16 == nd) hi = _mm_or_si128(hi, last);
    const __m128i m = _mm_min_epu8(_mm_min_epu8(va, lo), _mm_min_epu8(hi, vbase));
    const __m128i v = _mm_add_epi8(_mm_subs_epu8(m, vprev), _mm_loadu_si128(reinterpret_cast<const __m128i*>(c + d)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(l + d), v);
    if constexpr (kSums != 0) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + d));
      const __m128i y = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + d));
      const __m128i z = _mm_loadu_si128(reinterpret_cast<const __m128i*>(e + d));
      __m128i s0 = _mm_add_epi16(_mm_add_epi16(_mm_unpacklo_epi8(x, zero), _mm_unpacklo_epi8(y, zero)),
                                 _mm_add_epi16(_mm_unpacklo_epi8(z, zero), _mm_unpacklo_epi8(v, zero)));
      __m128i s1 = _mm_add_epi16(_mm_add_epi16(_mm_unpackhi_epi8(x, zero), _mm_unpackhi_epi8(y, zero)),
                                 _mm_add_epi16(_mm_unpackhi_epi8(z, zero), _mm_unpackhi_epi8(v, zero)));
      if constexpr (kSums == 4) {
        const __m128i u = _mm_loadu_si128(reinterpret_cast<const __m128i*>(f + d));
        s0 = _mm_add_epi16(s0, _mm_unpacklo_epi8(u, zero));
        s1 = _mm_add_epi16(s1, _mm_unpackhi_epi8(u, zero));
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + d), s0);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + d + 8), s1);
    }
    vmn = _mm_min_epu8(vmn, v);
  }
  return step8_tail(lp, c, l, a, b, e, f, kSums != 0 ? out : nullptr, d, nd, p1, base, min_prev, hmin_epu8(vmn));
}

int step8_sse2(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd, int p1, int p2, int min_prev) {
  return step8_sse2_impl<0>(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}
int finish_sse2(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out, int nd, int p1,
                int p2, int min_prev) {
  return f != nullptr ? step8_sse2_impl<4>(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev)
                      : step8_sse2_impl<3>(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev);
}

__attribute__((target("avx2"))) inline __m256i widen(const std::uint8_t* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

template <int kSums>  // as step8_sse2_impl
__attribute__((target("avx2"))) inline int step8_avx2_impl(const std::uint8_t* lp, const std::uint8_t* c,
                                                           std::uint8_t* l, const std::uint8_t* a,
                                                           const std::uint8_t* b, const std::uint8_t* e,
                                                           const std::uint8_t* f, std::int16_t* out, int nd, int p1,
                                                           int p2, int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  const __m256i vp1 = _mm256_set1_epi8(static_cast<char>(p1));
  const __m256i vbase = _mm256_set1_epi8(static_cast<char>(base));
  const __m256i vprev = _mm256_set1_epi8(static_cast<char>(min_prev));
  const __m256i first = _mm256_setr_epi8(-1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                         0, 0, 0, 0, 0, 0, 0);
  const __m256i last = _mm256_setr_epi8(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                        0, 0, 0, 0, 0, -1);
  __m256i vmn = _mm256_set1_epi8(static_cast<char>(255));
  int d = 0;
  for (; d + 32 <= nd; d += 32) {
    const __m256i va = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d));
    __m256i lo = _mm256_adds_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d - 1)), vp1);
    __m256i hi = _mm256_adds_epu8(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(lp + d + 1)), vp1);
    if (d == 0) lo = _mm256_or_si256(lo, first);
    if (d + 32 == nd) hi = _mm256_or_si256(hi, last);
    const __m256i m = _mm256_min_epu8(_mm256_min_epu8(va, lo), _mm256_min_epu8(hi, vbase));
    const __m256i v =
        _mm256_add_epi8(_mm256_subs_epu8(m, vprev), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(c + d)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(l + d), v);
    if constexpr (kSums != 0) {
      __m256i s0 = _mm256_add_epi16(_mm256_add_epi16(widen(a + d), widen(b + d)),
                                    _mm256_add_epi16(widen(e + d), _mm256_cvtepu8_epi16(_mm256_castsi256_si128(v))));
      __m256i s1 =
          _mm256_add_epi16(_mm256_add_epi16(widen(a + d + 16), widen(b + d + 16)),
                           _mm256_add_epi16(widen(e + d + 16), _mm256_cvtepu8_epi16(_mm256_extracti128_si256(v, 1))));
      if constexpr (kSums == 4) {
        s0 = _mm256_add_epi16(s0, widen(f + d));
        s1 = _mm256_add_epi16(s1, widen(f + d + 16));
      }
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + d), s0);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + d + 16), s1);
    }
    vmn = _mm256_min_epu8(vmn, v);
  }
  const int mn = hmin_epu8_minpos(_mm_min_epu8(_mm256_castsi256_si128(vmn), _mm256_extracti128_si256(vmn, 1)));
  return step8_tail(lp, c, l, a, b, e, f, kSums != 0 ? out : nullptr, d, nd, p1, base, min_prev, mn);
}

__attribute__((target("avx2"))) int step8_avx2(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd,
                                               int p1, int p2, int min_prev) {
  return step8_avx2_impl<0>(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}
__attribute__((target("avx2"))) int finish_avx2(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l,
                                                const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* e,
                                                const std::uint8_t* f, std::int16_t* out, int nd, int p1, int p2,
                                                int min_prev) {
  return f != nullptr ? step8_avx2_impl<4>(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev)
                      : step8_avx2_impl<3>(lp, c, l, a, b, e, f, out, nd, p1, p2, min_prev);
}

void step8_columns_sse2(const std::uint8_t* lp_row, std::size_t lp_stride, const std::uint8_t* c_row,
                        std::uint8_t* l_row, const std::int16_t* prev_min, std::int16_t* cur_min, const std::uint8_t* row,
                        const std::uint8_t* prow, const std::int16_t* p2_lut, int n, int nd, int p1) {
  step8_columns(step8_sse2, lp_row, lp_stride, c_row, l_row, prev_min, cur_min, row, prow, p2_lut, n, nd, p1);
}
__attribute__((target("avx2"))) void step8_columns_avx2(const std::uint8_t* lp_row, std::size_t lp_stride,
                                                        const std::uint8_t* c_row, std::uint8_t* l_row,
                                                        const std::int16_t* prev_min, std::int16_t* cur_min,
                                                        const std::uint8_t* row, const std::uint8_t* prow,
                                                        const std::int16_t* p2_lut, int n, int nd, int p1) {
  auto step = [](const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int d, int q1, int q2, int m)
      __attribute__((target("avx2"))) { return step8_avx2_impl<0>(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, d, q1, q2, m); };
  step8_columns(step, lp_row, lp_stride, c_row, l_row, prev_min, cur_min, row, prow, p2_lut, n, nd, p1);
}

}  // namespace

const Kernels* sse2_kernels() {
  static const Kernels k{step_sse2, cost_row_generic, pick_sse2, step8_sse2, finish_sse2, step8_columns_sse2};
  return &k;
}
const Kernels* avx2_kernels() {
  static const Kernels k{step_avx2, cost_row_avx2, pick_avx2, step8_avx2, finish_avx2, step8_columns_avx2};
  return &k;
}

}  // namespace stereonav::stereo::sgm

#endif
