// 2-D grids in the map frame: geometry (cell <-> metres) and a fixed-size cell array.
// Cell (i, j): column i grows along the grid's +x, row j along its +y; row 0 is the bottom (smallest
// y). ROS map_server PGM images store row 0 at the top: the io layer flips, nothing else does.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "stereonav/algo/fixed/fixed_vector.h"

namespace stereonav::map {

struct GridGeometry {
  int width = 0;              // cells along x
  int height = 0;             // cells along y
  float resolution_m = 0.1f;  // metres per cell side
  float origin_x_m = 0.0f;    // map-frame position of cell (0,0)'s lower-left corner (map_server origin)
  float origin_y_m = 0.0f;
  float origin_yaw_rad = 0.0f;  // rotation of the grid in the map frame (map_server origin[2])

  std::size_t cell_count() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  bool contains(int i, int j) const { return i >= 0 && j >= 0 && i < width && j < height; }
  std::size_t index(int i, int j) const {
    return static_cast<std::size_t>(j) * static_cast<std::size_t>(width) + static_cast<std::size_t>(i);
  }
  bool valid() const { return width > 0 && height > 0 && resolution_m > 0.0f && std::isfinite(resolution_m); }

  // Map frame (metres) -> continuous grid coordinates in cells (cell (i,j) spans [i,i+1) x [j,j+1)).
  void world_to_grid(float x, float y, float* gx, float* gy) const {
    float dx = x - origin_x_m, dy = y - origin_y_m;
    if (origin_yaw_rad != 0.0f) {
      const float c = std::cos(origin_yaw_rad), s = std::sin(origin_yaw_rad);
      const float rx = c * dx + s * dy, ry = -s * dx + c * dy;
      dx = rx;
      dy = ry;
    }
    *gx = dx / resolution_m;
    *gy = dy / resolution_m;
  }
  // Continuous grid coordinates (cells) -> map frame (metres).
  void grid_to_world(float gx, float gy, float* x, float* y) const {
    float dx = gx * resolution_m, dy = gy * resolution_m;
    if (origin_yaw_rad != 0.0f) {
      const float c = std::cos(origin_yaw_rad), s = std::sin(origin_yaw_rad);
      const float rx = c * dx - s * dy, ry = s * dx + c * dy;
      dx = rx;
      dy = ry;
    }
    *x = origin_x_m + dx;
    *y = origin_y_m + dy;
  }
  // The cell holding a map-frame point; false when it lies outside the grid.
  bool world_to_cell(float x, float y, int* i, int* j) const {
    float gx, gy;
    world_to_grid(x, y, &gx, &gy);
    if (!(gx >= 0.0f && gy >= 0.0f && gx < static_cast<float>(width) && gy < static_cast<float>(height))) {
      return false;
    }
    *i = static_cast<int>(gx);
    *j = static_cast<int>(gy);
    return true;
  }
  void cell_center(int i, int j, float* x, float* y) const {
    grid_to_world(static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f, x, y);
  }
};

// What a cell is, for planning, saving and loading (map_server's trinary semantics).
enum class CellState : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

// A grid of T with storage sized once at init; the geometry may change later (e.g. a rolling window
// moving its origin) as long as the cell count stays within capacity.
template <typename T>
class Grid {
 public:
  Grid() = default;
  explicit Grid(const GridGeometry& g) { reserve_at_init(g); }
  // Sizes storage for g's cells and adopts g. Init-time only. Cells are uninitialised.
  void reserve_at_init(const GridGeometry& g) {
    cells_.reserve_at_init(g.cell_count());
    cells_.resize(g.cell_count());
    geometry_ = g;
  }
  // Adopts a new geometry without allocating; kCapacityExceeded when it needs more cells.
  Status set_geometry(const GridGeometry& g) {
    if (g.cell_count() > cells_.capacity()) return Status::kCapacityExceeded;
    cells_.resize(g.cell_count());
    geometry_ = g;
    return Status::kOk;
  }
  // Moves the grid (same cells, new origin): unlike set_geometry it cannot fail.
  void set_origin(float origin_x_m, float origin_y_m) {
    geometry_.origin_x_m = origin_x_m;
    geometry_.origin_y_m = origin_y_m;
  }
  // No cells (the empty geometry, which always fits: unlike set_geometry it cannot fail).
  void clear_geometry() {
    cells_.clear();
    geometry_ = GridGeometry{};
  }
  void fill(const T& v) {
    for (T& c : cells_) c = v;
  }

  const GridGeometry& geometry() const { return geometry_; }
  int width() const { return geometry_.width; }
  int height() const { return geometry_.height; }
  std::size_t size() const { return cells_.size(); }
  std::size_t capacity() const { return cells_.capacity(); }
  T& at(int i, int j) { return cells_[geometry_.index(i, j)]; }
  const T& at(int i, int j) const { return cells_[geometry_.index(i, j)]; }
  T& operator[](std::size_t k) { return cells_[k]; }
  const T& operator[](std::size_t k) const { return cells_[k]; }
  T* data() { return cells_.data(); }
  const T* data() const { return cells_.data(); }

 private:
  GridGeometry geometry_;
  FixedVector<T> cells_;
};

using StateGrid = Grid<CellState>;

// Bilinear sample of a float grid at continuous grid coordinates (cells; cell centres at k + 0.5),
// clamped to the border. Used for distance fields (metres to the nearest obstacle).
inline float sample_bilinear(const Grid<float>& g, float gx, float gy) {
  const int w = g.width(), h = g.height();
  float fx = gx - 0.5f, fy = gy - 0.5f;
  fx = fx < 0.0f ? 0.0f : (fx > static_cast<float>(w - 1) ? static_cast<float>(w - 1) : fx);
  fy = fy < 0.0f ? 0.0f : (fy > static_cast<float>(h - 1) ? static_cast<float>(h - 1) : fy);
  const int i0 = static_cast<int>(fx), j0 = static_cast<int>(fy);
  const int i1 = i0 + 1 < w ? i0 + 1 : i0, j1 = j0 + 1 < h ? j0 + 1 : j0;
  const float ax = fx - static_cast<float>(i0), ay = fy - static_cast<float>(j0);
  const float a = g.at(i0, j0) + ax * (g.at(i1, j0) - g.at(i0, j0));
  const float b = g.at(i0, j1) + ax * (g.at(i1, j1) - g.at(i0, j1));
  return a + ay * (b - a);
}

}  // namespace stereonav::map
