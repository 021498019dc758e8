// The simulated world at a simulated time: which boxes exist (static boxes that have appeared,
// moving boxes at their current place) and the true clearance of a circular robot footprint, for
// collisions and min_clearance. Sized at construction from the scenario; update() and the queries
// never allocate.
#pragma once

#include <cstddef>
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
  const Scenario& scenario() const { return scenario_; }

  // Distance (m) from the disc of radius radius_m centred at (x, y) to the nearest box whose bottom
  // is below height_m (the robot's height), in the floor plane; negative when they overlap.
  // cap_m when nothing is nearer than cap_m.
  float clearance_m(float x, float y, float radius_m, float height_m, float cap_m = 10.f) const;

 private:
  Scenario scenario_;
  std::vector<WorldBox> active_;  // capacity: every box and mover
  std::size_t active_count_ = 0;
};

// Distance (m) in the floor plane from (x, y) to the axis-aligned rectangle of `b`; 0 inside.
float distance_to_box_m(const Box& b, float x, float y);

}  // namespace stereonav::sim
