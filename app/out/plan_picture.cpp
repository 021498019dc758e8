// Plan pictures: cells as scale x scale pixel blocks (row 0 at the top = the map's largest y),
// then lines and markers drawn in pixel coordinates.
#include "out/plan_picture.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "out/picture_canvas.h"
#include "stereonav/io/png.h"

namespace stereonav::app {
namespace {

Rgb cell_colour(map::CellState s, std::uint8_t cost) {
  if (s == map::CellState::kOccupied) return {0, 0, 0};
  if (s == map::CellState::kUnknown && cost == plan::cost::kUnknown) return {205, 205, 205};
  const Rgb base = s == map::CellState::kUnknown ? Rgb{205, 205, 205} : Rgb{255, 255, 255};
  if (cost == plan::cost::kLethal) return {255, 170, 170};
  if (cost == plan::cost::kFree || cost > plan::cost::kMaxInflated) return base;
  const double t = static_cast<double>(cost) / plan::cost::kMaxInflated;  // inflation: towards blue
  return {static_cast<std::uint8_t>(base.r - 110 * t), static_cast<std::uint8_t>(base.g - 60 * t), base.b};
}

}  // namespace

void write_plan_picture(const std::string& path, const map::StateGrid& states, const plan::Costmap& costmap,
                        const FixedVector<plan::Point2>& vertices, plan::Point2 start, plan::Point2 goal,
                        const plan::PlanResult& result, int scale) {
  const map::GridGeometry& g = states.geometry();
  if (scale <= 0) {
    const int side = g.width > g.height ? g.width : g.height;
    scale = side >= 800 ? 1 : (800 + side - 1) / side;
    scale = scale > 8 ? 8 : scale;
  }
  const int w = g.width * scale, h = g.height * scale;
  Canvas c(w, h);
  const bool have_costs = costmap.geometry().width == g.width && costmap.geometry().height == g.height;
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const Rgb col = cell_colour(states.at(i, j), have_costs ? costmap.costs().at(i, j) : plan::cost::kFree);
      for (int y = 0; y < scale; ++y) {
        for (int x = 0; x < scale; ++x) c.set(i * scale + x, (g.height - 1 - j) * scale + y, col);
      }
    }
  }
  // Map frame -> pixel: through grid coordinates, flipping rows.
  auto px = [&](plan::Point2 p, double* x, double* y) {
    float gx, gy;
    g.world_to_grid(p.x_m, p.y_m, &gx, &gy);
    *x = gx * scale;
    *y = (g.height - gy) * scale;
  };
  const int thick = scale >= 3 ? 2 : 1;
  for (std::size_t k = 1; k < vertices.size(); ++k) {
    double x0, y0, x1, y1;
    px(vertices[k - 1], &x0, &y0);
    px(vertices[k], &x1, &y1);
    c.line(x0, y0, x1, y1, {220, 0, 0}, thick);
  }
  for (const plan::Point2& v : vertices) {
    double x, y;
    px(v, &x, &y);
    c.disk(x, y, 1.0 + scale * 0.5, {0, 60, 220});
  }
  double sx, sy, gx, gy;
  px(start, &sx, &sy);
  px(goal, &gx, &gy);
  c.disk(sx, sy, 2.0 + scale, {0, 170, 0});
  const double arm = 2.0 + 1.5 * scale;
  c.line(gx - arm, gy - arm, gx + arm, gy + arm, {200, 0, 200}, thick);
  c.line(gx - arm, gy + arm, gx + arm, gy - arm, {200, 0, 200}, thick);
  if (result.has_path && !result.reachable) {
    double ex, ey;
    px(result.end, &ex, &ey);
    c.disk(ex, ey, 1.5 + scale * 0.75, {255, 140, 0});
    c.circle(ex, ey, costmap.lethal_radius_m() / g.resolution_m * scale, {255, 140, 0});
  }
  io::write_png(path, w, h, 3, c.data());
}

}  // namespace stereonav::app
