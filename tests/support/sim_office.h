// The simulated pair camera's realistic model on a scene with textures of every strength: a
// 640x480 module (f = 512 px, B = 0.12 m, the sim board's pair default) on a robot (0.5 m up,
// pitched 15 degrees down) in a room whose floor, walls and boxes are partly strongly and partly
// weakly textured. Shared by the matching test (tests/unit/stereo) and bench_sim_camera.
#pragma once

#include <Eigen/Geometry>

#include "stereonav/sim/stereo_renderer.h"

namespace stereonav::test {

inline constexpr float kStrongTexture = 1.f;
inline constexpr float kWeakTexture = 0.03f;  // a painted wall: ~3 DN of contrast under ~2 DN of noise

// The module camera at width x height with the pair default's 64 degree field of view.
inline sim::PinholeCamera module_camera(std::uint32_t width = 640, std::uint32_t height = 480) {
  sim::PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.5f * static_cast<float>(width) / 0.62486935f;  // tan(32 degrees)
  c.cx = 0.5f * static_cast<float>(width - 1);
  c.cy = 0.5f * static_cast<float>(height - 1);
  c.baseline_m = 0.12f;
  return c;
}

// Ahead of the camera: the front wall 5 m away, strongly textured on the left half, weakly on the
// right; a weak left wall and a strong right wall; a strong and a weak box; a weak floor patch.
inline sim::Scene mixed_texture_office() {
  sim::Scene s;
  s.max_range_m = 20.f;
  auto add = [&s](float x0, float y0, float x1, float y1, float h, float strength) {
    sim::SceneBox& b = s.boxes[s.box_count];
    b.box.min_m = Eigen::Vector3f(x0, y0, 0.f);
    b.box.max_m = Eigen::Vector3f(x1, y1, h);
    b.texture_seed = static_cast<std::uint32_t>(s.box_count + 11);
    b.texture_strength = strength;
    ++s.box_count;
  };
  add(5.0f, 0.0f, 5.1f, 3.0f, 2.5f, kStrongTexture);  // front wall, left half
  add(5.0f, -3.0f, 5.1f, 0.0f, 2.5f, kWeakTexture);   // front wall, right half
  add(-1.f, 2.0f, 5.0f, 2.1f, 2.5f, kWeakTexture);    // left wall
  add(-1.f, -2.1f, 5.0f, -2.0f, 2.5f, kStrongTexture);  // right wall
  add(2.5f, 0.3f, 3.0f, 0.8f, 0.8f, kStrongTexture);  // box left of centre
  add(3.0f, -1.2f, 3.5f, -0.6f, 0.8f, kWeakTexture);  // box right of centre
  s.floor_patches[0] = sim::FloorPatch{1.2f, -1.5f, 2.6f, 0.f, kWeakTexture};
  s.floor_patch_count = 1;
  return s;
}

// The robot's camera: 0.5 m above the floor at the origin, looking along +x, pitched 15 degrees down.
inline Eigen::Isometry3f robot_camera_pose() {
  const float p = 15.f * 3.14159265f / 180.f;
  Eigen::Matrix3f optical_to_level;  // optical x right, y down, z forward -> world x fwd, y left, z up
  optical_to_level << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3f t = Eigen::Isometry3f::Identity();
  t.linear() = Eigen::AngleAxisf(p, Eigen::Vector3f::UnitY()).toRotationMatrix() * optical_to_level;
  t.translation() = Eigen::Vector3f(0.f, 0.f, 0.5f);
  return t;
}

}  // namespace stereonav::test
