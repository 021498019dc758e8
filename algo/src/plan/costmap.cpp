// Costmap build: blocked mask -> exact square-metric distance -> clearance (m) and cost per cell.
#include "stereonav/algo/plan/costmap.h"

#include <cmath>

#include "stereonav/algo/plan/geometry2d.h"

namespace stereonav::plan {
namespace {

constexpr std::size_t kCostTableSize = 1u << 16;  // entries: squared distances up to 16384 cells^2

inline bool finite_nonneg(float v) { return std::isfinite(v) && v >= 0.0f; }

// One row's cell classes (blocked 0/1, +1 when unknown) into cls, what changed into diff; non-zero
// when anything did. Branch-free and unaliased, so it vectorises.
std::uint8_t classify_row(const std::uint8_t* __restrict blocked, const map::CellState* __restrict states,
                          std::uint8_t* __restrict cls, std::uint8_t* __restrict diff, int n) {
  std::uint8_t any = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint8_t unknown = static_cast<std::uint8_t>(states[i] == map::CellState::kUnknown);
    const std::uint8_t v = static_cast<std::uint8_t>(blocked[i] + (blocked[i] & unknown));
    const std::uint8_t d = static_cast<std::uint8_t>(v ^ cls[i]);
    diff[i] = d;
    any = static_cast<std::uint8_t>(any | d);
    cls[i] = v;
  }
  return any;
}

}  // namespace

ConfigError validate(const InflationConfig& c) {
  if (!finite_nonneg(c.robot_radius_m) || c.robot_radius_m > 10.0f) return "robot_radius_m";
  if (!finite_nonneg(c.drift_margin_m) || c.drift_margin_m > 10.0f) return "drift_margin_m";
  if (!finite_nonneg(c.min_passage_width_m) || c.min_passage_width_m > 20.0f) return "min_passage_width_m";
  if (!finite_nonneg(c.inflation_m) || c.inflation_m > 20.0f) return "inflation_m";
  if (!finite_nonneg(c.cost_decay_per_m) || c.cost_decay_per_m > 1000.0f) return "cost_decay_per_m";
  if (!finite_nonneg(c.unknown_shadow_m) || c.unknown_shadow_m > 10.0f) return "unknown_shadow_m";
  return nullptr;
}

void Costmap::reserve_at_init(int max_width, int max_height) {
  map::GridGeometry g;
  g.width = max_width;
  g.height = max_height;
  edt_.reserve_at_init(max_width, max_height);
  blocked_.reserve_at_init(g.cell_count());
  class_.reserve_at_init(g.cell_count());
  row_diff_.reserve_at_init(static_cast<std::size_t>(max_width > 0 ? max_width : 0));
  row_diff_.resize(row_diff_.capacity());
  scratch_.reserve_at_init(g.cell_count());
  scratch_.resize(g.cell_count());
  clearance_.reserve_at_init(g);
  cost_.reserve_at_init(g);
  cost_by_quarter_d2_.reserve_at_init(kCostTableSize);
  cost_by_quarter_d2_.resize(kCostTableSize);
  clearance_.clear_geometry();
  cost_.clear_geometry();
}

bool Costmap::same_inputs(const map::GridGeometry& g, const InflationConfig& c) const {
  const map::GridGeometry& o = cost_.geometry();
  const InflationConfig& p = config_;
  return o.width == g.width && o.height == g.height && o.resolution_m == g.resolution_m &&
         o.origin_x_m == g.origin_x_m && o.origin_y_m == g.origin_y_m && o.origin_yaw_rad == g.origin_yaw_rad &&
         p.robot_radius_m == c.robot_radius_m && p.drift_margin_m == c.drift_margin_m &&
         p.min_passage_width_m == c.min_passage_width_m && p.inflation_m == c.inflation_m &&
         p.cost_decay_per_m == c.cost_decay_per_m && p.allow_unknown == c.allow_unknown &&
         p.unknown_shadow_m == c.unknown_shadow_m;
}

Status Costmap::build(const map::StateGrid& states, const InflationConfig& c, const Point2* robot,
                      const std::uint8_t* stale) {
  const map::GridGeometry& g = states.geometry();
  if (validate(c) || !g.valid() || g.cell_count() > blocked_.capacity() ||
      g.cell_count() > cost_.capacity()) {
    ++build_count_;
    incremental_ok_ = false;
    last_build_ = BuildInfo{};
    cost_.clear_geometry();
    clearance_.clear_geometry();
    return Status::kInvalidArgument;
  }
  const bool diff = incremental_ok_ && same_inputs(g, c);
  incremental_ok_ = false;  // until this build has completed
  config_ = c;
  const std::size_t n = g.cell_count();
  blocked_.resize(n);
  const map::CellState* s = states.data();
  std::uint8_t* b = blocked_.data();
  const bool unknown_blocks = !c.allow_unknown;
  for (std::size_t k = 0; k < n; ++k) {
    b[k] = static_cast<std::uint8_t>(s[k] == map::CellState::kOccupied ||
                                     (unknown_blocks && s[k] == map::CellState::kUnknown));
  }
  const float res = g.resolution_m;
  // Blocks the cells `pick` names, but for those under the robot (it stands there).
  float rx = 0.0f, ry = 0.0f;
  if (robot != nullptr) g.world_to_grid(robot->x_m, robot->y_m, &rx, &ry);
  const float r_cells = c.robot_radius_m / res, r2 = r_cells * r_cells;
  auto block_but_under_robot = [&](auto pick) {
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        const std::size_t k = g.index(i, j);
        if (b[k] != 0 || !pick(k)) continue;
        const float dx = static_cast<float>(i) + 0.5f - rx, dy = static_cast<float>(j) + 0.5f - ry;
        if (robot != nullptr && dx * dx + dy * dy <= r2) continue;
        b[k] = 1;
      }
    }
  };
  // Free space seen before an obstacle appeared beside it: its unseen sides may be there.
  if (stale != nullptr) block_but_under_robot([&](std::size_t k) { return stale[k] != 0; });
  if (c.allow_unknown && c.unknown_shadow_m > 0.0f) {
    // The occupied cells' distance field (only as far as the shadow), then the unknown cells within
    // the shadow join the blocked ones. (Into the scratch: the clearances stay the last build's.)
    const float shadow_cells = c.unknown_shadow_m / res;
    if (edt_.squared_window(b, g, DistanceTransform::Window{0, 0, g.width, g.height}, DistanceTo::kCellSquares,
                            false, scratch_.data(), scratch_.size(), shadow_cells + 1.0f) != Status::kOk) {
      ++build_count_;
      last_build_ = BuildInfo{};
      cost_.clear_geometry();
      clearance_.clear_geometry();
      return Status::kInvalidArgument;
    }
    const float* d2 = scratch_.data();
    const float limit2 = shadow_cells * shadow_cells + 1e-4f;
    block_but_under_robot([&](std::size_t k) { return s[k] == map::CellState::kUnknown && d2[k] <= limit2; });
  }
  const float lethal = c.lethal_radius_m(), reach = lethal + c.inflation_m;
  cap_m_ = reach + 0.5f;
  float cap_cells = cap_m_ / res;
  // The cost table covers every squared distance up to the cap (quarter cells^2).
  const float table_cap = std::sqrt(static_cast<float>(kCostTableSize - 1) * 0.25f);
  if (cap_cells > table_cap) {
    cap_cells = table_cap;
    cap_m_ = cap_cells * res;
  }
  set_cost_table(c, res);

  // The cells' classes, and where they differ from the last build's.
  class_.resize(n);
  std::uint8_t* cls = class_.data();
  DistanceTransform::Window changed{g.width, g.height, -1, -1};  // empty
  std::uint8_t* diff_row = row_diff_.data();
  for (int j = 0; j < g.height; ++j) {
    const std::size_t row = g.index(0, j);
    if (classify_row(b + row, s + row, cls + row, diff_row, g.width) == 0) continue;
    int lo = 0, hi = g.width - 1;
    while (diff_row[lo] == 0) ++lo;
    while (diff_row[hi] == 0) --hi;
    changed.i0 = lo < changed.i0 ? lo : changed.i0;
    changed.i1 = hi + 1 > changed.i1 ? hi + 1 : changed.i1;
    changed.j0 = j < changed.j0 ? j : changed.j0;
    changed.j1 = j + 1;
  }
  Status st;
  if (diff && changed.j1 < 0) {
    last_build_ = BuildInfo{Update::kUnchanged, 0};
    st = Status::kOk;
  } else {
    ++build_count_;
    // A window pays off while it and its margins are well under the map.
    const int margin = 2 * (static_cast<int>(std::ceil(cap_cells)) + 1);
    const std::size_t window_cells =
        diff ? static_cast<std::size_t>(changed.width() + 2 * margin) * static_cast<std::size_t>(changed.height() + 2 * margin)
             : n;
    st = diff && window_cells < n / 2 ? build_window(g, changed, unknown_blocks, cap_cells)
                                      : build_whole(g, unknown_blocks, cap_cells);
  }
  if (st != Status::kOk) {
    last_build_ = BuildInfo{};
    cost_.clear_geometry();
    clearance_.clear_geometry();
    return Status::kInvalidArgument;
  }
  incremental_ok_ = true;
  return Status::kOk;
}

void Costmap::set_cost_table(const InflationConfig& c, float res) {
  const float lethal = c.lethal_radius_m(), reach = lethal + c.inflation_m;
  if (table_lethal_ == lethal && table_reach_ == reach && table_decay_ == c.cost_decay_per_m && table_res_ == res) return;
  // Cost by squared distance: the square metric's squared distances are multiples of 1/4 cell^2.
  auto cost_at = [&](float d_m) -> std::uint8_t {
    if (d_m < lethal - kClearanceToleranceM) return cost::kLethal;
    if (d_m > reach) return cost::kFree;
    const float v = static_cast<float>(cost::kMaxInflated) * std::exp(-c.cost_decay_per_m * (d_m - lethal));
    return static_cast<std::uint8_t>(v < 1.0f ? 1.0f : v);
  };
  std::uint8_t* table = cost_by_quarter_d2_.data();
  for (std::size_t q = 0; q < kCostTableSize; ++q) {
    table[q] = cost_at(std::sqrt(0.25f * static_cast<float>(q)) * res);
  }
  table_lethal_ = lethal;
  table_reach_ = reach;
  table_decay_ = c.cost_decay_per_m;
  table_res_ = res;
}

namespace {

// One cell's cost from its squared distance (quarter-cell^2 table) and class.
inline std::uint8_t cell_cost(const std::uint8_t* table, float d2, std::uint8_t cls) {
  const std::uint8_t v = table[static_cast<std::size_t>(4.0f * d2 + 0.5f)];
  return cls == 0 ? v : (cls == 2 ? cost::kUnknown : cost::kObstacle);
}

}  // namespace

Status Costmap::build_whole(const map::GridGeometry& g, bool unknown_blocks, float cap_cells) {
  if (edt_.squared(blocked_.data(), g, DistanceTo::kCellSquares, unknown_blocks, &clearance_, cap_cells) !=
          Status::kOk ||
      cost_.set_geometry(g) != Status::kOk) {
    return Status::kInvalidArgument;
  }
  const std::size_t n = g.cell_count();
  const std::uint8_t* table = cost_by_quarter_d2_.data();
  const std::uint8_t* cls = class_.data();
  float* d = clearance_.data();
  std::uint8_t* out = cost_.data();
  for (std::size_t k = 0; k < n; ++k) out[k] = cell_cost(table, d[k], cls[k]);
  const float res = g.resolution_m;
  for (std::size_t k = 0; k < n; ++k) d[k] = std::sqrt(d[k]) * res;  // vectorises
  last_build_ = BuildInfo{Update::kFull, n};
  return Status::kOk;
}

Status Costmap::build_window(const map::GridGeometry& g, DistanceTransform::Window changed, bool unknown_blocks,
                             float cap_cells) {
  // A cell farther than the cap from every change keeps its distance; the cells within reach of a
  // change (`out`) see every blocked cell within the cap of them inside `in`.
  const int reach = static_cast<int>(std::ceil(cap_cells)) + 1;
  auto grow = [&](DistanceTransform::Window w) {
    w.i0 = w.i0 - reach < 0 ? 0 : w.i0 - reach;
    w.j0 = w.j0 - reach < 0 ? 0 : w.j0 - reach;
    w.i1 = w.i1 + reach > g.width ? g.width : w.i1 + reach;
    w.j1 = w.j1 + reach > g.height ? g.height : w.j1 + reach;
    return w;
  };
  const DistanceTransform::Window out = grow(changed), in = grow(out);
  if (edt_.squared_window(blocked_.data(), g, in, DistanceTo::kCellSquares, unknown_blocks, scratch_.data(),
                          scratch_.size(), cap_cells) != Status::kOk) {
    return Status::kInvalidArgument;
  }
  const std::uint8_t* table = cost_by_quarter_d2_.data();
  const std::uint8_t* cls = class_.data();
  float* d = clearance_.data();
  std::uint8_t* cost = cost_.data();
  const float res = g.resolution_m;
  const int in_w = in.width();
  for (int j = out.j0; j < out.j1; ++j) {
    const float* src = scratch_.data() + static_cast<std::size_t>(j - in.j0) * in_w + (out.i0 - in.i0);
    const std::size_t row = g.index(out.i0, j);
    for (int i = 0; i < out.width(); ++i) {
      const std::size_t k = row + static_cast<std::size_t>(i);
      cost[k] = cell_cost(table, src[i], cls[k]);
      d[k] = std::sqrt(src[i]) * res;
    }
  }
  last_build_ = BuildInfo{Update::kWindow, static_cast<std::size_t>(out.width()) * static_cast<std::size_t>(out.height())};
  return Status::kOk;
}

float Costmap::segment_clearance_m(float x0, float y0, float x1, float y1, float search_m) const {
  const map::GridGeometry& g = cost_.geometry();
  if (!g.valid()) return 0.0f;
  float best = search_m;
  const bool outside_blocks = !config_.allow_unknown;
  // Work in grid coordinates (cells); convert back at the end.
  float ax, ay, bx, by;
  g.world_to_grid(x0, y0, &ax, &ay);
  g.world_to_grid(x1, y1, &bx, &by);
  const float res = g.resolution_m;
  const float search_c = best / res;
  float best_c = search_c;
  if (outside_blocks) {
    // Distance to the map's outside is concave along a segment inside it: the minimum is at an end.
    auto edge = [&](float px, float py) {
      float e = px;
      e = g.width - px < e ? g.width - px : e;
      e = py < e ? py : e;
      e = g.height - py < e ? g.height - py : e;
      return e < 0.0f ? 0.0f : e;
    };
    const float ea = edge(ax, ay), eb = edge(bx, by);
    best_c = ea < best_c ? ea : best_c;
    best_c = eb < best_c ? eb : best_c;
  }
  // Chunks of <= 2 cells: the clearance field bounds each chunk's distance from below (the field is
  // exact at cell centres and 1-Lipschitz), so only chunks that may come closer than best are
  // searched exactly, over the blocked squares near them.
  const float len = std::sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay));
  const int chunks = 1 + static_cast<int>(len / 2.0f);
  const float* field = clearance_.data();
  const std::uint8_t* blk = blocked_.data();
  for (int k = 0; k < chunks; ++k) {
    const float t0 = static_cast<float>(k) / chunks, t1 = static_cast<float>(k + 1) / chunks;
    const float cx0 = ax + t0 * (bx - ax), cy0 = ay + t0 * (by - ay);
    const float cx1 = ax + t1 * (bx - ax), cy1 = ay + t1 * (by - ay);
    const float mx = 0.5f * (cx0 + cx1), my = 0.5f * (cy0 + cy1);
    const float half = 0.5f * len / chunks;
    int ci = static_cast<int>(std::floor(mx)), cj = static_cast<int>(std::floor(my));
    ci = ci < 0 ? 0 : (ci >= g.width ? g.width - 1 : ci);
    cj = cj < 0 ? 0 : (cj >= g.height ? g.height - 1 : cj);
    const float dcx = mx - (ci + 0.5f), dcy = my - (cj + 0.5f);
    const float lower = field[g.index(ci, cj)] / res - std::sqrt(dcx * dcx + dcy * dcy) - half;
    if (lower >= best_c) continue;
    const float lo_x = (cx0 < cx1 ? cx0 : cx1) - best_c, hi_x = (cx0 < cx1 ? cx1 : cx0) + best_c;
    const float lo_y = (cy0 < cy1 ? cy0 : cy1) - best_c, hi_y = (cy0 < cy1 ? cy1 : cy0) + best_c;
    int i0 = static_cast<int>(std::floor(lo_x)), i1 = static_cast<int>(std::floor(hi_x));
    int j0 = static_cast<int>(std::floor(lo_y)), j1 = static_cast<int>(std::floor(hi_y));
    i0 = i0 < 0 ? 0 : i0;
    j0 = j0 < 0 ? 0 : j0;
    i1 = i1 >= g.width ? g.width - 1 : i1;
    j1 = j1 >= g.height ? g.height - 1 : j1;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        if (blk[g.index(i, j)] == 0) continue;
        const float e = geometry2d::segment_box_distance(cx0, cy0, cx1, cy1, static_cast<float>(i), static_cast<float>(j),
                                             static_cast<float>(i + 1), static_cast<float>(j + 1));
        best_c = e < best_c ? e : best_c;
      }
    }
  }
  // Nothing nearer than the radius: the radius itself (search_c * res may round below it).
  if (!(best_c < search_c)) return search_m;
  const float out = best_c * res;
  return out < search_m ? out : search_m;
}

}  // namespace stereonav::plan
