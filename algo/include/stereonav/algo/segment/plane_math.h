// The per-element math of RANSAC (eq. 7–8): a plane through three points and the point-to-plane
// inlier test. Shared by RansacPlane and the CUDA scoring kernels (cuda/), so it is plain floats,
// Eigen-free and library-call-free (sqrt aside). The operation order is Eigen's (cross product,
// norm as x² + (y² + z²), dot as a·b₀ + (…)), so RansacPlane's results did not change when it
// moved here.
#pragma once

#include <cmath>

#include "stereonav/algo/common/hd.h"

namespace stereonav::segment::plane_math {

// Signed distance of (x, y, z) to n·p + d = 0 (n = (a, b, c), unit).
STEREONAV_HD inline float signed_distance(float a, float b, float c, float d, float x, float y, float z) {
  return a * x + b * y + c * z + d;
}

// Eq. 8: an inlier lies within `threshold` of the plane. NaN is never an inlier.
STEREONAV_HD inline bool inlier(float a, float b, float c, float d, float threshold, float x, float y, float z) {
  return hd::abs(signed_distance(a, b, c, d, x, y, z)) <= threshold;
}

// The plane through p0, p1, p2: unit normal n = (p1 - p0) × (p2 - p0) / |…| and d = -n·p0.
// False for a degenerate sample (repeated or collinear points: |cross|, twice the triangle's area,
// below 1 mm²); n and d are untouched then. The normal is not yet oriented.
STEREONAV_HD inline bool from_points(const float p0[3], const float p1[3], const float p2[3], float n[3], float& d) {
  const float ux = p1[0] - p0[0], uy = p1[1] - p0[1], uz = p1[2] - p0[2];
  const float vx = p2[0] - p0[0], vy = p2[1] - p0[1], vz = p2[2] - p0[2];
  const float cx = uy * vz - uz * vy;
  const float cy = uz * vx - ux * vz;
  const float cz = ux * vy - uy * vx;
  const float sq = cx * cx + (cy * cy + cz * cz);
#if defined(__CUDA_ARCH__)
  const float len = sqrtf(sq);
#else
  const float len = std::sqrt(sq);
#endif
  if (!(len > 1e-6f)) return false;
  n[0] = cx / len;
  n[1] = cy / len;
  n[2] = cz / len;
  d = -(n[0] * p0[0] + (n[1] * p0[1] + n[2] * p0[2]));
  return true;
}

}  // namespace stereonav::segment::plane_math
