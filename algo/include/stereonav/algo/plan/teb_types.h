// Plain data shared by the TEB planner's parts: band poses, local path points, angle wrapping,
// interpolation and clearance-field sampling (bilinear value, central-difference gradient, in
// map-frame metres).
#pragma once

#include <cmath>
#include <cstddef>

#include "stereonav/algo/common/angle.h"
#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/map/grid.h"

namespace stereonav::plan {

// A band pose is a Pose2d (map frame). Headings are kept continuous along the band (not wrapped),
// so a turn in place of more than π is representable; differences are wrapped where compared.

// A point of the local path window with its arc length from the window's start (metres).
struct TebPathPoint {
  double x_m = 0.0;
  double y_m = 0.0;
  double s_m = 0.0;
};

inline double wrap_angle(double a) {
  if (a > kPi || a <= -kPi) a = std::remainder(a, 2.0 * kPi);
  return a;
}

inline double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

// The pose a fraction f of the way from a to b (heading the short way round).
inline Pose2d lerp(const Pose2d& a, const Pose2d& b, double f) {
  Pose2d p;
  p.x_m = a.x_m + f * (b.x_m - a.x_m);
  p.y_m = a.y_m + f * (b.y_m - a.y_m);
  p.yaw_rad = a.yaw_rad + f * wrap_angle(b.yaw_rad - a.yaw_rad);
  return p;
}

// Clearance (metres) from a distance field, sampled in the map frame.
class ClearanceField {
 public:
  explicit ClearanceField(const map::Grid<float>& g) : g_(g), h_m_(g.geometry().resolution_m) {}

  // Outside the grid nothing is known: the obstacle cost ignores it, the feasibility check
  // counts it as a collision.
  bool inside(double x, double y) const {
    float gx, gy;
    g_.geometry().world_to_grid(static_cast<float>(x), static_cast<float>(y), &gx, &gy);
    return gx >= 0.0f && gy >= 0.0f && gx < static_cast<float>(g_.width()) && gy < static_cast<float>(g_.height());
  }
  double at(double x, double y) const {
    float gx, gy;
    g_.geometry().world_to_grid(static_cast<float>(x), static_cast<float>(y), &gx, &gy);
    return static_cast<double>(map::sample_bilinear(g_, gx, gy));
  }
  // Central differences one cell apart: the bilinear field is only piecewise smooth, so a wider
  // stencil gives the solver a steadier direction than the cell-local slope.
  void gradient(double x, double y, double* gx, double* gy) const {
    const double h = static_cast<double>(h_m_);
    *gx = (at(x + h, y) - at(x - h, y)) / (2.0 * h);
    *gy = (at(x, y + h) - at(x, y - h)) / (2.0 * h);
  }
  double resolution_m() const { return static_cast<double>(h_m_); }

 private:
  const map::Grid<float>& g_;
  float h_m_;
};

}  // namespace stereonav::plan
