// A ray-cast renderer of a rectified stereo camera in a box world: exact depth and disparity, and a
// Mono8 image pair whose procedural texture is fixed to the surfaces, so a surface point has the
// same intensity in both views (what block matching assumes). Used by the simulator and by the
// stereo front end's accuracy tests. API agreed with the simulator (docs in each function).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "stereonav/hal/camera.h"          // hal::ImageView
#include "stereonav/sim/synthetic_room.h"  // sim::PinholeCamera, sim::Box

namespace stereonav::sim {

// A world for rendering: a floor plane at z = floor_z_m, an optional ceiling, and axis-aligned boxes
// (walls are thin boxes). World frame: x forward, y left, z up, metres. Fixed capacity.
struct SceneBox {
  Box box;
  std::uint32_t texture_seed = 0;
};
struct Scene {
  static constexpr std::size_t kMaxBoxes = 256;
  float floor_z_m = 0.f;
  bool has_ceiling = false;
  float ceiling_z_m = 2.6f;
  float max_range_m = 20.f;  // rays that hit nothing closer (distance along the ray): no depth
  SceneBox boxes[kMaxBoxes];
  std::size_t box_count = 0;  // boxes[0 .. box_count) are used; clamped to kMaxBoxes
};

// A room of known geometry for stereo checks (`stereonav stereo --synthetic`, the stereo tests):
// floor, ceiling at 2.6 m, walls 6 m ahead and 3 m to each side, two 0.5 m cubes, a pillar and a
// cabinet. Every visible surface lies between ~1.4 m and 7 m from a camera at stereo_demo_pose(),
// so the default PinholeCamera (700 px, 0.12 m) sees it with disparities of about 13..60 px.
Scene stereo_demo_room();
// The camera 0.8 m above the floor at the world origin, looking along +x, pitched 2 degrees down.
Eigen::Isometry3f stereo_demo_pose();

class StereoRenderer {
 public:
  // Precomputes per-pixel rays for the rectified left camera (right = left shifted by +baseline
  // along optical x). Init-time: allocates.
  void init(const PinholeCamera& camera);
  const PinholeCamera& camera() const;
  // world_from_left_optical: optical frame x right, y down, z forward. Never allocates.
  // Depth (optical z, metres) per left pixel, row-major width*height; NaN where nothing is hit.
  void render_depth(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, float* depth_m) const;
  // Rectified Mono8 left/right images of the scene with a procedural texture fixed to the surfaces
  // (so a surface point has the same intensity in both views), ready for StereoBM/SGBM.
  // Pixels whose ray hits nothing are 0. Views of another size or format are left untouched.
  void render_pair(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, hal::ImageView left,
                   hal::ImageView right) const;
  // Exact disparity of the left view, kDisparity16 at `scale` units per pixel, 0 = no depth.
  // (round(fx * B / Z * scale), saturated at 65535.) A view of another size or format is untouched.
  void render_disparity(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                        hal::ImageView disparity, float scale = 16.f) const;

  // Additions beyond the agreed API.
  // The texture's intensity (0..255) at world point `p` on the surface `surface` (see hit ids in
  // stereo_renderer.cpp) seen at optical depth `depth_m`: octaves finer than ~1.5 pixels at that
  // depth fade out, so both views (same depth for the same point in a rectified pair) agree.
  float texture(const Scene& scene, std::uint32_t surface, const Eigen::Vector3f& p, float depth_m) const;

 private:
  struct Hit {
    float t;                // ray parameter; with the optical ray (a, b, 1) it is the optical depth
    std::uint32_t surface;  // kNoSurface, kFloorSurface, kCeilingSurface or box index * 8 + face
  };
  Hit cast(const Scene& scene, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) const;
  void render_view(const Scene& scene, const Eigen::Isometry3f& world_from_optical, hal::ImageView view) const;

  PinholeCamera camera_;
  std::vector<float> ray_x_;  // (u - cx) / fx per column
  std::vector<float> ray_y_;  // (v - cy) / fy per row
};

}  // namespace stereonav::sim
