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
void DistanceTransform::lower_envelope_row(float* row, int n, DistanceTo metric, bool border_blocked, float cap2) {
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
  const float outside = border_blocked ? 0.0f : kInf;  // the virtual cells at -1 and n
  if (metric == DistanceTo::kCellCentres) {
    add(-1.0f, outside);
    for (int q = 0; q < n; ++q) add(static_cast<float>(q), row[q]);
    add(static_cast<float>(n), outside);
    for (int q = 0; q < n; ++q) f[q] = row[q];
  } else {
    // Offsets |d| >= 1 cost (|d| - 1/2)^2: parabolas with vertices half a cell towards the query on
    // either side. A vertex at k + 1/2 serves both cell k (queries right of it) and cell k + 1
    // (queries left of it), so it carries the smaller of the two. Applying a vertex to the "wrong"
    // side only overestimates, so the envelope's minimum stays exact; d = 0 is row[i] itself.
    for (int k = -1; k < n; ++k) {
      const float a = k >= 0 ? row[k] : outside;
      const float b = k + 1 < n ? row[k + 1] : outside;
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
      out->capacity() < g.cell_count()) {
    return Status::kInvalidArgument;
  }
  if (out->set_geometry(g) != Status::kOk) return Status::kInvalidArgument;
  const int w = g.width, h = g.height;
  float* col = column_.data();
  float* o = out->data();
  const float start = border_blocked ? 0.0f : kInf;  // the virtual rows at -1 and h
  // Vertical pass, upward in j: distance (cells) to the nearest blocked cell at or below.
  for (int i = 0; i < w; ++i) col[i] = start;
  for (int j = 0; j < h; ++j) {
    const std::uint8_t* b = blocked + static_cast<std::size_t>(j) * w;
    float* r = o + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      col[i] = b[i] != 0 ? 0.0f : col[i] + 1.0f;
      r[i] = col[i];
    }
  }
  // Downward in j: nearest blocked at or above, then the metric's per-axis cost of the minimum.
  for (int i = 0; i < w; ++i) col[i] = start;
  for (int j = h - 1; j >= 0; --j) {
    const std::uint8_t* b = blocked + static_cast<std::size_t>(j) * w;
    float* r = o + static_cast<std::size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      col[i] = b[i] != 0 ? 0.0f : col[i] + 1.0f;
      const float d = r[i] < col[i] ? r[i] : col[i];
      const float c = metric == DistanceTo::kCellCentres ? d * d : square_axis_cost(d);
      r[i] = d >= 1e9f ? kInf : c;
    }
  }
    const float cap2 = cap_cells > 0.0f ? cap_cells * cap_cells : kInf;
  for (int j = 0; j < h; ++j) lower_envelope_row(o + static_cast<std::size_t>(j) * w, w, metric, border_blocked, cap2);
  return Status::kOk;
}

}  // namespace stereonav::plan
