// World state as a function of simulated time.
#include "stereonav/sim/sim_world.h"

#include <algorithm>
#include <cmath>

namespace stereonav::sim {

const char* to_string(EventKind k) {
  switch (k) {
    case EventKind::kPush: return "push";
    case EventKind::kCameraDropout: return "camera_dropout";
    case EventKind::kEstop: return "estop";
    case EventKind::kGoal: return "goal";
    case EventKind::kBoxAhead: return "add_box_ahead";
  }
  return "unknown";
}

float distance_to_box_m(const Box& b, float x, float y) {
  const float dx = std::max({b.min_m.x() - x, 0.f, x - b.max_m.x()});
  const float dy = std::max({b.min_m.y() - y, 0.f, y - b.max_m.y()});
  return std::sqrt(dx * dx + dy * dy);
}

World::World(const Scenario& scenario) : scenario_(scenario) {
  active_.resize(scenario_.boxes.size() + scenario_.movers.size());
  active_ids_.resize(active_.size());
  update(0.0);
}

namespace {

// Centre of a mover at time t: arc length s along the polyline, ping-pong or clamped at the end.
void mover_centre(const MovingBox& m, double t, float* cx, float* cy) {
  const std::size_t n = m.path_x_m.size();
  *cx = m.path_x_m[0];
  *cy = m.path_y_m[0];
  if (n < 2 || t <= m.start_s) return;
  double total = 0.0;
  for (std::size_t k = 1; k < n; ++k) {
    total += std::hypot(m.path_x_m[k] - m.path_x_m[k - 1], m.path_y_m[k] - m.path_y_m[k - 1]);
  }
  if (total <= 0.0) return;
  double s = (t - m.start_s) * m.speed_mps;
  if (m.bounce) {
    s = std::fmod(s, 2.0 * total);
    if (s > total) s = 2.0 * total - s;
  } else if (s > total) {
    s = total;
  }
  for (std::size_t k = 1; k < n; ++k) {
    const double len = std::hypot(m.path_x_m[k] - m.path_x_m[k - 1], m.path_y_m[k] - m.path_y_m[k - 1]);
    if (s <= len || k + 1 == n) {
      const double f = len > 0.0 ? std::min(1.0, s / len) : 0.0;
      *cx = static_cast<float>(m.path_x_m[k - 1] + f * (m.path_x_m[k] - m.path_x_m[k - 1]));
      *cy = static_cast<float>(m.path_y_m[k - 1] + f * (m.path_y_m[k] - m.path_y_m[k - 1]));
      return;
    }
    s -= len;
  }
}

}  // namespace

void World::update(double t_s) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < scenario_.boxes.size(); ++k) {
    if (scenario_.boxes[k].appear_s > t_s) continue;
    active_ids_[n] = static_cast<std::uint32_t>(k);
    active_[n++] = scenario_.boxes[k];
  }
  for (std::size_t k = 0; k < scenario_.movers.size(); ++k) {
    const MovingBox& m = scenario_.movers[k];
    float cx, cy;
    mover_centre(m, t_s, &cx, &cy);
    active_ids_[n] = static_cast<std::uint32_t>(scenario_.boxes.size() + k);
    WorldBox& b = active_[n++];
    b.box.min_m = {cx - 0.5f * m.size_x_m, cy - 0.5f * m.size_y_m, scenario_.floor_z_m};
    b.box.max_m = {cx + 0.5f * m.size_x_m, cy + 0.5f * m.size_y_m, scenario_.floor_z_m + m.height_m};
    b.appear_s = 0.0;
    b.texture_seed = m.texture_seed;
    b.texture_strength = m.texture_strength;
  }
  active_count_ = n;
}

float World::clearance_m(float x, float y, float radius_m, float height_m, float cap_m) const {
  float best = cap_m + radius_m;
  for (std::size_t k = 0; k < active_count_; ++k) {
    const Box& b = active_[k].box;
    if (b.min_m.z() >= scenario_.floor_z_m + height_m) continue;  // passes over the robot
    best = std::min(best, distance_to_box_m(b, x, y));
  }
  return std::min(best - radius_m, cap_m);
}

}  // namespace stereonav::sim
