// A deterministic synthetic building floor plan as a trinary map: outer walls, a grid of rooms
// joined by doors, shelf rows and scattered boxes, with unknown space outside the walls. Used by the
// planning benchmarks (maps far larger than the recorded nav2 one) and the tests.
#pragma once

#include <cstdint>

#include "stereonav/algo/map/grid.h"

namespace stereonav::sim {

struct FloorplanConfig {
  int width = 1000;             // cells
  int height = 1700;            // cells
  float resolution_m = 0.05f;   // metres per cell
  float room_m = 8.0f;          // room pitch (metres)
  float wall_m = 0.15f;         // wall thickness
  float door_m = 1.2f;          // door width
  int unknown_border = 10;      // cells of unknown around the outer walls
  std::uint32_t seed = 1;
};

// Sizes `out` (allocates: init/tool time) and draws the plan. Every room is reachable from every
// other through its doors; shelf rows leave 1.2 m aisles, boxes are scattered at random.
void render_floorplan(const FloorplanConfig& c, map::StateGrid* out);

}  // namespace stereonav::sim
