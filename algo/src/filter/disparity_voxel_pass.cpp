// Disparity image -> voxels in one pass (see disparity_voxel_pass.h).
#include "stereonav/algo/filter/disparity_voxel_pass.h"

#include <algorithm>
#include <cmath>

#include "stereonav/algo/cloud/reproject_span.h"
#include "stereonav/algo/filter/voxel_block.h"

namespace stereonav::filter {
namespace {

constexpr std::size_t kBlock = VoxelGrid::Block::kSize;

// Optical-frame points of one block, filled row span by row span (a block spans rows, as the
// two-step path's blocks span the organized cloud's rows); `d` the span's disparities.
struct OpticalBlock {
  alignas(16) float x[kBlock], y[kBlock], z[kBlock];
  alignas(16) float d[kBlock];
  std::size_t n = 0;
};

// Every pixel in row-major order, reprojected (reproject_span: the two-step path's arithmetic)
// into blocks of kBlock points fed to the grid. `px(i, r)`: the disparity of column i, row r in
// pixels, as reproject.cpp reads it; `span(r, i0, n, out)` the same for n consecutive pixels (a
// loop the compiler vectorises).
template <typename Px, typename Span>
std::size_t feed_image(const cloud::ReprojectConstants& k, std::uint32_t width, std::uint32_t height, Px px, Span span,
                       detail::BlockFeeder& feed) {
  OpticalBlock b;
  std::size_t valid = 0;
  const std::uint32_t radius = k.jump_radius;
  const bool jump = k.max_jump > 0.f;
  for (std::uint32_t r = 0; r < height; ++r) {
    const std::uint32_t up = r >= radius ? r - radius : r, down = r + radius < height ? r + radius : r;
    for (std::uint32_t i0 = 0; i0 < width;) {
      const std::uint32_t n = static_cast<std::uint32_t>(std::min<std::size_t>(kBlock - b.n, width - i0));
      if (!jump) {
        span(r, i0, n, b.d);
      } else {
        for (std::uint32_t j = 0; j < n; ++j) {
          const std::uint32_t i = i0 + j;
          const std::uint32_t l = i >= radius ? i - radius : i, rt = i + radius < width ? i + radius : i;
          b.d[j] = cloud::continuous_disparity(k, px(i, r), px(l, r), px(rt, r), px(i, up), px(i, down));
        }
      }
      valid += cloud::reproject_span(k, static_cast<float>(r), i0, b.d, n, b.x + b.n, b.y + b.n, b.z + b.n);
      b.n += n;
      i0 += n;
      if (b.n == kBlock) {
        feed.add(b.x, b.y, b.z, b.n);
        b.n = 0;
      }
    }
  }
  if (b.n != 0) feed.add(b.x, b.y, b.z, b.n);
  return valid;
}

template <typename T>
std::size_t feed_fixed(const cloud::ReprojectConstants& k, const DisparityImage& d, detail::BlockFeeder& feed) {
  const T* p = static_cast<const T*>(d.data);
  const std::size_t stride = d.stride;
  const float inv_scale = 1.f / d.scale;
  return feed_image(
      k, d.width, d.height,
      [=](std::uint32_t i, std::uint32_t r) { return static_cast<float>(p[r * stride + i]) * inv_scale; },
      [=](std::uint32_t r, std::uint32_t i0, std::uint32_t n, float* dst) {
        const T* row = p + r * stride + i0;
        for (std::uint32_t j = 0; j < n; ++j) dst[j] = static_cast<float>(row[j]) * inv_scale;
      },
      feed);
}

bool usable(const DisparityImage& d) {
  if (d.data == nullptr || d.width == 0 || d.height == 0 || d.stride < d.width) return false;
  if (static_cast<std::size_t>(d.width) * d.height > VoxelGrid::kMaxFramePoints) return false;
  return d.type == DisparityType::kFloat32 || (std::isfinite(d.scale) && d.scale > 0.f);
}

}  // namespace

Status disparity_to_voxels(const DisparityImage& d, const cloud::ReprojectParams& reproject,
                           const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c, VoxelGrid& grid,
                           cloud::PointCloud& out, FilterStats& fs, VoxelStats& vs, cloud::ReprojectStats* rs) {
  fs = FilterStats{};
  vs = VoxelStats{};
  if (rs != nullptr) *rs = cloud::ReprojectStats{};
  out.clear();
  if (validate(c) || validate(reproject) || !usable(d)) return Status::kInvalidArgument;
  const cloud::ReprojectConstants k = cloud::make_reproject_constants(reproject);
  detail::BlockFeeder feed(sensor_to_robot, c, grid);
  std::size_t valid = 0;
  switch (d.type) {
    case DisparityType::kFloat32: {
      const float* p = static_cast<const float*>(d.data);
      const std::size_t stride = d.stride;
      valid = feed_image(
          k, d.width, d.height, [=](std::uint32_t i, std::uint32_t r) { return p[r * stride + i]; },
          [=](std::uint32_t r, std::uint32_t i0, std::uint32_t n, float* dst) {
            const float* row = p + r * stride + i0;
            for (std::uint32_t j = 0; j < n; ++j) dst[j] = row[j];
          },
          feed);
      break;
    }
    case DisparityType::kInt16: valid = feed_fixed<std::int16_t>(k, d, feed); break;
    case DisparityType::kUint16: valid = feed_fixed<std::uint16_t>(k, d, feed); break;
  }
  const std::size_t pixels = static_cast<std::size_t>(d.width) * d.height;
  if (rs != nullptr) *rs = cloud::ReprojectStats{pixels, valid};
  return feed.finish(pixels, out, fs, vs);
}

}  // namespace stereonav::filter
