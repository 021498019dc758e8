// A ray-cast renderer of a rectified stereo camera in a box world: exact depth and disparity, and a
// Mono8 image pair whose procedural texture is fixed to the surfaces (each surface with its own
// texture strength), so a surface point has the same radiance in both views. A SensorModel adds
// what a real module adds on top: read and shot noise (seeded, per frame) and a gain / offset
// difference between the eyes; the default model is ideal. Used by the simulator and by the
// stereo front end's accuracy tests. API agreed with the simulator (docs in each function).
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "stereonav/hal/camera.h"          // hal::ImageView
#include "stereonav/sim/synthetic_room.h"  // sim::PinholeCamera, sim::Box

namespace stereonav::sim {

// A world for rendering: a floor plane at z = floor_z_m, an optional ceiling, and axis-aligned boxes
// (walls are thin boxes). World frame: x forward, y left, z up, metres. Fixed capacity.
// Texture strength: the texture's contrast relative to the default (1 = strongly textured, as
// wood or a printed pattern; ~0.02-0.05 = a painted wall, below the sensor noise's reach of block
// matching; 0 = uniform grey).
struct SceneBox {
  Box box;
  std::uint32_t texture_seed = 0;
  float texture_strength = 1.f;
};
// A floor region [min_x, max_x] x [min_y, max_y] (world metres) with its own texture strength
// (a rug, a polished patch); the first patch containing a floor point wins.
struct FloorPatch {
  float min_x_m = 0.f, min_y_m = 0.f, max_x_m = 0.f, max_y_m = 0.f;
  float texture_strength = 1.f;
};
struct Scene {
  static constexpr std::size_t kMaxBoxes = 256;
  static constexpr std::size_t kMaxFloorPatches = 32;
  float floor_z_m = 0.f;
  bool has_ceiling = false;
  float ceiling_z_m = 2.6f;
  float max_range_m = 20.f;  // rays that hit nothing closer (distance along the ray): no depth
  float floor_texture_strength = 1.f, ceiling_texture_strength = 1.f;
  SceneBox boxes[kMaxBoxes];
  std::size_t box_count = 0;  // boxes[0 .. box_count) are used; clamped to kMaxBoxes
  FloorPatch floor_patches[kMaxFloorPatches];
  std::size_t floor_patch_count = 0;  // clamped to kMaxFloorPatches
};

// The photometric model of the two sensors, in grey levels (DN, 8-bit). Noise per pixel:
// sigma^2 = read_noise_dn^2 + I / electrons_per_dn (shot noise of the ideal level I), drawn from a
// counter-based hash of (seed, frame, eye, pixel): no state, so frame k of a seed is always the
// same image. The right eye's level is I * right_gain + right_offset_dn before noise.
// Default: ideal (no noise, identical eyes).
struct SensorModel {
  float read_noise_dn = 0.f;     // sigma of the Gaussian read noise, DN
  float electrons_per_dn = 0.f;  // conversion gain, e-/DN; <= 0: no shot noise
  float right_gain = 1.f;        // right eye's response relative to the left
  float right_offset_dn = 0.f;   // right eye's black-level offset, DN
  std::uint32_t seed = 1;
  bool ideal() const { return read_noise_dn <= 0.f && electrons_per_dn <= 0.f && right_gain == 1.f && right_offset_dn == 0.f; }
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
  StereoRenderer();
  ~StereoRenderer();
  StereoRenderer(StereoRenderer&&) noexcept;
  StereoRenderer& operator=(StereoRenderer&&) noexcept;
  // Precomputes per-pixel rays for the rectified left camera (right = left shifted by +baseline
  // along optical x). Init-time: allocates.
  void init(const PinholeCamera& camera);
  const PinholeCamera& camera() const;
  // The sensor model render_pair applies (default ideal). Never allocates.
  void set_sensor(const SensorModel& sensor) { sensor_ = sensor; }
  // Renders the right eye on a second thread in render_pair from now on (started here: init-time,
  // allocates); the images are the same as with one thread. Idempotent.
  void start_worker();
  const SensorModel& sensor() const { return sensor_; }
  // world_from_left_optical: optical frame x right, y down, z forward. Never allocates.
  // Depth (optical z, metres) per left pixel, row-major width*height; NaN where nothing is hit.
  void render_depth(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, float* depth_m) const;
  // Rectified Mono8 left/right images of the scene with a procedural texture fixed to the surfaces
  // (so a surface point has the same radiance in both views), ready for StereoBM/SGBM, through the
  // sensor model; `frame` picks the noise (same frame, same seed: same images). Pixels whose ray
  // hits nothing have level 0 (then the sensor's offset and noise). Views of another size or
  // format are left untouched.
  void render_pair(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, hal::ImageView left,
                   hal::ImageView right, std::uint64_t frame = 0) const;
  // Exact disparity of the left view, kDisparity16 at `scale` units per pixel, 0 = no depth.
  // (round(fx * B / Z * scale), saturated at 65535.) A view of another size or format is untouched.
  void render_disparity(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                        hal::ImageView disparity, float scale = 16.f) const;

  // Additions beyond the agreed API.
  // The texture strength of the surface each left pixel sees (row-major), NaN where nothing is hit:
  // the truth that sorts a matcher's errors by texture. Never allocates.
  void render_texture_strength(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical,
                               float* strength) const;
  // Per scene box: how many left pixels of the lattice every `step` pixels (from step / 2) see it
  // nearer than max_depth_m (optical depth) — what a frame shows of each box. counts: box_count
  // entries. Never allocates.
  void count_box_pixels(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, std::uint32_t step,
                        float max_depth_m, std::uint32_t* counts) const;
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
  // eye: 0 left, 1 right (its gain / offset and its own noise stream).
  void render_view(const Scene& scene, const Eigen::Isometry3f& world_from_optical, hal::ImageView view, int eye,
                   std::uint64_t frame) const;
  float texture_strength(const Scene& scene, std::uint32_t surface, const Eigen::Vector3f& p) const;
  // Per left pixel: the optical depth, or (strength) the texture strength; NaN where nothing is hit.
  void render_per_pixel(const Scene& scene, const Eigen::Isometry3f& world_from_left_optical, float* out,
                        bool strength) const;
  // The last lattice cell's corner values per octave: neighbouring pixels of a row mostly fall in
  // the same cells, so a view is rendered with a fraction of the hashes (same values exactly).
  struct LatticeCache;
  float texture(const Scene& scene, std::uint32_t surface, const Eigen::Vector3f& p, float depth_m,
                LatticeCache& cache) const;

  struct Worker;  // the right eye's thread (start_worker)

  PinholeCamera camera_;
  SensorModel sensor_;
  std::unique_ptr<Worker> worker_;
  std::vector<float> ray_x_;  // (u - cx) / fx per column
  std::vector<float> ray_y_;  // (v - cy) / fy per row
};

}  // namespace stereonav::sim
