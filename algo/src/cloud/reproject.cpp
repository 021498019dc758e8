// Eq. 1-2 over whole disparity images, one row at a time (see reproject.h).
#include "stereonav/algo/cloud/reproject.h"

#include <cmath>

namespace stereonav::cloud {
namespace {

bool positive_finite(float v) { return std::isfinite(v) && v > 0.f; }

Status check(const ReprojectParams& p, std::size_t stride, std::uint32_t width, std::uint32_t height,
             PointCloud& out) {
  if (validate(p) || width == 0 || height == 0 || stride < width) return Status::kInvalidArgument;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  return out.resize(n, width, height);
}

// One row: `to_px(i)` gives the disparity of column i in pixels. Counting valid points with an
// integer add keeps the loop free of branches.
template <typename Row>
std::size_t reproject_row(const ReprojectConstants& k, float v, std::uint32_t width, Row to_px, float* x,
                          float* y, float* z) {
  std::size_t valid = 0;
  for (std::uint32_t i = 0; i < width; ++i) {
    valid += reproject_pixel(k, static_cast<float>(i), v, to_px(i), x + i, y + i, z + i) ? 1u : 0u;
  }
  return valid;
}

template <typename T>
Status reproject_any(const T* disparity, std::size_t stride, std::uint32_t width, std::uint32_t height, float scale,
                     const ReprojectParams& params, PointCloud& out, ReprojectStats* stats) {
  if (!positive_finite(scale) || disparity == nullptr) return Status::kInvalidArgument;
  const Status s = check(params, stride, width, height, out);
  if (s != Status::kOk) return s;
  const ReprojectConstants k = make_reproject_constants(params);
  const float inv_scale = 1.f / scale;
  std::size_t valid = 0;
  for (std::uint32_t r = 0; r < height; ++r) {
    const T* row = disparity + r * stride;
    const std::size_t o = static_cast<std::size_t>(r) * width;
    valid += reproject_row(
        k, static_cast<float>(r), width, [row, inv_scale](std::uint32_t i) { return static_cast<float>(row[i]) * inv_scale; },
        out.x() + o, out.y() + o, out.z() + o);
  }
  if (stats != nullptr) *stats = ReprojectStats{static_cast<std::size_t>(width) * height, valid};
  return Status::kOk;
}

}  // namespace

ConfigError validate(const ReprojectParams& p) {
  if (!positive_finite(p.f_px)) return "f_px";
  if (!positive_finite(p.baseline_m)) return "baseline_m";
  if (!std::isfinite(p.cx_px)) return "cx_px";
  if (!std::isfinite(p.cy_px)) return "cy_px";
  if (!(p.min_disparity_px >= 0.f) || !std::isfinite(p.min_disparity_px)) return "min_disparity_px";
  if (!(p.min_depth_m >= 0.f)) return "min_depth_m";
  if (!(p.max_depth_m >= p.min_depth_m)) return "max_depth_m";
  return nullptr;
}

Status reproject_disparity(const float* disparity, std::size_t stride, std::uint32_t width, std::uint32_t height,
                           const ReprojectParams& params, PointCloud& out, ReprojectStats* stats) {
  if (disparity == nullptr) return Status::kInvalidArgument;
  const Status s = check(params, stride, width, height, out);
  if (s != Status::kOk) return s;
  const ReprojectConstants k = make_reproject_constants(params);
  std::size_t valid = 0;
  for (std::uint32_t r = 0; r < height; ++r) {
    const float* row = disparity + r * stride;
    const std::size_t o = static_cast<std::size_t>(r) * width;
    valid += reproject_row(k, static_cast<float>(r), width, [row](std::uint32_t i) { return row[i]; }, out.x() + o,
                           out.y() + o, out.z() + o);
  }
  if (stats != nullptr) *stats = ReprojectStats{static_cast<std::size_t>(width) * height, valid};
  return Status::kOk;
}

Status reproject_disparity(const std::int16_t* disparity, std::size_t stride, std::uint32_t width,
                           std::uint32_t height, float scale, const ReprojectParams& params, PointCloud& out,
                           ReprojectStats* stats) {
  return reproject_any(disparity, stride, width, height, scale, params, out, stats);
}

Status reproject_disparity(const std::uint16_t* disparity, std::size_t stride, std::uint32_t width,
                           std::uint32_t height, float scale, const ReprojectParams& params, PointCloud& out,
                           ReprojectStats* stats) {
  return reproject_any(disparity, stride, width, height, scale, params, out, stats);
}

}  // namespace stereonav::cloud
