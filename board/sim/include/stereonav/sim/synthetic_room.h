// A deterministic synthetic stereo-camera point cloud of a closed room with box obstacles.
//
// The cloud is what a stereo camera would hand the pipeline: organized width x height, in the
// camera OPTICAL frame (x right, y down, z forward), NaN where there is no depth. Depth noise is
// applied in disparity, so the error grows as z^2 / (f B) * sigma_d along each ray, and holes come
// in blobs and scanline streaks (more on textureless walls/ceiling) like stereo matching failures.
// The scene is given in the ROBOT frame (x forward, y left, z up); the two are tied by
// stereonav::cloud::optical_to_robot.
//
// Same config (seed included) -> bit-identical cloud. The random stream is an integer hash and the
// Gaussian uses only + - * / sqrt, so no libm or standard-library distribution can change it; only
// floating-point contraction (FMA) on a different target could change the last bits.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"

namespace stereonav::sim {

// A rectified pinhole model of the left camera; baseline_m sets how fast stereo noise grows.
struct PinholeCamera {
  std::uint32_t width = 1280, height = 720;                // pixels
  float fx = 700.f, fy = 700.f, cx = 639.5f, cy = 359.5f;  // pixels
  float baseline_m = 0.12f;                                // metres between the two cameras
};

// An axis-aligned box in the robot frame (metres), min_m <= max_m on every axis.
struct Box {
  Eigen::Vector3f min_m = Eigen::Vector3f::Zero();
  Eigen::Vector3f max_m = Eigen::Vector3f::Zero();
};

// A closed room in the robot frame, so every ray from a camera inside it hits something. The camera
// must be inside the room and outside every box (a box containing the camera is ignored).
struct RoomScene {
  static constexpr std::size_t kMaxBoxes = 8;
  float floor_z_m = 0.f;
  float ceiling_z_m = 2.6f;
  float front_wall_x_m = 7.f;
  float back_wall_x_m = -3.f;
  float left_wall_y_m = 3.5f;
  float right_wall_y_m = -3.5f;
  Box boxes[kMaxBoxes];
  std::size_t box_count = 0;  // boxes[0 .. box_count) are used; clamped to kMaxBoxes
};

// The default obstacles, all in front of a camera at the robot origin: two 0.5 m cubes (2.0 m ahead
// left of centre, 3.0 m ahead right of centre), a low 0.25 m step 3.8 m ahead, a floor-to-ceiling
// pillar 4.5 m ahead on the left, and a 0.9 m cabinet against the right wall 5.5 m ahead.
RoomScene default_room();

struct SyntheticCloudConfig {
  PinholeCamera camera;
  cloud::Extrinsics extrinsics{/*height_m=*/0.8f, /*pitch_rad=*/deg_to_rad(12.f)};
  RoomScene scene = default_room();
  float disparity_noise_px = 0.1f;  // sigma of the disparity error; 0 = exact geometry
  float hole_fraction = 0.08f;  // fraction of all pixels blanked (NaN) by the hole model, [0, 1]
  float max_depth_m = 20.f;     // optical z beyond this (after noise) -> NaN
  float obstacle_top_m = 1.2f;  // truth only: box/wall points below this height above the floor
                                // count as obstacles
  std::uint64_t seed = 1;
};

// Per-pixel surface labels (optional output of render_room_cloud): what the ray hit.
namespace label {
constexpr std::uint8_t kNone = 0;  // the ray hit nothing (camera outside the room)
constexpr std::uint8_t kFloor = 1;
constexpr std::uint8_t kCeiling = 2;
constexpr std::uint8_t kFrontWall = 3;
constexpr std::uint8_t kBackWall = 4;
constexpr std::uint8_t kLeftWall = 5;
constexpr std::uint8_t kRightWall = 6;
constexpr std::uint8_t kBoxBase = 8;  // box i is kBoxBase + i
constexpr bool is_wall(std::uint8_t l) { return l >= kFrontWall && l <= kRightWall; }
constexpr bool is_box(std::uint8_t l) { return l >= kBoxBase; }
}  // namespace label

// What the renderer knows about the cloud it produced. Point counts are of valid (non-NaN) points.
struct SyntheticCloudTruth {
  bool ok = false;      // false: config invalid or a capacity too small; `out` then empty
  cloud::Plane floor_optical;  // n·p + d = 0 in the optical frame, unit n pointing up (d > 0 when
                        // the camera is above the floor)
  std::size_t valid_points = 0;
  std::size_t floor_points = 0;
  std::size_t obstacle_points = 0;  // on boxes and walls, below obstacle_top_m above the floor
  std::size_t ceiling_points = 0;
  std::size_t wall_points = 0;  // any height
  std::size_t box_points = 0;   // any height
  std::size_t hole_points = 0;  // pixels blanked by the hole model (= round(hole_fraction*N),
                                // at most the number of pixels that had depth)
  std::size_t out_of_range_points = 0;  // rays that hit nothing or landed beyond max_depth_m
};

// Fills `out` as an organized width x height cloud (row-major, index v*width + u), NaN = no depth.
// Fails (ok = false, `out` resized to 0) when out.capacity() < width*height, when `labels` is given
// with labels_capacity < width*height, or when the camera/config is invalid (zero size, fx/fy <= 0,
// noise with baseline <= 0, negative noise, hole_fraction outside [0, 1], max depth <= 0). `labels`,
// when given, receives the surface each pixel's ray hit, also for pixels that are holes or out of
// range. Never allocates.
SyntheticCloudTruth render_room_cloud(const SyntheticCloudConfig& cfg, cloud::PointCloud& out,
                                      std::uint8_t* labels = nullptr,
                                      std::size_t labels_capacity = 0);

}  // namespace stereonav::sim
