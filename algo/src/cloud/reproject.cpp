// Eq. 1-2 over whole disparity images, one row at a time (see reproject.h).
#include "stereonav/algo/cloud/reproject.h"

#include <cmath>

#include "stereonav/algo/cloud/reproject_span.h"

namespace stereonav::cloud {
namespace {

bool positive_finite(float v) { return std::isfinite(v) && v > 0.f; }

Status check(const ReprojectParams& p, std::size_t stride, std::uint32_t width, std::uint32_t height,
             PointCloud& out) {
  if (validate(p) || width == 0 || height == 0 || stride < width) return Status::kInvalidArgument;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  return out.resize(n, width, height);
}

// The whole image; `px(i, r)` gives the disparity of column i, row r in pixels. With the
// discontinuity test each pixel first meets its neighbours jump_radius_px away (clamped: at the
// border the pixel itself). Each row goes in spans of kSpan pixels: their disparities into a
// buffer on the stack, then eq. 1-2 in SIMD (reproject_span.h).
template <typename Px>
std::size_t reproject_image(const ReprojectConstants& k, std::uint32_t width, std::uint32_t height, Px px,
                            PointCloud& out) {
  constexpr std::uint32_t kSpan = 256;
  alignas(16) float d[kSpan];
  const std::uint32_t radius = k.jump_radius;
  const bool jump = k.max_jump > 0.f;
  std::size_t valid = 0;
  for (std::uint32_t r = 0; r < height; ++r) {
    const std::size_t o = static_cast<std::size_t>(r) * width;
    const std::uint32_t up = r >= radius ? r - radius : r, down = r + radius < height ? r + radius : r;
    for (std::uint32_t i0 = 0; i0 < width; i0 += kSpan) {
      const std::uint32_t n = width - i0 < kSpan ? width - i0 : kSpan;
      if (!jump) {
        for (std::uint32_t j = 0; j < n; ++j) d[j] = px(i0 + j, r);
      } else {
        for (std::uint32_t j = 0; j < n; ++j) {
          const std::uint32_t i = i0 + j;
          const std::uint32_t l = i >= radius ? i - radius : i, rt = i + radius < width ? i + radius : i;
          d[j] = continuous_disparity(k, px(i, r), px(l, r), px(rt, r), px(i, up), px(i, down));
        }
      }
      valid += reproject_span(k, static_cast<float>(r), i0, d, n, out.x() + o + i0, out.y() + o + i0, out.z() + o + i0);
    }
  }
  return valid;
}

template <typename T>
Status reproject_any(const T* disparity, std::size_t stride, std::uint32_t width, std::uint32_t height, float scale,
                     const ReprojectParams& params, PointCloud& out, ReprojectStats* stats) {
  if (!positive_finite(scale) || disparity == nullptr) return Status::kInvalidArgument;
  const Status s = check(params, stride, width, height, out);
  if (s != Status::kOk) return s;
  const float inv_scale = 1.f / scale;
  const std::size_t valid = reproject_image(
      make_reproject_constants(params), width, height,
      [=](std::uint32_t i, std::uint32_t r) { return static_cast<float>(disparity[r * stride + i]) * inv_scale; }, out);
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
  if (!(p.filter.sigma_d_px >= 0.f) || !std::isfinite(p.filter.sigma_d_px)) return "sigma_d_px";
  if (!(p.filter.max_sigma_z_m > 0.f)) return "max_sigma_z_m";
  if (!(p.filter.max_jump_px >= 0.f) || !std::isfinite(p.filter.max_jump_px)) return "max_jump_px";
  if (!(p.filter.max_jump_ratio >= 0.f) || !std::isfinite(p.filter.max_jump_ratio)) return "max_jump_ratio";
  if (p.filter.jump_radius_px < 1 || p.filter.jump_radius_px > 8) return "jump_radius_px";
  return nullptr;
}

float usable_max_depth_m(const ReprojectParams& p) {
  if (!(p.filter.sigma_d_px > 0.f)) return p.max_depth_m;
  const float z = std::sqrt(p.filter.max_sigma_z_m * p.f_px * p.baseline_m / p.filter.sigma_d_px);
  return z < p.max_depth_m ? z : p.max_depth_m;
}

Status reproject_disparity(const float* disparity, std::size_t stride, std::uint32_t width, std::uint32_t height,
                           const ReprojectParams& params, PointCloud& out, ReprojectStats* stats) {
  if (disparity == nullptr) return Status::kInvalidArgument;
  const Status s = check(params, stride, width, height, out);
  if (s != Status::kOk) return s;
  const std::size_t valid =
      reproject_image(make_reproject_constants(params), width, height,
                      [=](std::uint32_t i, std::uint32_t r) { return disparity[r * stride + i]; }, out);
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
