// Exact Euclidean distance transform of a blocked-cell mask (Felzenszwalb & Huttenlocher, "Distance
// Transforms of Sampled Functions", 2012), in buffers sized at init.
// Two metrics: to the nearest blocked cell's CENTRE (the textbook EDT), or to the nearest point of a
// blocked cell's SQUARE (what a robot disc actually touches: cells are obstacles of full cell size).
// The square metric is separable too: per axis the cost is ((|d| - 1/2)+)^2, which the lower-envelope
// pass handles as parabolas with vertices on half-cell positions (see docs/planning.md).
#pragma once

#include <cstdint>

#include "stereonav/algo/fixed/fixed_vector.h"
#include "stereonav/algo/map/grid.h"

namespace stereonav::plan {

enum class DistanceTo : std::uint8_t {
  kCellCentres,  // distance between cell centres, in cells
  kCellSquares,  // distance from a cell centre to the nearest point of a blocked square, in cells
};

class DistanceTransform {
 public:
  DistanceTransform() = default;
  // Scratch for grids up to max_width x max_height cells. Init-time only.
  DistanceTransform(int max_width, int max_height) { reserve_at_init(max_width, max_height); }
  void reserve_at_init(int max_width, int max_height);

  // blocked[j * width + i] != 0 marks blocked cells of g. out (capacity >= g's cells) receives, per
  // cell, the SQUARED distance in cells^2 (0 in blocked cells; kInfinity when nothing is blocked).
  // border_blocked: everything outside the grid counts as blocked (unknown beyond the map edge).
  // cap_cells > 0: distances beyond it are not needed and come out as exactly cap_cells^2 (far
  // faster: open space adds no parabolas). kInvalidArgument when g exceeds the init size or out is
  // too small. Allocates nothing.
  Status squared(const std::uint8_t* blocked, const map::GridGeometry& g, DistanceTo metric,
                 bool border_blocked, map::Grid<float>* out, float cap_cells = 0.0f);

  // A window of g's cells, columns [i0, i1), rows [j0, j1).
  struct Window {
    int i0 = 0, j0 = 0, i1 = 0, j1 = 0;
    int width() const { return i1 - i0; }
    int height() const { return j1 - j0; }
  };
  // The same over the window only, into out (window width x height values, row-major, capacity
  // `out_capacity`): the map's own edges follow border_blocked, the window's edges inside the map
  // are open. So a cell farther than cap_cells + 1 from the window's inner edges gets exactly the
  // value squared() gives it: what a local map change needs recomputed (Costmap::build).
  Status squared_window(const std::uint8_t* blocked, const map::GridGeometry& g, Window win, DistanceTo metric,
                        bool border_blocked, float* out, std::size_t out_capacity, float cap_cells = 0.0f);

  static constexpr float kInfinity = 1e20f;  // cells^2: "no blocked cell anywhere"

 private:
  // outside_lo/hi: the value of the virtual cells at -1 and n (0: blocked, kInfinity: open).
  void lower_envelope_row(float* row, int n, DistanceTo metric, float outside_lo, float outside_hi, float cap2);

  int max_width_ = 0, max_height_ = 0;
  FixedVector<float> column_;   // per column: distance (cells) to the nearest blocked cell seen so far
  FixedVector<float> f_;        // one row's sampled function
  FixedVector<float> vertex_;   // parabola vertex positions
  FixedVector<float> value_;    // parabola heights
  FixedVector<float> bound_;    // envelope boundaries
};

}  // namespace stereonav::plan
