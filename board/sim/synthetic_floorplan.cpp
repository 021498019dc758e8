// Floor plan drawing: walls on a room grid, one door per internal wall, shelves and boxes inside.
#include "stereonav/sim/synthetic_floorplan.h"

namespace stereonav::sim {
namespace {

// A small integer hash stream (same numbers on every platform).
struct Rng {
  std::uint32_t s;
  std::uint32_t next() {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  }
  float uniform() { return static_cast<float>(next() >> 8) * (1.0f / 16777216.0f); }
};

void fill_cells(map::StateGrid* g, float x0, float y0, float x1, float y1, map::CellState s) {
  const map::GridGeometry& geo = g->geometry();
  int i0 = static_cast<int>(x0 / geo.resolution_m), i1 = static_cast<int>(x1 / geo.resolution_m);
  int j0 = static_cast<int>(y0 / geo.resolution_m), j1 = static_cast<int>(y1 / geo.resolution_m);
  i0 = i0 < 0 ? 0 : i0;
  j0 = j0 < 0 ? 0 : j0;
  i1 = i1 >= geo.width ? geo.width - 1 : i1;
  j1 = j1 >= geo.height ? geo.height - 1 : j1;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) g->at(i, j) = s;
  }
}

}  // namespace

void render_floorplan(const FloorplanConfig& c, map::StateGrid* out) {
  map::GridGeometry geo;
  geo.width = c.width;
  geo.height = c.height;
  geo.resolution_m = c.resolution_m;
  out->reserve_at_init(geo);
  out->fill(map::CellState::kUnknown);
  Rng rng{c.seed * 2654435761u + 12345u};
  const float r = c.resolution_m, b = static_cast<float>(c.unknown_border) * r;
  const float x_max = static_cast<float>(c.width) * r - b, y_max = static_cast<float>(c.height) * r - b;
  using map::CellState;
  fill_cells(out, b, b, x_max, y_max, CellState::kFree);
  // Outer walls.
  fill_cells(out, b, b, x_max, b + c.wall_m, CellState::kOccupied);
  fill_cells(out, b, y_max - c.wall_m, x_max, y_max, CellState::kOccupied);
  fill_cells(out, b, b, b + c.wall_m, y_max, CellState::kOccupied);
  fill_cells(out, x_max - c.wall_m, b, x_max, y_max, CellState::kOccupied);
  const int nx = static_cast<int>((x_max - b) / c.room_m), ny = static_cast<int>((y_max - b) / c.room_m);
  const float px = (x_max - b) / static_cast<float>(nx > 0 ? nx : 1), py = (y_max - b) / static_cast<float>(ny > 0 ? ny : 1);
  // Internal walls, each with one door at a random position along it (per room side).
  for (int k = 1; k < nx; ++k) {
    const float x = b + k * px;
    for (int m = 0; m < ny; ++m) {
      const float y0 = b + m * py, y1 = y0 + py;
      fill_cells(out, x, y0, x + c.wall_m, y1, CellState::kOccupied);
      const float d = y0 + 0.6f + rng.uniform() * (py - 1.2f - c.door_m);
      fill_cells(out, x, d, x + c.wall_m, d + c.door_m, CellState::kFree);
    }
  }
  for (int m = 1; m < ny; ++m) {
    const float y = b + m * py;
    for (int k = 0; k < nx; ++k) {
      const float x0 = b + k * px, x1 = x0 + px;
      fill_cells(out, x0, y, x1, y + c.wall_m, CellState::kOccupied);
      const float d = x0 + 0.6f + rng.uniform() * (px - 1.2f - c.door_m);
      fill_cells(out, d, y, d + c.door_m, y + c.wall_m, CellState::kFree);
    }
  }
  // Furniture: every other room gets shelf rows, the rest a few boxes; 1.0 m kept from the walls.
  for (int m = 0; m < ny; ++m) {
    for (int k = 0; k < nx; ++k) {
      const float x0 = b + k * px + 1.5f, x1 = b + (k + 1) * px - 1.5f;
      const float y0 = b + m * py + 1.5f, y1 = b + (m + 1) * py - 1.5f;
      if (x1 - x0 < 1.0f || y1 - y0 < 1.0f) continue;
      if (((k + m) & 1) == 0) {
        for (float x = x0; x + 0.4f <= x1; x += 1.6f) fill_cells(out, x, y0, x + 0.4f, y1, CellState::kOccupied);
      } else {
        for (int n = 0; n < 4; ++n) {
          const float bx = x0 + rng.uniform() * (x1 - x0 - 0.6f), by = y0 + rng.uniform() * (y1 - y0 - 0.6f);
          fill_cells(out, bx, by, bx + 0.3f + 0.3f * rng.uniform(), by + 0.3f + 0.3f * rng.uniform(),
                     CellState::kOccupied);
        }
      }
    }
  }
}

}  // namespace stereonav::sim
