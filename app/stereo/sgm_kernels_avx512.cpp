// AVX-512 (BW + VL) versions of the matcher's inner loops (sgm_kernels.h), x86-64 only: 64 path
// bytes or 32 sums per instruction, every tail done with lane masks. Compiled through target
// attributes and only called when the CPU has them (sgm_simd_available). Same integers as the scalar
// reference.
#include "sgm_kernels.h"

#if defined(__x86_64__) && defined(__GNUC__)
// GCC 12's AVX-512 intrinsics (extracts, masked loads) start from deliberately undefined vectors,
// which -Wuninitialized reports inside the system header.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>

#include <algorithm>

#define SGM_AVX512 __attribute__((target("avx512f,avx512bw,avx512vl,popcnt,bmi,bmi2")))

namespace stereonav::stereo::sgm {
namespace {

SGM_AVX512 inline __mmask64 mask64(int n) { return n >= 64 ? ~0ull : (1ull << n) - 1; }
SGM_AVX512 inline __mmask32 mask32(int n) { return n >= 32 ? ~0u : (1u << n) - 1; }

// Bytes paired into 16-bit lanes, then SSE4.1's phminposuw for the minimum of eight.
SGM_AVX512 inline int hmin_epu8_512(__m512i v) {
  const __m256i h = _mm256_min_epu8(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
  __m128i q = _mm_min_epu8(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
  q = _mm_min_epu8(q, _mm_srli_epi16(q, 8));
  return _mm_cvtsi128_si32(_mm_minpos_epu16(_mm_and_si128(q, _mm_set1_epi16(0x00FF)))) & 0xFF;
}

SGM_AVX512 inline int hmin_epi16_512(__m512i v) {
  __m256i h = _mm256_min_epi16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
  __m128i q = _mm_min_epi16(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
  q = _mm_min_epi16(q, _mm_shuffle_epi32(q, _MM_SHUFFLE(1, 0, 3, 2)));
  q = _mm_min_epi16(q, _mm_shuffle_epi32(q, _MM_SHUFFLE(2, 3, 0, 1)));
  q = _mm_min_epi16(q, _mm_srli_epi32(q, 16));
  return static_cast<std::int16_t>(_mm_cvtsi128_si32(q) & 0xFFFF);
}

template <bool kMasked>
SGM_AVX512 inline __m512i load8(__mmask64 m, const std::uint8_t* p) {
  if constexpr (kMasked) return _mm512_maskz_loadu_epi8(m, p);
  return _mm512_loadu_si512(p);
}
template <bool kMasked>
SGM_AVX512 inline __m512i load16(__mmask32 m, const std::int16_t* p) {
  if constexpr (kMasked) return _mm512_maskz_loadu_epi16(m, p);
  return _mm512_loadu_si512(p);
}
template <bool kMasked>
SGM_AVX512 inline __m512i widen8(__mmask32 m, const std::uint8_t* p) {
  if constexpr (kMasked) return _mm512_cvtepu8_epi16(_mm256_maskz_loadu_epi8(m, p));
  return _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}
template <bool kMasked>
SGM_AVX512 inline void store16(__mmask32 m, std::int16_t* p, __m512i x) {
  if constexpr (kMasked) {
    _mm512_mask_storeu_epi16(p, m, x);
  } else {
    _mm512_storeu_si512(p, x);
  }
}

// One vector of 64 disparities from d (n of them valid; kMasked: n < 64, masked loads and stores).
template <bool kEdges, int kSums, bool kMasked>
SGM_AVX512 inline __m512i step64(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l,
                                 const std::int16_t* acc_in, std::int16_t* acc_out, const std::uint8_t* a,
                                 const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, int d, int n,
                                 int nd, __m512i vp1,
                                 __m512i vbase, __m512i vprev) {
  const __mmask64 m = mask64(n);
  const __m512i ones = _mm512_set1_epi8(static_cast<char>(255));
  const __m512i va = load8<kMasked>(m, lp + d);
  __m512i lo = _mm512_adds_epu8(load8<kMasked>(m, lp + d - 1), vp1);
  __m512i hi = _mm512_adds_epu8(load8<kMasked>(m, lp + d + 1), vp1);
  if constexpr (kEdges) {
    if (d == 0) lo = _mm512_mask_mov_epi8(lo, 1, ones);
    if (d + n == nd) hi = _mm512_mask_mov_epi8(hi, 1ull << (n - 1), ones);
  }
  const __m512i mn = _mm512_min_epu8(_mm512_min_epu8(va, lo), _mm512_min_epu8(hi, vbase));
  const __m512i v = _mm512_add_epi8(_mm512_subs_epu8(mn, vprev), load8<kMasked>(m, c + d));
  if constexpr (kMasked) {
    _mm512_mask_storeu_epi8(l + d, m, v);
  } else {
    _mm512_storeu_si512(l + d, v);
  }
  if constexpr (kSums != 0) {
    const __mmask32 m0 = static_cast<__mmask32>(m), m1 = static_cast<__mmask32>(m >> 32);
    const __m512i v0 = _mm512_cvtepu8_epi16(_mm512_castsi512_si256(v));
    const __m512i v1 = _mm512_cvtepu8_epi16(_mm512_extracti64x4_epi64(v, 1));
    __m512i s0, s1;
    if constexpr (kSums == 1) {
      s0 = _mm512_add_epi16(load16<kMasked>(m0, acc_in + d), v0);
      s1 = _mm512_add_epi16(load16<kMasked>(m1, acc_in + d + 32), v1);
    } else {
      s0 = _mm512_add_epi16(_mm512_add_epi16(widen8<kMasked>(m0, a + d), widen8<kMasked>(m0, b + d)), _mm512_add_epi16(widen8<kMasked>(m0, e + d), v0));
      s1 = _mm512_add_epi16(_mm512_add_epi16(widen8<kMasked>(m1, a + d + 32), widen8<kMasked>(m1, b + d + 32)),
                            _mm512_add_epi16(widen8<kMasked>(m1, e + d + 32), v1));
      if constexpr (kSums == 4) {
        s0 = _mm512_add_epi16(s0, widen8<kMasked>(m0, f + d));
        s1 = _mm512_add_epi16(s1, widen8<kMasked>(m1, f + d + 32));
      }
    }
    store16<kMasked>(m0, acc_out + d, s0);
    if (n > 32) store16<kMasked>(m1, acc_out + d + 32, s1);
  }
  return v;
}

// kEdges: the terms of d - 1 < 0 and d + 1 >= nd forced to 255 (step8, finish) instead of read from
// sentinels (step). kSums: 0 none, 1 acc_out = acc_in + L (step), 3 out = a + b + e + L, 4 out = a + b + e + f + L
// (finish).
template <bool kEdges, int kSums>
SGM_AVX512 inline int step512(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l,
                              const std::int16_t* acc_in, std::int16_t* acc_out, const std::uint8_t* a,
                              const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, int nd, int p1, int p2,
                              int min_prev) {
  const int base = std::min(min_prev + p2, 255);
  const __m512i vp1 = _mm512_set1_epi8(static_cast<char>(p1));
  const __m512i vbase = _mm512_set1_epi8(static_cast<char>(base));
  const __m512i vprev = _mm512_set1_epi8(static_cast<char>(min_prev));
  __m512i vmn = _mm512_set1_epi8(static_cast<char>(255));
  // Full vectors with plain loads and stores (a masked store does not forward to the next step's
  // loads), the tail with lane masks.
  int d = 0;
  for (; d + 64 <= nd; d += 64) vmn = _mm512_min_epu8(vmn, step64<kEdges, kSums, false>(lp, c, l, acc_in, acc_out, a, b, e, f, d, 64, nd, vp1, vbase, vprev));
  if (d < nd) vmn = _mm512_mask_min_epu8(vmn, mask64(nd - d), vmn, step64<kEdges, kSums, true>(lp, c, l, acc_in, acc_out, a, b, e, f, d, nd - d, nd, vp1, vbase, vprev));
  return hmin_epu8_512(vmn);
}

SGM_AVX512 int step_avx512(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::int16_t* acc_in,
                           std::int16_t* acc_out, int nd, int p1, int p2, int min_prev) {
  return step512<false, 1>(lp, c, l, acc_in, acc_out, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}
SGM_AVX512 int step8_avx512(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int nd, int p1, int p2,
                            int min_prev) {
  return step512<true, 0>(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nd, p1, p2, min_prev);
}
SGM_AVX512 int finish_avx512(const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, const std::uint8_t* a,
                             const std::uint8_t* b, const std::uint8_t* e, const std::uint8_t* f, std::int16_t* out,
                             int nd, int p1, int p2, int min_prev) {
  return f != nullptr ? step512<true, 4>(lp, c, l, nullptr, out, a, b, e, f, nd, p1, p2, min_prev)
                      : step512<true, 3>(lp, c, l, nullptr, out, a, b, e, f, nd, p1, p2, min_prev);
}

// Hamming costs, 64 disparities at a time: per census byte plane, the reversed right bytes XOR the
// left byte, bits counted with a nibble table; lanes with d > x become kBorderCost (they read the
// planes' zero padding).
template <int kPlanes>
SGM_AVX512 void cost_row_planes512(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost) {
  const __m512i lut = _mm512_broadcast_i32x4(_mm_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4));
  const __m512i low = _mm512_set1_epi8(0x0F);
  const __m512i border = _mm512_set1_epi8(static_cast<char>(kBorderCost));
  for (int x = x0; x < x1; ++x) {
    std::uint8_t* c = cost + static_cast<std::ptrdiff_t>(x - x0) * nd;
    const std::uint32_t lx = row.l[x];
    const std::ptrdiff_t base = row.width - 1 - x;
    __m512i lb[kPlanes];
    for (int k = 0; k < kPlanes; ++k) lb[k] = _mm512_set1_epi8(static_cast<char>((lx >> (8 * k)) & 0xFF));
    for (int d = 0; d < nd; d += 64) {
      const __mmask64 m = mask64(nd - d);
      __m512i acc = _mm512_setzero_si512();
      for (int k = 0; k < kPlanes; ++k) {
        const __m512i v = _mm512_xor_si512(_mm512_maskz_loadu_epi8(m, row.rrev[k] + base + d), lb[k]);
        acc = _mm512_add_epi8(acc, _mm512_add_epi8(_mm512_shuffle_epi8(lut, _mm512_and_si512(v, low)),
                                                   _mm512_shuffle_epi8(lut, _mm512_and_si512(_mm512_srli_epi16(v, 4), low))));
      }
      const int t = x - d;  // lanes above t have no right pixel
      if (t < 63) acc = _mm512_mask_mov_epi8(acc, ~mask64(t < 0 ? 0 : t + 1), border);
      _mm512_mask_storeu_epi8(c + d, m, acc);
    }
  }
}

SGM_AVX512 void cost_row_avx512(const CensusRow& row, int x0, int x1, int nd, std::uint8_t* cost) {
  if (row.planes == 3) {
    cost_row_planes512<3>(row, x0, x1, nd, cost);
  } else {
    cost_row_planes512<4>(row, x0, x1, nd, cost);
  }
}

// pick_avx512 for a whole range of kN sums (most pixels: x >= nd - 1): the sums loaded once and
// kept in registers, the loops unrolled without lane masks.
template <int kN>
SGM_AVX512 inline Pick pick_full(const std::int16_t* s, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  constexpr int kV = kN / 32;
  const __m512i d0 = _mm512_set_epi16(31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13, 12, 11,
                                      10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
  __m512i v[kV];
  __m512i vmin = _mm512_set1_epi16(32767);
  for (int j = 0; j < kV; ++j) {
    v[j] = _mm512_loadu_si512(s + 32 * j);
    const __mmask32 better = _mm512_cmplt_epi16_mask(v[j], _mm512_loadu_si512(rc + 32 * j));  // ties keep the first offer
    _mm512_mask_storeu_epi16(rc + 32 * j, better, v[j]);
    _mm512_mask_storeu_epi16(rd + 32 * j, better, _mm512_add_epi16(d0, _mm512_set1_epi16(static_cast<short>(32 * j))));
    vmin = _mm512_min_epi16(vmin, v[j]);
  }
  Pick p{hmin_epi16_512(vmin), 0, 0};
  const __m512i vb = _mm512_set1_epi16(static_cast<short>(p.best));
  for (int j = 0; j < kV; ++j) {
    const __mmask32 k = _mm512_cmpeq_epi16_mask(v[j], vb);
    if (k != 0) {
      p.bd = 32 * j + static_cast<int>(__builtin_ctz(k));
      break;
    }
  }
  const __m512i vt = _mm512_set1_epi16(static_cast<short>(rival_max(p.best, uniqueness)));
  for (int j = 0; j < kV; ++j) p.rivals += __builtin_popcount(_mm512_cmple_epi16_mask(v[j], vt));
  return p;
}

SGM_AVX512 Pick pick_avx512(const std::int16_t* s, int n, int uniqueness, std::int16_t* rc, std::int16_t* rd) {
  if (n == 128) return pick_full<128>(s, uniqueness, rc, rd);
  if (n == 64) return pick_full<64>(s, uniqueness, rc, rd);
  const __m512i step32 = _mm512_set1_epi16(32);
  __m512i dv = _mm512_set_epi16(31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15, 14, 13, 12, 11, 10, 9,
                                8, 7, 6, 5, 4, 3, 2, 1, 0);
  const __m512i top = _mm512_set1_epi16(32767);
  __m512i vmin = top;
  for (int d = 0; d < n; d += 32) {
    const __mmask32 m = mask32(n - d);
    const __m512i v = _mm512_mask_loadu_epi16(top, m, s + d);
    const __m512i c = _mm512_maskz_loadu_epi16(m, rc + d);
    const __mmask32 better = _mm512_mask_cmplt_epi16_mask(m, v, c);  // ties keep the first offer
    _mm512_mask_storeu_epi16(rc + d, better, v);
    _mm512_mask_storeu_epi16(rd + d, better, dv);
    vmin = _mm512_min_epi16(vmin, v);
    dv = _mm512_add_epi16(dv, step32);
  }
  Pick p{n > 0 ? hmin_epi16_512(vmin) : 32767, 0, 0};
  const __m512i vb = _mm512_set1_epi16(static_cast<short>(p.best));
  for (int d = 0; d < n; d += 32) {
    const __mmask32 k = _mm512_mask_cmpeq_epi16_mask(mask32(n - d), _mm512_maskz_loadu_epi16(mask32(n - d), s + d), vb);
    if (k != 0) {
      p.bd = d + static_cast<int>(__builtin_ctz(k));
      break;
    }
  }
  const int thr = rival_max(p.best, uniqueness);
  const __m512i vt = _mm512_set1_epi16(static_cast<short>(thr));
  for (int d = 0; d < n; d += 32) {
    p.rivals += __builtin_popcount(_mm512_mask_cmple_epi16_mask(mask32(n - d), _mm512_maskz_loadu_epi16(mask32(n - d), s + d), vt));
  }
  return p;
}

SGM_AVX512 void step8_columns_avx512(const std::uint8_t* lp_row, std::size_t lp_stride, const std::uint8_t* c_row,
                                     std::uint8_t* l_row, const std::int16_t* prev_min, std::int16_t* cur_min,
                                     const std::uint8_t* row, const std::uint8_t* prow, const std::int16_t* p2_lut, int n,
                                     int nd, int p1) {
  auto step = [](const std::uint8_t* lp, const std::uint8_t* c, std::uint8_t* l, int d, int q1, int q2, int m) SGM_AVX512 {
    return step512<true, 0>(lp, c, l, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, d, q1, q2, m);
  };
  step8_columns(step, lp_row, lp_stride, c_row, l_row, prev_min, cur_min, row, prow, p2_lut, n, nd, p1);
}

}  // namespace

const Kernels* avx512_kernels() {
  static const Kernels k{step_avx512, cost_row_avx512, pick_avx512, step8_avx512, finish_avx512, step8_columns_avx512};
  return &k;
}

}  // namespace stereonav::stereo::sgm

#endif
