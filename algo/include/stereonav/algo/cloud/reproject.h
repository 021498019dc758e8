// Reprojection of a rectified disparity image into an organized point cloud (paper eq. 1-2):
//   Z = f * B / d,  X = (u - cx) * Z / f,  Y = (v - cy) * Z / f
// in the LEFT rectified optical frame (x right, y down, z forward), metres. Pixel centres are at
// integer (u, v), as in OpenCV. Invalid pixels (disparity not above the minimum, non-finite, or a
// depth outside the limits) become NaN points, so the cloud stays organized (index v*width + u).
//
// The per-pixel arithmetic is reproject_pixel() below: inline, plain C++, no library calls, marked
// STEREONAV_HD so cuda/'s disparity kernel runs the very same code (common/hd.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/common/hd.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::cloud {

struct ReprojectParams {
  float f_px = 0.f;         // rectified focal length (fx of the left rectified camera), pixels
  float cx_px = 0.f;        // rectified principal point of the left camera, pixels
  float cy_px = 0.f;
  float baseline_m = 0.f;   // distance between the rectified camera centres, metres (> 0)
  float min_disparity_px = 0.f;  // disparities <= this are invalid (>= 0; 0 rejects d == 0)
  float min_depth_m = 0.f;  // optical Z below this -> NaN
  float max_depth_m = std::numeric_limits<float>::infinity();  // optical Z above this -> NaN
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
  return k;
}

// Eq. 1-2 for one pixel: writes the point (or NaN x, y, z) and returns whether it is valid.
// Branch-free (selects, no early return) so the row loops vectorise; NaN disparities fail the
// comparisons and come out invalid.
STEREONAV_HD inline bool reproject_pixel(const ReprojectConstants& k, float u, float v, float d, float* x,
                                         float* y, float* z) {
  const float zz = k.fb / d;
  const bool ok = (d > k.min_d) & (zz >= k.min_z) & (zz <= k.max_z);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float s = zz * k.inv_f;
  *z = ok ? zz : nan;
  *x = ok ? (u - k.cx) * s : nan;
  *y = ok ? (v - k.cy) * s : nan;
  return ok;
}

// The first invalid field: f, B not positive and finite, min_disparity_px < 0, the depth limits
// not ordered (0 <= min <= max). reproject_disparity also refuses (kInvalidArgument) width/height 0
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
