// A simulator scenario: the world (floor, ceiling, walls and boxes, moving obstacles), the robot's
// start and goal, and the scripted events (obstacles appearing, pushes, camera dropouts, e-stops,
// new goals). Plain data filled at init (by app/run/scenario_file.cpp from YAML); the simulator only
// reads it. World frame: x, y on the floor, z up, metres; yaw counter-clockwise from +x, radians.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stereonav/sim/stereo_renderer.h"  // sim::FloorPatch
#include "stereonav/sim/synthetic_room.h"   // sim::Box

namespace stereonav::sim {

// A static box; it exists from appear_s on (0: from the start). Walls are thin boxes.
// texture_strength: the pair camera's texture contrast on its faces (1 strong; see SceneBox).
struct WorldBox {
  Box box;
  double appear_s = 0.0;
  std::uint32_t texture_seed = 0;
  float texture_strength = 1.f;
};

// A box moving along a polyline of its centre at a constant speed, from start_s on; back and forth
// when bounce is set, else it stops at the last point.
struct MovingBox {
  float size_x_m = 0.4f, size_y_m = 0.4f, height_m = 1.0f;
  std::vector<float> path_x_m, path_y_m;  // >= 1 point (1 point: it stands still)
  float speed_mps = 0.5f;
  double start_s = 0.0;
  bool bounce = true;
  std::uint32_t texture_seed = 0;
  float texture_strength = 1.f;
};

enum class EventKind : std::uint8_t {
  kPush,           // the body is moved by (dx, dy) in the world frame and turned by dyaw
  kCameraDropout,  // the camera delivers nothing from at_s to until_s
  kEstop,          // the e-stop input is asserted from at_s to until_s (then released)
  kGoal,           // a new goal (x, y) at at_s
  kBoxAhead,       // scenario box `box_index` is placed ahead of the robot at at_s (it appears then)
};
const char* to_string(EventKind k);

struct ScenarioEvent {
  EventKind kind = EventKind::kPush;
  double at_s = 0.0;
  double until_s = 0.0;                 // dropout / e-stop end
  float dx_m = 0.f, dy_m = 0.f, dyaw_rad = 0.f;  // push
  float x_m = 0.f, y_m = 0.f;           // goal
  // Box ahead: its near face ahead_m from the robot's centre along the heading, width_m across it,
  // depth_m along it; axis-aligned (a heading off the axes gets the rotated footprint's bounds).
  std::uint32_t box_index = 0;
  float ahead_m = 0.f, width_m = 0.f, depth_m = 0.f;
};

struct Scenario {
  std::string name;
  std::string description;
  float floor_z_m = 0.f;
  bool has_ceiling = false;
  float ceiling_z_m = 2.6f;
  // Texture strengths of the floor and ceiling, and floor regions with their own (the pair camera).
  float floor_texture_strength = 1.f, ceiling_texture_strength = 1.f;
  std::vector<FloorPatch> floor_patches;
  // The map's extent (world frame). Unset (min > max): the bounding box of the walls and boxes.
  float map_min_x_m = 1.f, map_min_y_m = 1.f, map_max_x_m = 0.f, map_max_y_m = 0.f;
  std::vector<WorldBox> boxes;
  std::vector<MovingBox> movers;
  std::vector<ScenarioEvent> events;
  float start_x_m = 0.f, start_y_m = 0.f, start_yaw_rad = 0.f;
  bool has_goal = false;
  float goal_x_m = 0.f, goal_y_m = 0.f;
  double time_limit_s = 120.0;  // simulated seconds; the run ends there (reason "time limit")
  bool map_set() const { return map_min_x_m <= map_max_x_m && map_min_y_m <= map_max_y_m; }
};

}  // namespace stereonav::sim
