// Nearest point of the TEB planner's local path window to a band pose, searched forward from a
// hint so that consecutive poses associate monotonically along the path.
#pragma once

#include <cmath>
#include <cstddef>

#include "stereonav/algo/plan/teb_types.h"

namespace stereonav::plan {

// Nearest point of the path window to (x, y), searching segments forward from *seg while their
// start lies within s_limit. Returns the distance; writes the residual's gradient direction.
struct PathHit {
  double d = 0.0;       // metres
  double nx = 0.0, ny = 0.0;  // unit direction of increasing distance (0 when on the path)
  double r = 0.0;       // residual: signed lateral offset on a segment, distance at a vertex
  std::size_t seg = 0;
  double s = 0.0;       // arc length of the nearest point
  double tx = 1.0, ty = 0.0;  // unit direction of the path there
};

inline PathHit nearest_on_path(const TebPathPoint* p, std::size_t m, double x, double y, std::size_t seg0,
                        double s_limit) {
  PathHit best;
  if (m == 1) {
    const double ex = x - p[0].x_m, ey = y - p[0].y_m, d = std::hypot(ex, ey);
    best.d = best.r = d;
    if (d > 1e-12) best.nx = ex / d, best.ny = ey / d;
    return best;
  }
  best.d = 1e300;
  for (std::size_t j = seg0; j + 1 < m; ++j) {
    if (j > seg0 && p[j].s_m > s_limit) break;
    const double ax = p[j].x_m, ay = p[j].y_m;
    const double sx = p[j + 1].x_m - ax, sy = p[j + 1].y_m - ay;
    const double len2 = sx * sx + sy * sy;
    double t = len2 > 1e-18 ? ((x - ax) * sx + (y - ay) * sy) / len2 : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    const double px = ax + t * sx, py = ay + t * sy;
    const double ex = x - px, ey = y - py, d = std::hypot(ex, ey);
    if (d < best.d) {
      best.d = d;
      best.seg = j;
      if (len2 > 1e-18) {
        best.tx = sx / std::sqrt(len2);
        best.ty = sy / std::sqrt(len2);
      }
      best.s = p[j].s_m + t * std::sqrt(len2);
      if (t > 0.0 && t < 1.0) {
        // Inside a segment: signed offset along the normal, so the quadratic model is exact.
        const double len = std::sqrt(len2);
        best.nx = -sy / len;
        best.ny = sx / len;
        best.r = best.nx * ex + best.ny * ey;
      } else {
        best.r = d;
        best.nx = d > 1e-12 ? ex / d : 0.0;
        best.ny = d > 1e-12 ? ey / d : 0.0;
      }
    }
  }
  return best;
}

}  // namespace stereonav::plan
