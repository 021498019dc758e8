#include "stereonav/algo/filter/point_filter.h"

#include <limits>

namespace stereonav::filter {

ConfigError validate(const FilterConfig& c) {
  if (!(c.min_range_m >= 0.0f)) return "min_range_m";
  if (!(c.max_range_m > c.min_range_m) || !(c.max_range_m < 1.0e6f)) return "max_range_m";
  if (c.passthrough) {
    if (!(c.ceiling_m > 0.0f) || !(c.ceiling_m < 1.0e3f)) return "ceiling_m";
    if (!(c.floor_tolerance_m >= 0.0f) || !(c.floor_tolerance_m < 1.0e3f)) return "floor_tolerance_m";
  }
  return nullptr;
}

PointFilterKernel PointFilterKernel::make(const cloud::RigidTransform& T, const FilterConfig& c) {
  PointFilterKernel k{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.r[i * 3 + j] = T.R(i, j);
    k.t[i] = T.t(i);
  }
  k.min_r2 = c.min_range_m * c.min_range_m;
  k.max_r2 = c.max_range_m * c.max_range_m;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  k.z_min = c.passthrough ? -c.floor_tolerance_m : -kInf;
  k.z_max = c.passthrough ? c.ceiling_m : kInf;
  return k;
}

Status filter_points(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, const FilterConfig& c,
                     cloud::PointCloud& out, FilterStats& stats) {
  stats = FilterStats{};
  out.clear();
  if (validate(c)) return Status::kInvalidArgument;
  const PointFilterKernel k = PointFilterKernel::make(sensor_to_robot, c);
  stats.points_in = in.size;
  Status status = Status::kOk;
  for (std::size_t i = 0; i < in.size; ++i) {
    if (!k.valid(in.x[i], in.y[i], in.z[i])) continue;
    ++stats.points_valid;
    float x, y, z;
    k.to_robot(in.x[i], in.y[i], in.z[i], x, y, z);
    if (!k.in_band(z)) continue;
    ++stats.points_kept;
    if (out.push_back(x, y, z) != Status::kOk) status = Status::kCapacityExceeded;
  }
  return status;
}

}  // namespace stereonav::filter
