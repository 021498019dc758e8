// Exact planar distances between points, segments and axis-aligned boxes (grid cells), shared by
// the costmap's segment checks and the waypoint tracker.
#pragma once

#include <cmath>

namespace stereonav::plan::geometry2d {

// Exact distance from point (px,py) to the axis-aligned box [x0,x1] x [y0,y1] (0 inside).
inline float point_box_distance(float px, float py, float x0, float y0, float x1, float y1) {
  const float dx = px < x0 ? x0 - px : (px > x1 ? px - x1 : 0.0f);
  const float dy = py < y0 ? y0 - py : (py > y1 ? py - y1 : 0.0f);
  return std::sqrt(dx * dx + dy * dy);
}

inline float point_segment_distance(float px, float py, float ax, float ay, float bx, float by) {
  const float vx = bx - ax, vy = by - ay;
  const float l2 = vx * vx + vy * vy;
  float t = l2 > 0.0f ? ((px - ax) * vx + (py - ay) * vy) / l2 : 0.0f;
  t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
  const float dx = px - (ax + t * vx), dy = py - (ay + t * vy);
  return std::sqrt(dx * dx + dy * dy);
}

// Slab test: does the segment a-b touch the box?
inline bool segment_hits_box(float ax, float ay, float bx, float by, float x0, float y0, float x1, float y1) {
  float t0 = 0.0f, t1 = 1.0f;
  const float d[2] = {bx - ax, by - ay}, a[2] = {ax, ay}, lo[2] = {x0, y0}, hi[2] = {x1, y1};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0.0f) {
      if (a[k] < lo[k] || a[k] > hi[k]) return false;
      continue;
    }
    float ta = (lo[k] - a[k]) / d[k], tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) {
      const float t = ta;
      ta = tb;
      tb = t;
    }
    t0 = ta > t0 ? ta : t0;
    t1 = tb < t1 ? tb : t1;
    if (t0 > t1) return false;
  }
  return true;
}

// Segment-to-box distance: 0 when they touch, else attained at a feature vertex.
inline float segment_box_distance(float ax, float ay, float bx, float by, float x0, float y0, float x1, float y1) {
  if (segment_hits_box(ax, ay, bx, by, x0, y0, x1, y1)) return 0.0f;
  float d = point_box_distance(ax, ay, x0, y0, x1, y1);
  const float e = point_box_distance(bx, by, x0, y0, x1, y1);
  d = e < d ? e : d;
  const float cx[4] = {x0, x1, x0, x1}, cy[4] = {y0, y0, y1, y1};
  for (int k = 0; k < 4; ++k) {
    const float c = point_segment_distance(cx[k], cy[k], ax, ay, bx, by);
    d = c < d ? c : d;
  }
  return d;
}

}  // namespace stereonav::plan::geometry2d
