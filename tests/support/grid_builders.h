// Test helpers for 2-D maps: grids from ASCII art, brute-force references.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "stereonav/algo/map/grid.h"

namespace stereonav::test {

// Rows top (largest y) first, like a picture: '#' occupied, '.' free, '?' unknown.
inline void grid_from_art(const std::vector<std::string>& rows, float resolution_m, map::StateGrid* g,
                          float origin_x_m = 0.0f, float origin_y_m = 0.0f) {
  map::GridGeometry geo;
  geo.width = static_cast<int>(rows.front().size());
  geo.height = static_cast<int>(rows.size());
  geo.resolution_m = resolution_m;
  geo.origin_x_m = origin_x_m;
  geo.origin_y_m = origin_y_m;
  g->reserve_at_init(geo);
  for (int j = 0; j < geo.height; ++j) {
    const std::string& r = rows[static_cast<std::size_t>(geo.height - 1 - j)];
    for (int i = 0; i < geo.width; ++i) {
      const char c = r[static_cast<std::size_t>(i)];
      g->at(i, j) = c == '#' ? map::CellState::kOccupied : (c == '?' ? map::CellState::kUnknown : map::CellState::kFree);
    }
  }
}

// An empty (free) map of w x h cells.
inline void free_grid(int w, int h, float resolution_m, map::StateGrid* g) {
  map::GridGeometry geo;
  geo.width = w;
  geo.height = h;
  geo.resolution_m = resolution_m;
  g->reserve_at_init(geo);
  g->fill(map::CellState::kFree);
}

// Fills the cells whose centres lie in [x0,x1] x [y0,y1] (metres) with state s.
inline void fill_rect(map::StateGrid* g, float x0, float y0, float x1, float y1, map::CellState s) {
  const map::GridGeometry& geo = g->geometry();
  for (int j = 0; j < geo.height; ++j) {
    for (int i = 0; i < geo.width; ++i) {
      float x, y;
      geo.cell_center(i, j, &x, &y);
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) g->at(i, j) = s;
    }
  }
}

// Exact distance from point (px,py) to the square of cell (i,j), metres.
inline double point_to_cell_m(const map::GridGeometry& geo, double px, double py, int i, int j) {
  const double r = geo.resolution_m;
  const double x0 = geo.origin_x_m + i * r, y0 = geo.origin_y_m + j * r;
  const double dx = px < x0 ? x0 - px : (px > x0 + r ? px - x0 - r : 0.0);
  const double dy = py < y0 ? y0 - py : (py > y0 + r ? py - y0 - r : 0.0);
  return std::sqrt(dx * dx + dy * dy);
}

// Brute force: min distance from a densely sampled segment to any cell for which blocked(i,j).
template <typename Blocked>
double brute_segment_clearance_m(const map::GridGeometry& geo, double x0, double y0, double x1, double y1,
                                 Blocked blocked, double step_m = 0.002) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = 1 + static_cast<int>(len / step_m);
  double best = 1e9;
  for (int j = 0; j < geo.height; ++j) {
    for (int i = 0; i < geo.width; ++i) {
      if (!blocked(i, j)) continue;
      for (int k = 0; k <= n; ++k) {
        const double t = static_cast<double>(k) / n;
        const double d = point_to_cell_m(geo, x0 + t * (x1 - x0), y0 + t * (y1 - y0), i, j);
        best = d < best ? d : best;
      }
    }
  }
  return best;
}

}  // namespace stereonav::test
