// Reprojection of a rectified disparity image into an organized point cloud (paper eq. 1-2):
//   Z = f * B / d,  X = (u - cx) * Z / f,  Y = (v - cy) * Z / f
// in the LEFT rectified optical frame (x right, y down, z forward), metres. Pixel centres are at
// integer (u, v), as in OpenCV. Invalid pixels (disparity not above the minimum, non-finite, or a
// depth outside the limits) become NaN points, so the cloud stays organized (index v*width + u).
//
// The per-pixel arithmetic is reproject_pixel() below: inline, plain C++, no library calls, marked
// STEREONAV_HD so cuda/'s disparity kernel runs the very same code (common/hd.h).
//
// Two filters against stereo matching errors (DepthFilter, off by default; docs/mapping.md):
// - the depth-uncertainty model sigma_Z = Z^2 * sigma_d / (f * B) of a disparity error of sigma_d
//   pixels; points whose sigma_Z exceeds max_sigma_z_m are invalid, which sets the usable range
//   Z <= sqrt(max_sigma_z_m * f * B / sigma_d) (usable_max_depth_m);
// - depth-discontinuity rejection: a pixel whose disparity differs by more than max_jump_px from a
//   neighbour jump_radius_px away along its row or column (max_jump_ratio * d when larger; or whose
//   neighbour there has no match) is
//   invalid. Matchers smear disparity across occlusion edges: the points there lie between the
//   foreground and the background, streaks along the line of sight past a box's edges.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/common/hd.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::cloud {

struct DepthFilter {
  float sigma_d_px = 0.f;  // disparity error (1 sigma), pixels; 0: no uncertainty bound
  float max_sigma_z_m = std::numeric_limits<float>::infinity();  // sigma_Z above this -> NaN (> 0)
  float max_jump_px = 0.f;   // discontinuity test: 0 off; else the largest neighbour difference kept
  float max_jump_ratio = 0.f;  // ... or this share of the pixel's disparity, when larger (slanted surfaces)
  std::uint32_t jump_radius_px = 1;  // the neighbours' distance (1 .. 8)
};

struct ReprojectParams {
  float f_px = 0.f;         // rectified focal length (fx of the left rectified camera), pixels
  float cx_px = 0.f;        // rectified principal point of the left camera, pixels
  float cy_px = 0.f;
  float baseline_m = 0.f;   // distance between the rectified camera centres, metres (> 0)
  float min_disparity_px = 0.f;  // disparities <= this are invalid (>= 0; 0 rejects d == 0)
  float min_depth_m = 0.f;  // optical Z below this -> NaN
  float max_depth_m = std::numeric_limits<float>::infinity();  // optical Z above this -> NaN
  DepthFilter filter;
};

// What one reprojection produced.
struct ReprojectStats {
  std::size_t pixels = 0;        // width * height
  std::size_t valid_points = 0;  // finite points written
};

// Constants of the per-pixel formula, derived once per call from ReprojectParams.
struct ReprojectConstants {
  float fb = 0.f;      // f * B, pixel-metres
  float inv_f = 0.f;   // 1 / f
  float cx = 0.f, cy = 0.f;
  float min_d = 0.f;   // pixels
  float min_z = 0.f, max_z = 0.f;  // metres
  float max_z2 = 0.f;  // Z^2 above this: sigma_Z over the bound (max_sigma_z_m * f * B / sigma_d)
  float max_jump = 0.f;  // pixels; 0: no discontinuity test
  float jump_ratio = 0.f;  // of the pixel's disparity, when that is larger than max_jump
  std::uint32_t jump_radius = 1;  // pixels to the neighbours the test reads
};

STEREONAV_HD inline ReprojectConstants make_reproject_constants(const ReprojectParams& p) {
  ReprojectConstants k;
  k.fb = p.f_px * p.baseline_m;
  k.inv_f = 1.f / p.f_px;
  k.cx = p.cx_px;
  k.cy = p.cy_px;
  k.min_d = p.min_disparity_px;
  k.min_z = p.min_depth_m;
  k.max_z = p.max_depth_m;
  k.max_z2 = p.filter.sigma_d_px > 0.f ? p.filter.max_sigma_z_m * k.fb / p.filter.sigma_d_px
                                       : std::numeric_limits<float>::infinity();
  k.max_jump = p.filter.max_jump_px;
  k.jump_ratio = p.filter.max_jump_ratio;
  k.jump_radius = p.filter.jump_radius_px;
  return k;
}

// Eq. 1-2 for one pixel: writes the point (or NaN x, y, z) and returns whether it is valid.
// Branch-free (selects, no early return) so the row loops vectorise; NaN disparities fail the
// comparisons and come out invalid.
STEREONAV_HD inline bool reproject_pixel(const ReprojectConstants& k, float u, float v, float d, float* x,
                                         float* y, float* z) {
  const float zz = k.fb / d;
  const bool ok = (d > k.min_d) & (zz >= k.min_z) & (zz <= k.max_z) & (zz * zz <= k.max_z2);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float s = zz * k.inv_f;
  *z = ok ? zz : nan;
  *x = ok ? (u - k.cx) * s : nan;
  *y = ok ? (v - k.cy) * s : nan;
  return ok;
}

// A neighbour's disparity n has a match and lies within j of d.
STEREONAV_HD inline bool same_surface(float min_d, float d, float n, float j) {
  return (n > min_d) & (n - d <= j) & (d - n <= j);
}

// The discontinuity test for one pixel: its disparity d and its neighbours' (jump_radius_px away;
// at the image border the pixel's own d). A neighbour without a match (<= min_d, NaN) or one more
// than max(max_jump, jump_ratio * d) away fails (a surface seen at a slant changes disparity by a
// share of d per pixel, an occlusion edge by the difference of two depths); so does d itself when it has no match. Returns the disparity to
// reproject: d, or NaN (invalid). max_jump 0: d unchanged.
STEREONAV_HD inline float continuous_disparity(const ReprojectConstants& k, float d, float left, float right, float up,
                                               float down) {
  const float rel = k.jump_ratio * d;
  const float j = rel > k.max_jump ? rel : k.max_jump;
  const bool ok = (k.max_jump <= 0.f) | (same_surface(k.min_d, d, left, j) & same_surface(k.min_d, d, right, j) &
                                         same_surface(k.min_d, d, up, j) & same_surface(k.min_d, d, down, j));
  return ok ? d : std::numeric_limits<float>::quiet_NaN();
}

// The usable range of the depth model: min(max_depth_m, sqrt(max_sigma_z_m * f * B / sigma_d)).
float usable_max_depth_m(const ReprojectParams& p);

// The first invalid field: f, B not positive and finite, min_disparity_px < 0, the depth limits
// not ordered (0 <= min <= max), the filter's sigma_d_px < 0, max_sigma_z_m not > 0, max_jump_px < 0,
// jump_radius_px outside 1 .. 8. reproject_disparity also refuses (kInvalidArgument) width/height 0
// or a stride below the width.
ConfigError validate(const ReprojectParams& p);

// Float disparity in pixels, `stride` elements between row starts. Fills `out` as an organized
// width x height cloud; kCapacityExceeded (out's overflow counter bumped, out unchanged) when it
// cannot hold width*height points. Never allocates.
Status reproject_disparity(const float* disparity, std::size_t stride, std::uint32_t width, std::uint32_t height,
                           const ReprojectParams& params, PointCloud& out, ReprojectStats* stats = nullptr);

// Fixed-point disparity: value / scale pixels (OpenCV StereoBM/SGBM: CV_16S, scale 16, negative =
// no match; cameras' Disparity16: unsigned, 0 = no match). `stride` in elements. scale > 0.
Status reproject_disparity(const std::int16_t* disparity, std::size_t stride, std::uint32_t width,
                           std::uint32_t height, float scale, const ReprojectParams& params, PointCloud& out,
                           ReprojectStats* stats = nullptr);
Status reproject_disparity(const std::uint16_t* disparity, std::size_t stride, std::uint32_t width,
                           std::uint32_t height, float scale, const ReprojectParams& params, PointCloud& out,
                           ReprojectStats* stats = nullptr);

}  // namespace stereonav::cloud
