// The occupancy grid: per-frame hits and ray misses with frame stamps, decay, rolling window, prior.
#include "stereonav/algo/map/occupancy_grid.h"

#include "stereonav/algo/map/grid_cell.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

namespace stereonav::map {
namespace {

constexpr std::uint16_t kHitBit = 1;     // an obstacle point lies in the cell this frame
constexpr std::uint16_t kRayEndBit = 2;  // a ray of this frame ended in the cell
constexpr std::uint16_t kLastFrame = 16383;  // frame_ * 4 + 3 must fit 16 bits
constexpr int kMaxSideCells = 8192;
constexpr std::size_t kMaxCells = std::size_t{1} << 24;  // 64 MiB at 4 bytes per cell
constexpr float kMaxRayCells = 10000.0f;  // keeps the integer ray arithmetic inside 32 bits

int cells_along(float extent_m, float resolution_m) {
  return static_cast<int>(std::lround(static_cast<double>(extent_m) / static_cast<double>(resolution_m)));
}

bool finite(float v) { return std::isfinite(v); }

using grid_cell::floor_int;  // shared with cuda/

std::int8_t clamp8(int v, int lo, int hi) { return static_cast<std::int8_t>(v < lo ? lo : (v > hi ? hi : v)); }

// In place: new cell (i, j) = old cell (i + si, j + sj); cells with no old counterpart take `fill`.
// Rows are walked so that a source row is read before it is overwritten.
template <typename T>
void shift_cells(T* cells, int w, int h, int si, int sj, T fill) {
  if (std::abs(si) >= w || std::abs(sj) >= h) {
    for (std::size_t k = 0, n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h); k < n; ++k) cells[k] = fill;
    return;
  }
  const int lo = si < 0 ? -si : 0, hi = si > 0 ? w - si : w;  // destination columns with a source
  auto row = [&](int j) {
    T* dst = cells + static_cast<std::size_t>(j) * static_cast<std::size_t>(w);
    const int js = j + sj;
    if (js < 0 || js >= h) {
      for (int i = 0; i < w; ++i) dst[i] = fill;
      return;
    }
    const T* src = cells + static_cast<std::size_t>(js) * static_cast<std::size_t>(w);
    std::memmove(dst + lo, src + lo + si, static_cast<std::size_t>(hi - lo) * sizeof(T));
    for (int i = 0; i < lo; ++i) dst[i] = fill;
    for (int i = hi; i < w; ++i) dst[i] = fill;
  };
  if (sj > 0) {
    for (int j = 0; j < h; ++j) row(j);
  } else {
    for (int j = h - 1; j >= 0; --j) row(j);
  }
}

}  // namespace

ConfigError validate(const OccupancyConfig& c) {
  if (!(c.resolution_m >= 0.005f && c.resolution_m <= 10.0f)) return "resolution_m";
  if (!(c.width_m > 0.0f && c.width_m < 1e6f)) return "width_m";
  const int w = cells_along(c.width_m, c.resolution_m);
  if (w < 1 || w > kMaxSideCells) return "width_m";
  if (!(c.height_m > 0.0f && c.height_m < 1e6f)) return "height_m";
  const int h = cells_along(c.height_m, c.resolution_m);
  if (h < 1 || h > kMaxSideCells || static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > kMaxCells) {
    return "height_m";
  }
  if (!c.rolling) {
    if (!(std::fabs(c.origin_x_m) < 1e6f)) return "origin_x_m";
    if (!(std::fabs(c.origin_y_m) < 1e6f)) return "origin_y_m";
  }
  if (c.evidence_min < -127 || c.evidence_min > -1) return "evidence_min";
  if (c.evidence_max < 1 || c.evidence_max > 127) return "evidence_max";
  if (c.occupied_above < 0 || c.occupied_above >= c.evidence_max) return "occupied_above";
  if (c.free_below > 0 || c.free_below <= c.evidence_min) return "free_below";
  if (c.hit < 1 || c.hit > 127) return "hit";
  if (c.min_support < 1 || c.min_support > 255) return "min_support";
  if (!(c.full_weight_range_m >= 0.0f && finite(c.full_weight_range_m))) return "full_weight_range_m";
  if (c.miss < 1 || c.miss > 127) return "miss";
  if (!(c.max_ray_m > 0.0f && c.max_ray_m / c.resolution_m <= kMaxRayCells)) return "max_ray_m";
  if (!(c.decay_interval_s >= 0.0f && finite(c.decay_interval_s))) return "decay_interval_s";
  if (!(c.stale_radius_m >= 0.0f && c.stale_radius_m / c.resolution_m <= 64.0f)) return "stale_radius_m";
  return nullptr;
}

// Per-frame constants: robot frame -> continuous grid coordinates, the sensor cell, the ray limit.
struct OccupancyGrid::RayFrame : grid_cell::GridAffine {  // robot frame -> grid: to_grid()
  float sgx = 0, sgy = 0;  // the sensor, continuous grid coordinates
  float full_r2 = 0;       // full_weight_range_m^2 in cells^2; 0: no weighting
  int i0 = 0, j0 = 0;      // sensor cell (may lie outside the grid)
  float cx = 0, cy = 0;    // its centre, grid coordinates
  bool start_inside = false;
  bool rays = false;       // false: the sensor is too far from the grid for any ray to reach it
  std::size_t k0 = 0;
  float r_cells = 0, r2 = 0;
  std::uint16_t base = 0;  // frame_ * 4
};

OccupancyGrid::OccupancyGrid(const OccupancyConfig& c) : config_(c) {
  for (int v = -128; v < 128; ++v) state_lut_[static_cast<std::uint8_t>(v)] = CellState::kUnknown;
  if (validate(c)) return;
  GridGeometry g;
  g.width = cells_along(c.width_m, c.resolution_m);
  g.height = cells_along(c.height_m, c.resolution_m);
  g.resolution_m = c.resolution_m;
  if (c.rolling) {
    // Centred on the map origin until the first recenter(); cell (w/2, h/2) holds the robot.
    window_i_ = -(g.width / 2);
    window_j_ = -(g.height / 2);
    g.origin_x_m = static_cast<float>(window_i_) * c.resolution_m;
    g.origin_y_m = static_cast<float>(window_j_) * c.resolution_m;
  } else {
    g.origin_x_m = c.origin_x_m;
    g.origin_y_m = c.origin_y_m;
  }
  evidence_.reserve_at_init(g);
  evidence_.fill(0);
  prior_.reserve_at_init(g);
  prior_.fill(0);
  stamp_.reserve_at_init(g.cell_count());
  stamp_.resize(g.cell_count());
  for (std::uint16_t& s : stamp_) s = 0;
  support_.reserve_at_init(g.cell_count());
  support_.resize(g.cell_count());
  stale_.reserve_at_init(g.cell_count());
  stale_.resize(g.cell_count());
  for (std::uint8_t& v : stale_) v = 0;
  track_.reserve_at_init(g.cell_count());
  track_.resize(g.cell_count());
  for (std::uint8_t& v : track_) v = 0;
  for (int v = -128; v < 128; ++v) {
    const std::uint8_t u = static_cast<std::uint8_t>(v);
    // A hit first discards free evidence: eq. 9, a cell with an obstacle point is not free.
    hit_lut_[u] = clamp8((v > 0 ? v : 0) + c.hit, c.evidence_min, c.evidence_max);
    miss_lut_[u] = clamp8(v - c.miss, c.evidence_min, c.evidence_max);
    state_lut_[u] = v > c.occupied_above ? CellState::kOccupied
                                         : (v < c.free_below ? CellState::kFree : CellState::kUnknown);
  }
  ready_ = true;
}

void OccupancyGrid::next_frame() {
  if (frame_ == kLastFrame) {
    for (std::uint16_t& s : stamp_) s = 0;
    frame_ = 0;
  }
  ++frame_;
}

void OccupancyGrid::note_change(std::size_t k, CellState now) {
  const std::size_t w = static_cast<std::size_t>(evidence_.width());
  const int i = static_cast<int>(k % w), j = static_cast<int>(k / w);
  if (change_.changed_cells == 0) {
    change_.min_i = change_.max_i = i;
    change_.min_j = change_.max_j = j;
  } else {
    change_.min_i = i < change_.min_i ? i : change_.min_i;
    change_.max_i = i > change_.max_i ? i : change_.max_i;
    change_.min_j = j < change_.min_j ? j : change_.min_j;
    change_.max_j = j > change_.max_j ? j : change_.max_j;
  }
  ++change_.changed_cells;
  change_.newly_occupied += now == CellState::kOccupied ? 1u : 0u;
  change_.newly_free += now == CellState::kFree ? 1u : 0u;
}

// Stale until known again: one weak hit or miss that leaves the cell unknown is not enough. A cell
// that was free until hits came (in this frame or since, with evidence that accumulates) and is
// occupied now is new: mark_stale() looks around it in the same integrate().
inline void OccupancyGrid::track(std::size_t k, CellState now, CellState was, bool hit) {
  if (!(config_.stale_radius_m > 0.0f)) return;
  std::uint8_t& t = track_[k];
  if (now == CellState::kUnknown) {
    if (hit && was == CellState::kFree) t = kWasFreeBit;
    return;
  }
  stale_[k] = 0;
  t = now == CellState::kOccupied && was != CellState::kOccupied && (was == CellState::kFree || (t & kWasFreeBit) != 0)
          ? kNewObstacleBit
          : 0;
}

// A hit of the weight the distance gives (full within full_weight_range_m).
void OccupancyGrid::apply_hit(std::size_t k, float gx, float gy, const RayFrame& f) {
  const float dx = gx - f.sgx, dy = gy - f.sgy, r2 = dx * dx + dy * dy;
  if (!(f.full_r2 > 0.0f) || r2 <= f.full_r2) {
    apply(k, hit_lut_);
    return;
  }
  const int w = static_cast<int>(std::lround(static_cast<float>(config_.hit) * f.full_r2 / r2));
  std::int8_t* ev = evidence_.data();
  const std::int8_t e = ev[k];
  const std::int8_t ne = clamp8((e > 0 ? e : 0) + (w > 1 ? w : 1), config_.evidence_min, config_.evidence_max);
  ev[k] = ne;
  const CellState now = state_lut_[static_cast<std::uint8_t>(ne)], was = state_lut_[static_cast<std::uint8_t>(e)];
  track(k, now, was, true);
  if (now != was) note_change(k, now);
}

inline void OccupancyGrid::apply(std::size_t k, const std::int8_t* lut) {
  std::int8_t* ev = evidence_.data();
  const std::int8_t e = ev[k];
  const std::int8_t ne = lut[static_cast<std::uint8_t>(e)];
  ev[k] = ne;
  const CellState now = state_lut_[static_cast<std::uint8_t>(ne)], was = state_lut_[static_cast<std::uint8_t>(e)];
  track(k, now, was, lut == hit_lut_);
  if (now != was) note_change(k, now);
}

Status OccupancyGrid::integrate(cloud::CloudView obstacles_robot, cloud::CloudView floor_robot, const Pose2& robot_in_map,
                                float sensor_x_m, float sensor_y_m, float dt_s, UpdateStats* stats) {
  UpdateStats st;
  st.obstacle_points = static_cast<std::uint32_t>(obstacles_robot.size);
  st.floor_points = static_cast<std::uint32_t>(floor_robot.size);
  change_ = ChangeSummary{};
  const bool views_ok = (obstacles_robot.size == 0 || (obstacles_robot.x != nullptr && obstacles_robot.y != nullptr)) &&
                        (floor_robot.size == 0 || (floor_robot.x != nullptr && floor_robot.y != nullptr));
  if (!ready_ || !views_ok || !finite(robot_in_map.x_m) || !finite(robot_in_map.y_m) ||
      !finite(robot_in_map.yaw_rad) || !finite(sensor_x_m) || !finite(sensor_y_m) || !(dt_s >= 0.0f) ||
      !finite(dt_s)) {
    if (stats != nullptr) *stats = st;
    return Status::kInvalidArgument;
  }
  next_frame();
  const GridGeometry& g = geometry();
  const int w = g.width, h = g.height;
  const float fw = static_cast<float>(w), fh = static_cast<float>(h);

  RayFrame rf;
  rf.base = static_cast<std::uint16_t>(frame_ * 4u);
  {
    const float inv = 1.0f / g.resolution_m;
    const float cs = std::cos(robot_in_map.yaw_rad), sn = std::sin(robot_in_map.yaw_rad);
    rf.a = cs * inv;
    rf.b = -sn * inv;
    rf.c = (robot_in_map.x_m - g.origin_x_m) * inv;
    rf.d = sn * inv;
    rf.e = cs * inv;
    rf.f = (robot_in_map.y_m - g.origin_y_m) * inv;
    rf.r_cells = config_.max_ray_m * inv;
    rf.r2 = rf.r_cells * rf.r_cells;
    rf.full_r2 = config_.full_weight_range_m * inv * config_.full_weight_range_m * inv;
    rf.to_grid(sensor_x_m, sensor_y_m, rf.sgx, rf.sgy);
    const float sgx = rf.sgx, sgy = rf.sgy;
    // Rays reach at most r_cells from the sensor cell: skip them all when the grid is farther.
    const float margin = rf.r_cells + 2.0f;
    rf.rays = finite(sgx) && finite(sgy) && sgx > -margin && sgy > -margin && sgx < fw + margin && sgy < fh + margin;
    if (rf.rays) {
      rf.i0 = floor_int(sgx);
      rf.j0 = floor_int(sgy);
      rf.cx = static_cast<float>(rf.i0) + 0.5f;
      rf.cy = static_cast<float>(rf.j0) + 0.5f;
      rf.start_inside = g.contains(rf.i0, rf.j0);
      rf.k0 = rf.start_inside ? g.index(rf.i0, rf.j0) : 0;
    }
  }
  std::uint16_t* stamp = stamp_.data();
  std::uint8_t* support = support_.data();
  const unsigned min_support = static_cast<unsigned>(config_.min_support);

  // Hits first, so that no ray of this frame can clear a cell an obstacle point lies in (a cell
  // with fewer than min_support points takes neither a hit nor a miss).
  for (std::size_t n = 0; n < obstacles_robot.size; ++n) {
    const float x = obstacles_robot.x[n], y = obstacles_robot.y[n];
    float gx, gy;
    rf.to_grid(x, y, gx, gy);
    if (!grid_cell::inside(gx, gy, fw, fh)) {
      if (finite(gx) && finite(gy)) {
        ++st.points_outside;
      } else {
        ++st.points_invalid;
      }
      continue;
    }
    const std::size_t k = g.index(static_cast<int>(gx), static_cast<int>(gy));
    if (stamp[k] < rf.base) {
      stamp[k] = static_cast<std::uint16_t>(rf.base | kHitBit);
      support[k] = 0;
    }
    if (support[k] < 255) ++support[k];
    if (support[k] == min_support) {
      apply_hit(k, gx, gy, rf);
      ++st.hit_cells;
    } else if (support[k] == 1) {
      ++st.weak_cells;
    }
  }
  st.weak_cells -= min_support > 1 ? st.hit_cells : 0;  // counted as weak on their first point
  if (rf.rays) {
    for (std::size_t n = 0; n < obstacles_robot.size; ++n) {
      const float x = obstacles_robot.x[n], y = obstacles_robot.y[n];
      float gx, gy;
      rf.to_grid(x, y, gx, gy);
      if (finite(gx) && finite(gy)) cast_ray(gx, gy, rf, st);
    }
  }
  for (std::size_t n = 0; n < floor_robot.size; ++n) {
    const float x = floor_robot.x[n], y = floor_robot.y[n];
    float gx, gy;
    rf.to_grid(x, y, gx, gy);
    if (!(finite(gx) && finite(gy))) {
      ++st.points_invalid;
      continue;
    }
    if (!grid_cell::inside(gx, gy, fw, fh)) ++st.points_outside;
    if (rf.rays) cast_ray(gx, gy, rf, st);
  }

  if (config_.stale_radius_m > 0.0f && change_.newly_occupied > 0) mark_stale(rf.base, st);  // before decay: its changes are not hits
  if (config_.decay_interval_s > 0.0f) {
    decay_clock_s_ += static_cast<double>(dt_s);
    const double steps = std::floor(decay_clock_s_ / static_cast<double>(config_.decay_interval_s));
    if (steps >= 1.0) {
      decay_clock_s_ -= steps * static_cast<double>(config_.decay_interval_s);
      // 255 steps cross the whole int8 range: more cannot change anything.
      decay(steps > 255.0 ? 255u : static_cast<std::uint32_t>(steps), st);
    }
  }
  if (stats != nullptr) *stats = st;
  return Status::kOk;
}

// Exact traversal of the segment from the sensor cell's centre to the end cell's centre: every
// cell whose interior the segment crosses, in order (a segment through a corner steps diagonally).
// Integer arithmetic: the next x boundary comes first when (1 + 2 nx) dy < (1 + 2 ny) dx, with
// nx, ny the boundaries crossed so far. The end cell takes a miss unless it is a hit cell.
void OccupancyGrid::cast_ray(float gx, float gy, const RayFrame& f, UpdateStats& st) {
  const GridGeometry& g = geometry();
  int ei, ej;
  if (grid_cell::ray_end(gx, gy, f.cx, f.cy, f.r2, f.r_cells, ei, ej)) ++st.rays_clipped;
  const bool end_inside = g.contains(ei, ej);
  std::uint16_t* stamp = stamp_.data();
  if (end_inside) {
    const std::size_t ke = g.index(ei, ej);
    const std::uint16_t s = stamp[ke];
    if (s >= f.base && (s & kRayEndBit) != 0) {
      ++st.rays_shared;  // the same start and end cells: the same ray
      return;
    }
    if (s < f.base) {
      stamp[ke] = static_cast<std::uint16_t>(f.base | kRayEndBit);
      apply(ke, miss_lut_);
      ++st.miss_cells;
    } else {
      stamp[ke] = static_cast<std::uint16_t>(s | kRayEndBit);
    }
  }
  ++st.rays_cast;
  const int dx = std::abs(ei - f.i0), dy = std::abs(ej - f.j0);
  int rem = dx + dy;
  if (rem == 0) return;
  const int si = ei > f.i0 ? 1 : -1, sj = ej > f.j0 ? 1 : -1;
  const int tx = 2 * dy, ty = 2 * dx;
  int bx = dy, by = dx;  // (1 + 2 nx) dy and (1 + 2 ny) dx
  std::uint32_t visited = 0, missed = 0;
  const std::uint16_t base = f.base;
  if (f.start_inside && end_inside) {
    // Both ends inside a rectangle: every cell between is inside; no bounds checks.
    const std::ptrdiff_t ki = si, kj = static_cast<std::ptrdiff_t>(sj) * g.width;
    std::ptrdiff_t k = static_cast<std::ptrdiff_t>(f.k0);
    for (;;) {
      if (stamp[k] < base) {
        stamp[k] = base;
        apply(static_cast<std::size_t>(k), miss_lut_);
        ++missed;
      }
      ++visited;
      // Masks, not branches: which axis comes next is unpredictable on a slanted ray (15% faster).
      // All ones: step along x (diff <= 0) / y (diff >= 0); >> of a negative int is arithmetic in GCC.
      const int diff = bx - by;
      const int mx = ~((-diff) >> 31), my = ~(diff >> 31);
      k += (ki & mx) + (kj & my);
      bx += tx & mx;
      by += ty & my;
      rem += mx + my;
      if (rem <= 0) break;
    }
  } else {
    // One end outside: visit the stretch inside the grid (the walk shared with cuda/).
    visited = grid_cell::walk_ray_clipped(f.i0, f.j0, ei, ej, g.width, g.height, [&](int i, int j) {
      const std::size_t k = g.index(i, j);
      if (stamp[k] < base) {
        stamp[k] = base;
        apply(k, miss_lut_);
        ++missed;
      }
    });
  }
  st.ray_cells += visited;
  st.miss_cells += missed;
}

// Around each cell that turned from free to occupied this frame: free cells within stale_radius_m that this
// frame did not observe become unknown and stale. Only the change box is scanned.
void OccupancyGrid::mark_stale(std::uint16_t base, UpdateStats& st) {
  const GridGeometry& g = geometry();
  const float r = config_.stale_radius_m / g.resolution_m, r2 = r * r;
  const int ri = static_cast<int>(r);
  const std::uint16_t* stamp = stamp_.data();
  std::int8_t* ev = evidence_.data();
  std::uint8_t* sl = stale_.data();
  std::uint8_t* tr = track_.data();
  const int i0 = change_.min_i, i1 = change_.max_i, j0 = change_.min_j, j1 = change_.max_j;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const std::size_t k = g.index(i, j);
      if ((tr[k] & kNewObstacleBit) == 0) continue;
      tr[k] = 0;
      for (int dj = -ri; dj <= ri; ++dj) {
        const int nj = j + dj;
        if (nj < 0 || nj >= g.height) continue;
        for (int di = -ri; di <= ri; ++di) {
          const int ni = i + di;
          if (ni < 0 || ni >= g.width || static_cast<float>(di * di + dj * dj) > r2) continue;
          const std::size_t n = g.index(ni, nj);
          if (stamp[n] >= base || state_lut_[static_cast<std::uint8_t>(ev[n])] != CellState::kFree) continue;
          ev[n] = 0;
          sl[n] = 1;
          tr[n] = kWasFreeBit;  // an obstacle found there is new too
          ++st.staled_cells;
          note_change(n, CellState::kUnknown);
        }
      }
    }
  }
}

void OccupancyGrid::decay(std::uint32_t steps, UpdateStats& st) {
  st.decay_steps = steps;
  const int n = static_cast<int>(steps);
  const std::uint16_t base = static_cast<std::uint16_t>(frame_ * 4u);
  const std::uint16_t* stamp = stamp_.data();
  std::int8_t* ev = evidence_.data();
  const std::int8_t* pr = prior_.data();
  for (std::size_t k = 0, cells = evidence_.size(); k < cells; ++k) {
    const int e = ev[k], p = pr[k];
    if (e == p || stamp[k] >= base) continue;  // at rest, or observed this frame
    const int ne = e > p ? (e - n > p ? e - n : p) : (e + n < p ? e + n : p);
    ev[k] = static_cast<std::int8_t>(ne);
    ++st.decayed_cells;
    const CellState now = state_lut_[static_cast<std::uint8_t>(ne)];
    if (now != state_lut_[static_cast<std::uint8_t>(e)]) note_change(k, now);
  }
}

Status OccupancyGrid::recenter(const Pose2& robot_in_map) {
  if (!ready_ || !config_.rolling || !finite(robot_in_map.x_m) || !finite(robot_in_map.y_m)) {
    return Status::kInvalidArgument;
  }
  const double res = config_.resolution_m;
  const double ci = std::floor(static_cast<double>(robot_in_map.x_m) / res);
  const double cj = std::floor(static_cast<double>(robot_in_map.y_m) / res);
  if (!(std::fabs(ci) < 1e9 && std::fabs(cj) < 1e9)) return Status::kInvalidArgument;
  GridGeometry g = geometry();
  const int ni = static_cast<int>(ci) - g.width / 2, nj = static_cast<int>(cj) - g.height / 2;
  const int si = ni - window_i_, sj = nj - window_j_;
  if (si == 0 && sj == 0) return Status::kOk;
  change_ = ChangeSummary{};  // its box is in the cells of the old window
  shift_cells(evidence_.data(), g.width, g.height, si, sj, std::int8_t{0});
  shift_cells(prior_.data(), g.width, g.height, si, sj, std::int8_t{0});
  shift_cells(stale_.data(), g.width, g.height, si, sj, std::uint8_t{0});
  shift_cells(track_.data(), g.width, g.height, si, sj, std::uint8_t{0});
  // Stamps need no shift: the next integrate() starts a new frame, which makes them all stale.
  window_i_ = ni;
  window_j_ = nj;
  g.origin_x_m = static_cast<float>(static_cast<double>(ni) * res);
  g.origin_y_m = static_cast<float>(static_cast<double>(nj) * res);
  evidence_.set_origin(g.origin_x_m, g.origin_y_m);
  prior_.set_origin(g.origin_x_m, g.origin_y_m);
  return Status::kOk;
}

Status OccupancyGrid::to_states(StateGrid* out) const {
  if (!ready_ || out == nullptr) return Status::kInvalidArgument;
  if (out->set_geometry(geometry()) != Status::kOk) return Status::kCapacityExceeded;
  const std::int8_t* ev = evidence_.data();
  CellState* dst = out->data();
  for (std::size_t k = 0, n = evidence_.size(); k < n; ++k) dst[k] = state_lut_[static_cast<std::uint8_t>(ev[k])];
  return Status::kOk;
}

Status OccupancyGrid::load_prior(const StateGrid& recorded, PriorStats* stats) {
  if (!ready_) return Status::kInvalidArgument;
  const GridGeometry& rg = recorded.geometry();
  const GridGeometry& g = geometry();
  if (!rg.valid() || recorded.size() != rg.cell_count()) return Status::kInvalidArgument;
  const double res = g.resolution_m;
  if (std::fabs(static_cast<double>(rg.resolution_m) - res) > 1e-6 * res) return Status::kInvalidArgument;
  if (!(std::fabs(rg.origin_yaw_rad) <= 1e-6f)) return Status::kInvalidArgument;
  // Recorded cell (i - oi, j - oj) is this grid's cell (i, j).
  const double fi = (static_cast<double>(rg.origin_x_m) - g.origin_x_m) / res;
  const double fj = (static_cast<double>(rg.origin_y_m) - g.origin_y_m) / res;
  if (!(std::fabs(fi) < 1e8 && std::fabs(fj) < 1e8)) return Status::kInvalidArgument;
  const double ri = std::round(fi), rj = std::round(fj);
  if (std::fabs(fi - ri) > 0.01 || std::fabs(fj - rj) > 0.01) return Status::kInvalidArgument;
  const int oi = static_cast<int>(ri), oj = static_cast<int>(rj);

  const auto seed = [this](CellState s) -> std::int8_t {
    switch (s) {
      case CellState::kOccupied: return static_cast<std::int8_t>(config_.evidence_max);
      case CellState::kFree: return static_cast<std::int8_t>(config_.evidence_min);
      case CellState::kUnknown: break;
    }
    return 0;
  };
  evidence_.fill(0);
  prior_.fill(0);
  for (std::uint8_t& v : stale_) v = 0;
  for (std::uint8_t& v : track_) v = 0;
  PriorStats ps;
  const int i_lo = oi > 0 ? oi : 0, i_hi = oi + rg.width < g.width ? oi + rg.width : g.width;
  const int j_lo = oj > 0 ? oj : 0, j_hi = oj + rg.height < g.height ? oj + rg.height : g.height;
  for (int j = j_lo; j < j_hi; ++j) {
    for (int i = i_lo; i < i_hi; ++i) {
      const std::int8_t v = seed(recorded.at(i - oi, j - oj));
      evidence_.at(i, j) = v;
      prior_.at(i, j) = v;
      ++ps.cells_loaded;
    }
  }
  ps.recorded_cells_outside = static_cast<std::uint32_t>(rg.cell_count() - ps.cells_loaded);
  change_ = ChangeSummary{};
  decay_clock_s_ = 0.0;
  if (stats != nullptr) *stats = ps;
  return Status::kOk;
}

}  // namespace stereonav::map
