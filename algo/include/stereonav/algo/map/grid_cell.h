// The per-element math of the occupancy update (eq. 9): robot-frame point → continuous grid
// coordinates, its cell, a ray's end cell and the exact cell walk of a ray. Shared by OccupancyGrid
// and the CUDA rasterisation kernels (cuda/), so it is Eigen-free and library-call-free (sqrt aside).
#pragma once

#include <cmath>

#include "stereonav/algo/common/hd.h"

namespace stereonav::map::grid_cell {

// floor() for |v| < 2^31, without a library call in the per-point loop.
STEREONAV_HD inline int floor_int(float v) {
  const int i = static_cast<int>(v);
  return i - (v < static_cast<float>(i) ? 1 : 0);
}

// Robot frame (metres) → continuous grid coordinates (cells): gx = a x + b y + c, gy = d x + e y + f.
struct GridAffine {
  float a, b, c, d, e, f;
  STEREONAV_HD void to_grid(float x, float y, float& gx, float& gy) const {
    gx = a * x + b * y + c;
    gy = d * x + e * y + f;
  }
};

// Whether continuous grid coordinates fall inside a w × h grid (NaN does not).
STEREONAV_HD inline bool inside(float gx, float gy, float fw, float fh) {
  return gx >= 0.0f && gy >= 0.0f && gx < fw && gy < fh;
}

// The end cell of a ray from the sensor cell's centre (cx, cy) to (gx, gy), clipped to r_cells
// (r2 = r_cells²) from the centre. True when it was clipped.
STEREONAV_HD inline bool ray_end(float gx, float gy, float cx, float cy, float r2, float r_cells, int& ei, int& ej) {
  const float vx = gx - cx, vy = gy - cy;
  if (vx * vx + vy * vy <= r2) {
    ei = floor_int(gx);
    ej = floor_int(gy);
    return false;
  }
  const double dvx = vx, dvy = vy;  // double: a huge coordinate's square overflows float
#if defined(__CUDA_ARCH__)
  const double s = static_cast<double>(r_cells) / ::sqrt(dvx * dvx + dvy * dvy);
#else
  const double s = static_cast<double>(r_cells) / std::sqrt(dvx * dvx + dvy * dvy);
#endif
  ei = floor_int(static_cast<float>(static_cast<double>(cx) + dvx * s));
  ej = floor_int(static_cast<float>(static_cast<double>(cy) + dvy * s));
  return true;
}

// Exact traversal from cell (i0, j0) to (ei, ej) of a w × h grid: visit(i, j) for every cell inside
// the grid that the segment between the cell centres crosses, in order (a segment through a corner
// steps diagonally), the end cell excluded. The stretch inside a grid is contiguous (a convex set):
// once left, never re-entered. Integer arithmetic: the next x boundary comes first when
// (1 + 2 nx) dy < (1 + 2 ny) dx, with nx, ny the boundaries crossed so far. Returns the cells visited.
template <typename Visit>
STEREONAV_HD inline unsigned walk_ray_clipped(int i0, int j0, int ei, int ej, int w, int h, Visit&& visit) {
  const int dx = ei > i0 ? ei - i0 : i0 - ei, dy = ej > j0 ? ej - j0 : j0 - ej;
  int rem = dx + dy;
  if (rem == 0) return 0;
  const int si = ei > i0 ? 1 : -1, sj = ej > j0 ? 1 : -1;
  const int tx = 2 * dy, ty = 2 * dx;
  int bx = dy, by = dx;  // (1 + 2 nx) dy and (1 + 2 ny) dx
  int i = i0, j = j0;
  bool entered = false;
  unsigned visited = 0;
  for (;;) {
    if (i >= 0 && j >= 0 && i < w && j < h) {
      entered = true;
      visit(i, j);
      ++visited;
    } else if (entered) {
      break;
    }
    const int diff = bx - by;
    const int mx = diff <= 0 ? 1 : 0, my = diff >= 0 ? 1 : 0;
    i += mx * si;
    j += my * sj;
    bx += mx * tx;
    by += my * ty;
    rem -= mx + my;
    if (rem <= 0) break;
  }
  return visited;
}

}  // namespace stereonav::map::grid_cell
