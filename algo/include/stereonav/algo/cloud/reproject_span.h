// Eq. 1-2 over a span of one row, four pixels at a time in SIMD registers (Eigen's packets: SSE on
// x86, NEON on the Jetson): the same IEEE operations, in the same order, as reproject_pixel(), so
// the points are bit-identical to it (NaN where it writes NaN). GCC does not vectorise the scalar
// form (its selects become branches), and the division is the costliest step of a frame's
// reprojection. Host only (cuda/ runs reproject_pixel). Used by reproject_disparity() and the
// fused disparity -> voxel pass.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "stereonav/algo/cloud/reproject.h"

namespace stereonav::cloud {

// Disparities d[0 .. n) in pixels of row v, columns u0 .. u0 + n - 1 -> x, y, z (n each); returns
// how many are valid.
inline std::size_t reproject_span(const ReprojectConstants& k, float v, std::uint32_t u0, const float* d, std::size_t n,
                                  float* x, float* y, float* z) {
  using namespace Eigen::internal;
  using P = Packet4f;
  const P fb = pset1<P>(k.fb), inv_f = pset1<P>(k.inv_f), cx = pset1<P>(k.cx), cy = pset1<P>(k.cy);
  const P min_d = pset1<P>(k.min_d), min_z = pset1<P>(k.min_z), max_z = pset1<P>(k.max_z), max_z2 = pset1<P>(k.max_z2);
  const P nan = pset1<P>(std::numeric_limits<float>::quiet_NaN()), one = pset1<P>(1.f), vv = pset1<P>(v);
  const P lanes = plset<P>(0.f);  // 0, 1, 2, 3
  P count = pset1<P>(0.f);        // exact: fewer than 2^24 per span
  std::size_t j = 0;
  for (; j + 4 <= n; j += 4) {
    const P dd = ploadu<P>(d + j);
    const P zz = pdiv(fb, dd);
    // (d > min_d) & (zz >= min_z) & (zz <= max_z) & (zz * zz <= max_z2); NaN fails each.
    const P ok = pand(pand(pcmp_lt(min_d, dd), pcmp_le(min_z, zz)), pand(pcmp_le(zz, max_z), pcmp_le(pmul(zz, zz), max_z2)));
    const P s = pmul(zz, inv_f);
    const P u = padd(pset1<P>(static_cast<float>(u0 + j)), lanes);  // exact integers, as float(i)
    const P px = pmul(psub(u, cx), s), py = pmul(psub(vv, cy), s);
    pstoreu(z + j, por(pand(ok, zz), pandnot(nan, ok)));
    pstoreu(x + j, por(pand(ok, px), pandnot(nan, ok)));
    pstoreu(y + j, por(pand(ok, py), pandnot(nan, ok)));
    count = padd(count, pand(ok, one));
  }
  std::size_t valid = static_cast<std::size_t>(predux(count));
  for (; j < n; ++j) {
    valid += reproject_pixel(k, static_cast<float>(u0 + j), v, d[j], x + j, y + j, z + j) ? 1u : 0u;
  }
  return valid;
}

}  // namespace stereonav::cloud
