// The map scored against the simulated world: seen flags per frame, precision and recall at the end.
#include "stereonav/sim/map_truth.h"

#include <algorithm>
#include <cmath>

namespace stereonav::sim {
namespace {

constexpr float kPi = 3.14159265358979f;
// "Within the tolerance" includes centres exactly that far: cell centres and box faces come from
// float arithmetic, so an exact 0.15 m computes as 0.15000001 on one side of a box and 0.14999998
// on the other; a tenth of a millimetre of slack decides both the same way.
constexpr float kSlack_m = 1e-4f;

float wrap(float a) {
  while (a > kPi) a -= 2.f * kPi;
  while (a < -kPi) a += 2.f * kPi;
  return a;
}

// Distance from (x, y) to the rectangle's edges: negative inside.
float signed_distance(const Box& b, float x, float y) {
  const float out = distance_to_box_m(b, x, y);
  if (out > 0.f) return out;
  return -std::min({x - b.min_m.x(), b.max_m.x() - x, y - b.min_m.y(), b.max_m.y() - y});
}

}  // namespace

MapTruth::MapTruth(const MapTruthConfig& c, const map::GridGeometry& seen_lattice)
    : config_(c), lattice_(seen_lattice), seen_(seen_lattice.cell_count(), 0) {}

bool MapTruth::obstacle(const World& world, std::size_t k) const {
  return world.boxes()[k].box.min_m.z() < world.scenario().floor_z_m + config_.robot_height_m;
}

bool MapTruth::boundary_cell(const World& world, float x, float y) const {
  for (std::size_t k = 0; k < world.box_count(); ++k) {
    if (obstacle(world, k) && std::fabs(signed_distance(world.boxes()[k].box, x, y)) <= half_band()) {
      return true;
    }
  }
  return false;
}

// The segment camera (px, py) -> cell centre (cx, cy) enters a box more than tolerance_m before
// its end (2-D slab test).
bool MapTruth::hidden(const World& world, float px, float py, float cx, float cy, float range) const {
  const float dx = cx - px, dy = cy - py;
  for (std::size_t k = 0; k < world.box_count(); ++k) {
    if (!obstacle(world, k)) continue;
    const Box& b = world.boxes()[k].box;
    float t0 = 0.f, t1 = 1.f;
    bool miss = false;
    const float p[2] = {px, py}, d[2] = {dx, dy};
    const float lo[2] = {b.min_m.x(), b.min_m.y()}, hi[2] = {b.max_m.x(), b.max_m.y()};
    for (int a = 0; a < 2 && !miss; ++a) {
      if (std::fabs(d[a]) < 1e-9f) {
        miss = p[a] < lo[a] || p[a] > hi[a];
        continue;
      }
      float ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1;
    }
    if (!miss && t0 * range < range - config_.tolerance_m) return true;
  }
  return false;
}

void MapTruth::observe(const World& world, const Pose2& robot) {
  ++frames_;
  const ViewWedge& v = config_.view;
  const float cs = std::cos(robot.yaw_rad), sn = std::sin(robot.yaw_rad);
  const float px = robot.x_m + cs * v.x_m - sn * v.y_m, py = robot.y_m + sn * v.x_m + cs * v.y_m;
  const float heading = robot.yaw_rad + v.yaw_rad;
  const float ch = std::cos(heading), sh = std::sin(heading);
  const float r = lattice_.resolution_m;
  for (std::size_t k = 0; k < world.box_count(); ++k) {
    if (!obstacle(world, k)) continue;
    const Box& b = world.boxes()[k].box;
    float g0x, g0y, g1x, g1y;
    lattice_.world_to_grid(b.min_m.x() - r, b.min_m.y() - r, &g0x, &g0y);
    lattice_.world_to_grid(b.max_m.x() + r, b.max_m.y() + r, &g1x, &g1y);
    const int i0 = std::max(0, static_cast<int>(std::floor(g0x))), j0 = std::max(0, static_cast<int>(std::floor(g0y)));
    const int i1 = std::min(lattice_.width - 1, static_cast<int>(std::floor(g1x)));
    const int j1 = std::min(lattice_.height - 1, static_cast<int>(std::floor(g1y)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const std::size_t idx = lattice_.index(i, j);
        if (seen_[idx] != 0) continue;
        float cx, cy;
        lattice_.grid_to_world(static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f, &cx, &cy);
        if (std::fabs(signed_distance(b, cx, cy)) > half_band()) continue;
        const float range = std::hypot(cx - px, cy - py);
        const float along = (cx - px) * ch + (cy - py) * sh;  // depth along the heading, as optical Z
        if (along < v.min_range_m || along > v.max_range_m) continue;
        if (std::fabs(wrap(std::atan2(cy - py, cx - px) - heading)) > v.half_fov_rad) continue;
        if (hidden(world, px, py, cx, cy, range)) continue;
        seen_[idx] = 1;
      }
    }
  }
}

MapQuality MapTruth::score(const World& world, const map::StateGrid& map) const {
  MapQuality q;
  const map::GridGeometry& g = map.geometry();
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if (map.at(i, j) != map::CellState::kOccupied) continue;
      ++q.occupied_cells;
      float x, y;
      g.grid_to_world(static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f, &x, &y);
      bool near = false;
      for (std::size_t k = 0; k < world.box_count() && !near; ++k) {
        near = obstacle(world, k) && distance_to_box_m(world.boxes()[k].box, x, y) <= config_.tolerance_m + kSlack_m;
      }
      if (!near) ++q.false_occupied_cells;
    }
  }
  const int reach = static_cast<int>(std::ceil(config_.tolerance_m / g.resolution_m)) + 1;
  const float tol2 = (config_.tolerance_m + kSlack_m) * (config_.tolerance_m + kSlack_m);
  for (int j = 0; j < lattice_.height; ++j) {
    for (int i = 0; i < lattice_.width; ++i) {
      if (seen_[lattice_.index(i, j)] == 0) continue;
      float x, y;
      lattice_.grid_to_world(static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f, &x, &y);
      int mi, mj;
      if (!g.world_to_cell(x, y, &mi, &mj) || !boundary_cell(world, x, y)) continue;  // outside the map, or gone
      ++q.seen_cells;
      bool found = false;
      for (int b = std::max(0, mj - reach); b <= std::min(g.height - 1, mj + reach) && !found; ++b) {
        for (int a = std::max(0, mi - reach); a <= std::min(g.width - 1, mi + reach) && !found; ++a) {
          if (map.at(a, b) != map::CellState::kOccupied) continue;
          float ox, oy;
          g.grid_to_world(static_cast<float>(a) + 0.5f, static_cast<float>(b) + 0.5f, &ox, &oy);
          found = (ox - x) * (ox - x) + (oy - y) * (oy - y) <= tol2;
        }
      }
      if (!found) ++q.missed_cells;
    }
  }
  if (q.occupied_cells > 0) q.precision = 1.0 - static_cast<double>(q.false_occupied_cells) / q.occupied_cells;
  if (q.seen_cells > 0) q.recall = 1.0 - static_cast<double>(q.missed_cells) / q.seen_cells;
  return q;
}

}  // namespace stereonav::sim
