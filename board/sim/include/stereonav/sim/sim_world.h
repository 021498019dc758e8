// The simulated world at a simulated time: which boxes exist (static boxes that have appeared,
// moving boxes at their current place) and the true clearance of a circular robot footprint, for
// collisions and min_clearance. Sized at construction from the scenario; update() and the queries
// never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "stereonav/sim/scenario.h"

namespace stereonav::sim {

class World {
 public:
  explicit World(const Scenario& scenario);

  // Moves the world to simulated time t_s (any order; positions are a function of time).
  void update(double t_s);

  // The boxes that exist at the last update() time (static ones first, then the movers).
  const WorldBox* boxes() const { return active_.data(); }
  std::size_t box_count() const { return active_count_; }
  // A stable identity of active box k: its index among the scenario's boxes, or the number of
  // boxes plus its index among the movers.
  std::uint32_t box_id(std::size_t k) const { return active_ids_[k]; }
  std::size_t id_count() const { return scenario_.boxes.size() + scenario_.movers.size(); }
  // Moves scenario box `index` (a box placed when its event fires); takes effect at the next update().
  void place_box(std::size_t index, const Box& b) {
    if (index < scenario_.boxes.size()) scenario_.boxes[index].box = b;
  }
  const Scenario& scenario() const { return scenario_; }

  // Distance (m) from the disc of radius radius_m centred at (x, y) to the nearest box whose bottom
  // is below height_m (the robot's height), in the floor plane; negative when they overlap.
  // cap_m when nothing is nearer than cap_m.
  float clearance_m(float x, float y, float radius_m, float height_m, float cap_m = 10.f) const;

 private:
  Scenario scenario_;
  std::vector<WorldBox> active_;  // capacity: every box and mover
  std::vector<std::uint32_t> active_ids_;
  std::size_t active_count_ = 0;
};

// Distance (m) in the floor plane from (x, y) to the axis-aligned rectangle of `b`; 0 inside.
float distance_to_box_m(const Box& b, float x, float y);

}  // namespace stereonav::sim
