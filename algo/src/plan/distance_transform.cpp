// Separable exact EDT: a vertical pass (nearest blocked cell per column, two sweeps over rows so it
// runs row-major and vectorises), then a lower envelope of parabolas along each row.
#include "stereonav/algo/plan/distance_transform.h"

#include <algorithm>

namespace stereonav::plan {
namespace {

constexpr float kInf = DistanceTransform::kInfinity;

// Per-axis cost of an axis offset d (cells) for the square metric: ((|d| - 1/2)+)^2.
inline float square_axis_cost(float d) {
  const float e = d - 0.5f;
  return d <= 0.0f ? 0.0f : e * e;
}

}  // namespace

void DistanceTransform::reserve_at_init(int max_width, int max_height) {
  max_width_ = max_width;
  max_height_ = max_height;
  const std::size_t w = static_cast<std::size_t>(max_width > 0 ? max_width : 0);
  column_.reserve_at_init(w);
  column_.resize(w);
  f_.reserve_at_init(w);
  f_.resize(w);
  vertex_.reserve_at_init(w + 2);
  vertex_.resize(w + 2);
  value_.reserve_at_init(w + 2);
  value_.resize(w + 2);
  bound_.reserve_at_init(w + 3);
  bound_.resize(w + 3);
}

// row[i] holds the vertical term G(i) (cells^2, kInf when the column has no blocked cell). Replaces
// it with min_q G(q) + h(i - q), h the metric's per-axis cost.
void DistanceTransform::lower_envelope_row(float* row, int n, DistanceTo metric, float outside_lo, float outside_hi,
                                           float cap2) {
  float* v = vertex_.data();
  float* val = value_.data();
  float* z = bound_.data();
  int m = 0;  // parabolas in the envelope
  // A parabola whose height is already at the cap cannot bring any cell below it.
  auto add = [&](float pos, float height) {
    if (!(height < cap2)) return;
    while (m > 0) {
      const float s = ((height + pos * pos) - (val[m - 1] + v[m - 1] * v[m - 1])) / (2.0f * (pos - v[m - 1]));
      if (s > z[m - 1]) {
        v[m] = pos;
        val[m] = height;
        z[m] = s;
        ++m;
        return;
      }
      --m;
    }
    v[0] = pos;
    val[0] = height;
    z[0] = -kInf;
    m = 1;
  };

  float* f = f_.data();
  if (metric == DistanceTo::kCellCentres) {
    add(-1.0f, outside_lo);
    for (int q = 0; q < n; ++q) add(static_cast<float>(q), row[q]);
    add(static_cast<float>(n), outside_hi);
    for (int q = 0; q < n; ++q) f[q] = row[q];
  } else {
    // Offsets |d| >= 1 cost (|d| - 1/2)^2: parabolas with vertices half a cell towards the query on
    // either side. A vertex at k + 1/2 serves both cell k (queries right of it) and cell k + 1
    // (queries left of it), so it carries the smaller of the two. Applying a vertex to the "wrong"
    // side only overestimates, so the envelope's minimum stays exact; d = 0 is row[i] itself.
    for (int k = -1; k < n; ++k) {
      const float a = k >= 0 ? row[k] : outside_lo;
      const float b = k + 1 < n ? row[k + 1] : outside_hi;
      add(static_cast<float>(k) + 0.5f, a < b ? a : b);
    }
    for (int q = 0; q < n; ++q) f[q] = row[q];
  }
  if (m == 0) {  // nothing within the cap on this row's reach
    for (int i = 0; i < n; ++i) row[i] = f[i] < cap2 ? f[i] : cap2;
    return;
  }
  z[m] = kInf;
  int k = 0;
  for (int i = 0; i < n; ++i) {
    const float x = static_cast<float>(i);
    while (z[k + 1] < x) ++k;
    const float d = x - v[k];
    float e = d * d + val[k];
    e = e < f[i] ? e : f[i];
    row[i] = e < cap2 ? e : cap2;
  }
}

Status DistanceTransform::squared(const std::uint8_t* blocked, const map::GridGeometry& g, DistanceTo metric,
                                  bool border_blocked, map::Grid<float>* out, float cap_cells) {
  if (!g.valid() || g.width > max_width_ || g.height > max_height_ || out == nullptr ||
      out->capacity() < g.cell_count() || out->set_geometry(g) != Status::kOk) {
    return Status::kInvalidArgument;
  }
  return squared_window(blocked, g, Window{0, 0, g.width, g.height}, metric, border_blocked, out->data(),
                        out->capacity(), cap_cells);
}

Status DistanceTransform::squared_window(const std::uint8_t* blocked, const map::GridGeometry& g, Window win,
                                         DistanceTo metric, bool border_blocked, float* o, std::size_t out_capacity,
                                         float cap_cells) {
  if (!g.valid() || g.width > max_width_ || g.height > max_height_ || o == nullptr || win.i0 < 0 || win.j0 < 0 ||
      win.i1 > g.width || win.j1 > g.height || win.i0 >= win.i1 || win.j0 >= win.j1 ||
      out_capacity < static_cast<std::size_t>(win.width()) * static_cast<std::size_t>(win.height())) {
    return Status::kInvalidArgument;
  }
  const int w = win.width(), h = win.height();
  const std::size_t stride = static_cast<std::size_t>(g.width);
  const std::uint8_t* base = blocked + static_cast<std::size_t>(win.j0) * stride + static_cast<std::size_t>(win.i0);
  float* col = column_.data();
  // The virtual cells beyond each edge: blocked past the map's own edge when border_blocked, open
  // past a window edge inside the map.
  auto beyond = [&](bool map_edge) { return map_edge && border_blocked ? 0.0f : kInf; };
  const float below = beyond(win.j0 == 0), above = beyond(win.j1 == g.height);
  const float left = beyond(win.i0 == 0), right = beyond(win.i1 == g.width);
  // Vertical pass, upward in j: distance (cells) to the nearest blocked cell at or below.
  for (int i = 0; i < w; ++i) col[i] = below;
  for (int j = 0; j < h; ++j) {
    const std::uint8_t* b = base + static_cast<std::size_t>(j) * stride;
    float* r = o + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      col[i] = b[i] != 0 ? 0.0f : col[i] + 1.0f;
      r[i] = col[i];
    }
  }
  // Downward in j: nearest blocked at or above, then the metric's per-axis cost of the minimum.
  for (int i = 0; i < w; ++i) col[i] = above;
  for (int j = h - 1; j >= 0; --j) {
    const std::uint8_t* b = base + static_cast<std::size_t>(j) * stride;
    float* r = o + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      col[i] = b[i] != 0 ? 0.0f : col[i] + 1.0f;
      const float d = r[i] < col[i] ? r[i] : col[i];
      const float c = metric == DistanceTo::kCellCentres ? d * d : square_axis_cost(d);
      r[i] = d >= 1e9f ? kInf : c;
    }
  }
  const float cap2 = cap_cells > 0.0f ? cap_cells * cap_cells : kInf;
  for (int j = 0; j < h; ++j) lower_envelope_row(o + static_cast<std::size_t>(j) * w, w, metric, left, right, cap2);
  return Status::kOk;
}

}  // namespace stereonav::plan
