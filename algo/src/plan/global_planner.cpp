// A* with an exact bucket queue over the costmap, escape from the inflation, string pulling.
#include "stereonav/algo/plan/global_planner.h"

#include <cmath>
#include <cstdint>

namespace stereonav::plan {
namespace {

constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr std::uint8_t kRoot = 8;
constexpr std::uint32_t kUnit = 1024;                   // cost units per cell of length
constexpr std::size_t kBuckets = std::size_t{1} << 16;  // > the largest f step: max move + max heuristic drop
constexpr float kMaxCostWeight = 20.0f;                 // keeps a move's cost below kBuckets - 1449 units
constexpr std::uint32_t kMaxG = 0xFFFFFFFFu - 2 * kBuckets;

inline bool finite2(Point2 p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m); }

inline std::uint32_t octile_units(int di, int dj) {
  di = di < 0 ? -di : di;
  dj = dj < 0 ? -dj : dj;
  const int lo = di < dj ? di : dj, hi = di < dj ? dj : di;
  // floor(kUnit * (hi - lo + sqrt2 * lo)) from below: 1448.15466 units per diagonal step.
  return static_cast<std::uint32_t>(hi - lo) * kUnit + static_cast<std::uint32_t>(lo) * 1448u +
         static_cast<std::uint32_t>((static_cast<std::uint64_t>(lo) * 154u) / 1000u);
}

}  // namespace

const char* to_string(PlanOutcome o) {
  switch (o) {
    case PlanOutcome::kReachedGoal: return "reached_goal";
    case PlanOutcome::kClosestReachable: return "goal_unreachable";
    case PlanOutcome::kStartOutsideMap: return "start_outside_map";
    case PlanOutcome::kStartInObstacle: return "start_in_obstacle";
    case PlanOutcome::kStartTrapped: return "start_trapped";
    case PlanOutcome::kGoalOutsideMap: return "goal_outside_map";
    case PlanOutcome::kInvalid: return "invalid";
    case PlanOutcome::kPathCapacity: return "path_capacity";
  }
  return "unknown";
}

ConfigError validate(const GlobalPlannerConfig& c) {
  if (!std::isfinite(c.cost_weight) || c.cost_weight < 0.0f || c.cost_weight > kMaxCostWeight) return "cost_weight";
  if (!std::isfinite(c.max_escape_m) || c.max_escape_m < 0.0f || c.max_escape_m > 100.0f) return "max_escape_m";
  if (!std::isfinite(c.keep_clearance_m) || c.keep_clearance_m < 0.0f || c.keep_clearance_m > 10.0f) {
    return "keep_clearance_m";
  }
  return nullptr;
}

GlobalPlanner::GlobalPlanner(int max_width, int max_height, const GlobalPlannerConfig& c) : config_(c) {
  const std::size_t n = static_cast<std::size_t>(max_width > 0 ? max_width : 0) *
                        static_cast<std::size_t>(max_height > 0 ? max_height : 0);
  hot_.reserve_at_init(n);
  hot_.resize(n);
  for (auto& d : hot_) d = Hot{0, 0};
  links_.reserve_at_init(n);
  links_.resize(n);
  parent_.reserve_at_init(n);
  parent_.resize(n);
  bucket_head_.reserve_at_init(kBuckets);
  bucket_head_.resize(kBuckets);
  for (auto& h : bucket_head_) h = -1;
  cells_.reserve_at_init(n);
  scratch_cells_.reserve_at_init(n);
  path_.reserve_at_init(n + 2);
  reach_.reserve_at_init(max_width, max_height);
}

void GlobalPlanner::bucket_insert(std::int32_t cell, std::uint32_t f) {
  const std::size_t b = f & (kBuckets - 1);
  Link* nd = links_.data();
  const std::int32_t head = bucket_head_[b];
  nd[cell].next = head;
  nd[cell].prev = -2 - static_cast<std::int32_t>(b);
  if (head >= 0) nd[head].prev = cell;
  bucket_head_[b] = cell;
  ++queued_;
}

void GlobalPlanner::bucket_remove(std::int32_t cell) {
  Link* nd = links_.data();
  const std::int32_t next = nd[cell].next, prev = nd[cell].prev;
  if (prev >= 0) {
    nd[prev].next = next;
  } else {
    bucket_head_[static_cast<std::size_t>(-2 - prev)] = next;
  }
  if (next >= 0) nd[next].prev = prev;
  --queued_;
}

// escape = false: A* to (goal_i, goal_j) over traversable cells; *end_cell = the goal, or the closed
// cell nearest to it when the goal cannot be reached. escape = true: Dijkstra over every cell that
// is not an obstacle, stopping at the first traversable cell within max_escape_m.
bool GlobalPlanner::search(const Costmap& cm, std::int32_t start, std::int32_t goal_i, std::int32_t goal_j,
                           bool escape, std::int32_t* end_cell, const std::int32_t* targets, std::size_t n_targets) {
  const map::GridGeometry& geo = cm.geometry();
  const int w = geo.width, h = geo.height;
  const std::uint8_t* cost = cm.costs().data();
  // Move costs by (diagonal, cell cost), rounded up; escape moves cost their length only.
  std::uint32_t move_cost[2][256];
  for (int c = 0; c < 256; ++c) {
    const float mult = escape ? 1.0f : 1.0f + config_.cost_weight * static_cast<float>(c) / cost::kMaxInflated;
    move_cost[0][c] = static_cast<std::uint32_t>(std::ceil(static_cast<double>(kUnit) * mult));
    move_cost[1][c] = static_cast<std::uint32_t>(std::ceil(static_cast<double>(kUnit) * 1.4142135623730951 * mult));
  }
  const std::uint32_t escape_units =
      static_cast<std::uint32_t>(static_cast<double>(config_.max_escape_m) / geo.resolution_m * kUnit);
  // A move into a cell of cost c is passable when it is traversable (escape: anything but an obstacle).
  auto passable = [&](std::uint8_t c) { return escape ? c != cost::kObstacle : c <= cost::kMaxInflated; };
  ++stamp_;
  if (stamp_ >= (1u << 31)) {  // wrapped after 2^31 searches: forget everything once
    for (auto& d : hot_) d.tag = 0;
    stamp_ = 1;
  }
  const std::uint32_t open_tag = stamp_ << 1, closed_tag = open_tag | 1u;
  // Empty the queue left by an earlier search that stopped early.
  if (queued_ != 0) {
    for (auto& b : bucket_head_) b = -1;
    queued_ = 0;
  }
  Hot* nd = hot_.data();
  std::uint8_t* parent = parent_.data();
  const int si = start % w, sj = start / w;
  // To several targets (the reachable cells closest to an unreachable goal, on a circle round
  // it): the larger of two consistent lower bounds, each O(1) per cell, where the least of the
  // targets' own distances costs a loop per insertion: the octile distance to their bounding box,
  // and the distance to the goal less the farthest target's (triangle inequality).
  int box_i0 = 0, box_i1 = 0, box_j0 = 0, box_j1 = 0;
  std::uint32_t reach_units = 0;
  if (n_targets != 0) {
    box_i0 = box_i1 = targets[0] % w;
    box_j0 = box_j1 = targets[0] / w;
    for (std::size_t t = 0; t < n_targets; ++t) {
      const int ti = targets[t] % w, tj = targets[t] / w;
      box_i0 = ti < box_i0 ? ti : box_i0;
      box_i1 = ti > box_i1 ? ti : box_i1;
      box_j0 = tj < box_j0 ? tj : box_j0;
      box_j1 = tj > box_j1 ? tj : box_j1;
      const std::uint32_t r = octile_units(goal_i - ti, goal_j - tj);
      // octile_units rounds down; +2 keeps the bound below the true distance difference.
      reach_units = r + 2 > reach_units ? r + 2 : reach_units;
    }
  }
  auto heuristic = [&](int i, int j) {
    if (escape) return 0u;
    const std::uint32_t to_goal = octile_units(goal_i - i, goal_j - j);
    if (n_targets == 0) return to_goal;
    const int di = i < box_i0 ? box_i0 - i : (i > box_i1 ? i - box_i1 : 0);
    const int dj = j < box_j0 ? box_j0 - j : (j > box_j1 ? j - box_j1 : 0);
    const std::uint32_t to_box = octile_units(di, dj);
    const std::uint32_t via_goal = to_goal > reach_units ? to_goal - reach_units : 0u;
    return to_box > via_goal ? to_box : via_goal;
  };
  auto is_target = [&](std::int32_t cell, int ci, int cj) {
    if (ci < box_i0 || ci > box_i1 || cj < box_j0 || cj > box_j1) return false;
    for (std::size_t t = 0; t < n_targets; ++t) {
      if (targets[t] == cell) return true;
    }
    return false;
  };
  nd[start] = Hot{open_tag, 0};
  parent[start] = kRoot;
  std::uint32_t f_cur = heuristic(si, sj);
  bucket_insert(start, f_cur);

  const bool goal_inside = geo.contains(goal_i, goal_j);
  const std::int32_t goal = goal_inside ? static_cast<std::int32_t>(geo.index(goal_i, goal_j)) : -1;
  std::int32_t best = start;
  std::int64_t best_d2 = INT64_MAX;
  std::uint32_t expanded = 0;
  const std::int32_t offset[8] = {1, 1 + w, w, w - 1, -1, -1 - w, -w, 1 - w};
  bool found = false;
  while (queued_ != 0) {
    // f never decreases (consistent heuristic): scan forward to the next non-empty bucket.
    std::size_t b = f_cur & (kBuckets - 1);
    while (bucket_head_[b] < 0) {
      ++f_cur;
      b = f_cur & (kBuckets - 1);
    }
    const std::int32_t cell = bucket_head_[b];
    bucket_remove(cell);
    Hot& cur = nd[cell];
    cur.tag = closed_tag;
    const int j = cell / w, i = cell - j * w;
    ++expanded;
    if (escape) {
      if (cost[cell] <= cost::kMaxInflated) {
        *end_cell = cell;
        found = true;
        break;
      }
      if (cur.g > escape_units) break;
    } else {
      if (n_targets == 0 ? cell == goal : is_target(cell, i, j)) {
        *end_cell = cell;
        end_g_ = cur.g;
        found = true;
        break;
      }
      const std::int64_t di = i - goal_i, dj = j - goal_j;
      const std::int64_t d2 = di * di + dj * dj;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = cell;
      }
    }
    if (cur.g > kMaxG) break;  // cost overflow guard (pathological paths): the search ends here
    // Which of the 8 moves stay on the map and enter passable cells; a diagonal also needs both
    // orthogonal neighbours passable (no cutting corners).
    const bool xp = i + 1 < w, xm = i > 0, yp = j + 1 < h, ym = j > 0;
    const bool e0 = xp && passable(cost[cell + 1]), e2 = yp && passable(cost[cell + w]);
    const bool e4 = xm && passable(cost[cell - 1]), e6 = ym && passable(cost[cell - w]);
    const bool ok[8] = {e0, e0 && e2, e2, e2 && e4, e4, e4 && e6, e6, e6 && e0};
    const std::uint32_t gc = cur.g;
    for (int k = 0; k < 8; ++k) {
      if (!ok[k]) continue;
      const std::int32_t nb = cell + offset[k];
      const std::uint8_t c = cost[nb];
      if ((k & 1) != 0 && !passable(c)) continue;  // orthogonal targets were checked above
      Hot& n = nd[nb];
      const std::uint32_t gn = gc + move_cost[k & 1][c];
      if (n.tag == open_tag) {
        if (gn >= n.g) continue;  // no better
        bucket_remove(nb);
      } else if (n.tag == closed_tag) {
        continue;  // closed: final (consistent heuristic)
      } else {
        n.tag = open_tag;
      }
      n.g = gn;
      parent[nb] = static_cast<std::uint8_t>((k + 4) & 7);
      bucket_insert(nb, gn + heuristic(i + kDx[k], j + kDy[k]));
    }
  }
  expanded_ = expanded;
  if (found) return true;
  if (escape) return false;
  *end_cell = best;
  end_g_ = nd[best].g;
  return false;
}

// Vertices: the start point, the escape cells' end, then the farthest cell visible from each
// vertex (exponential + binary search), then `end`. A shortcut must keep the exact clearance the
// cell path had over the cells it replaces (capped at lethal + keep_clearance_m).
bool GlobalPlanner::smooth(const Costmap& cm, Point2 start, Point2 end, bool end_exact, std::size_t escape_cells) {
  const map::GridGeometry& geo = cm.geometry();
  const float* field = cm.clearance_m().data();
  const float lethal = cm.lethal_radius_m();
  const float cap = lethal + config_.keep_clearance_m;
  const std::size_t n = cells_.size();
  path_.clear();
  auto point_of = [&](std::size_t k) {
    if (k == 0) return start;
    if (k == n - 1 && end_exact) return end;
    Point2 p;
    const int c = cells_[k];
    geo.cell_center(c % geo.width, c / geo.width, &p.x_m, &p.y_m);
    return p;
  };
  if (path_.push_back(start) != Status::kOk) return false;
  std::size_t a = 0;
  if (escape_cells > 0) {
    a = escape_cells;
    if (path_.push_back(point_of(a)) != Status::kOk) return false;
  }
  auto visible = [&](std::size_t from, std::size_t to) {
    float need = cap;
    for (std::size_t k = from; k <= to; ++k) {
      const float f = field[cells_[k]];
      need = f < need ? f : need;
    }
    need = need < lethal ? lethal : need;
    const Point2 p = point_of(from), q = point_of(to);
    return cm.segment_clearance_m(p.x_m, p.y_m, q.x_m, q.y_m, need) >= need - kClearanceToleranceM;
  };
  while (a + 1 < n) {
    std::size_t ok = a + 1;
    if (config_.smooth) {
      std::size_t step = 2, bad = n;  // bad = n: no failing probe yet
      for (;;) {
        const std::size_t probe = a + step < n - 1 ? a + step : n - 1;
        if (probe <= ok) break;
        if (!visible(a, probe)) {
          bad = probe;
          break;
        }
        ok = probe;
        if (probe == n - 1) break;
        step *= 2;
      }
      while (bad != n && bad > ok + 1) {
        const std::size_t mid = ok + (bad - ok) / 2;
        if (visible(a, mid)) ok = mid; else bad = mid;
      }
    }
    if (path_.push_back(point_of(ok)) != Status::kOk) return false;
    a = ok;
  }
  if (n == 1) {
    // Start and end share a cell.
    if (end_exact && (end.x_m != start.x_m || end.y_m != start.y_m)) {
      if (path_.push_back(end) != Status::kOk) return false;
    }
  }
  return true;
}

Status GlobalPlanner::plan(const Costmap& cm, Point2 start, Point2 goal, PlanResult* result) {
  PlanResult r;
  cells_.clear();
  path_.clear();
  const map::GridGeometry& geo = cm.geometry();
  if (validate(config_) || !geo.valid() || geo.cell_count() > hot_.size() || !finite2(start) ||
      !finite2(goal)) {
    *result = r;
    return Status::kInvalidArgument;
  }
  int si, sj;
  if (!geo.world_to_cell(start.x_m, start.y_m, &si, &sj)) {
    r.outcome = PlanOutcome::kStartOutsideMap;
    *result = r;
    return Status::kInvalidArgument;
  }
  const std::uint8_t* cost = cm.costs().data();
  std::int32_t s = static_cast<std::int32_t>(geo.index(si, sj));
  if (cost[s] == cost::kObstacle) {
    r.outcome = PlanOutcome::kStartInObstacle;
    *result = r;
    return Status::kInvalidArgument;
  }
  std::size_t escape_cells = 0;
  if (cost[s] > cost::kMaxInflated) {
    std::int32_t free_cell = -1;
    if (!search(cm, s, 0, 0, true, &free_cell)) {
      r.outcome = PlanOutcome::kStartTrapped;
      *result = r;
      return Status::kInvalidArgument;
    }
    for (std::int32_t c = free_cell;;) {
      if (scratch_cells_.push_back(c) != Status::kOk) break;
      const std::uint8_t d = parent_[static_cast<std::size_t>(c)];
      if (d == kRoot) break;
      c += kDy[d] * geo.width + kDx[d];
    }
    for (std::size_t k = scratch_cells_.size(); k-- > 0;) {
      if (cells_.push_back(scratch_cells_[k]) != Status::kOk) break;  // never: both hold every cell
    }
    scratch_cells_.clear();
    escape_cells = cells_.size() - 1;
    r.escaped_start = true;
    s = free_cell;
  }

  float gx, gy;
  geo.world_to_grid(goal.x_m, goal.y_m, &gx, &gy);
  const int gi = static_cast<int>(std::floor(gx)), gj = static_cast<int>(std::floor(gy));
  std::int32_t end_cell = s;
  bool reached = false;
  if (config_.reachability && (reach_.built_for(cm) || reach_.build(cm) == Status::kOk)) {
    r.reachability_used = true;
    const std::int32_t mine = reach_.component(s % geo.width, s / geo.width);
    if (geo.contains(gi, gj) && reach_.component(gi, gj) == mine) {
      reached = search(cm, s, gi, gj, false, &end_cell);  // what the search alone does
    } else {
      // Unreachable: to the reachable cells closest to the goal (the start's own component holds
      // at least the start), the cheapest of them. The search alone ends at one of these too.
      constexpr std::size_t kMaxTargets = 16;
      std::int32_t targets[kMaxTargets];
      std::int64_t d2 = 0;
      const std::size_t n = reach_.closest(mine, gi, gj, targets, kMaxTargets, &d2);
      if (n == 0 || !search(cm, s, gi, gj, false, &end_cell, targets, n)) {
        // Never for a consistent map (the start is in its component); the search's best otherwise.
        if (n == 0) (void)search(cm, s, gi, gj, false, &end_cell);
      }
    }
  } else {
    reached = search(cm, s, gi, gj, false, &end_cell);
  }
  r.expanded = expanded_;
  r.cost = end_g_;
  // Reconstruct end -> s, then append reversed after any escape prefix (s itself is its last cell).
  scratch_cells_.clear();
  for (std::int32_t c = end_cell;;) {
    if (scratch_cells_.push_back(c) != Status::kOk) {
      r.outcome = PlanOutcome::kPathCapacity;
      *result = r;
      return Status::kCapacityExceeded;
    }
    const std::uint8_t d = parent_[static_cast<std::size_t>(c)];
    if (d == kRoot) break;
    c += kDy[d] * geo.width + kDx[d];
  }
  std::size_t k = scratch_cells_.size();
  if (escape_cells > 0) --k;  // s already ends the escape prefix
  while (k-- > 0) {
    if (cells_.push_back(scratch_cells_[k]) != Status::kOk) {
      r.outcome = PlanOutcome::kPathCapacity;
      *result = r;
      return Status::kCapacityExceeded;
    }
  }
  scratch_cells_.clear();

  Point2 end;
  if (reached) {
    end = goal;
  } else {
    geo.cell_center(end_cell % geo.width, end_cell / geo.width, &end.x_m, &end.y_m);
  }
  if (!smooth(cm, start, end, reached, escape_cells)) {
    r.outcome = PlanOutcome::kPathCapacity;
    *result = r;
    return Status::kCapacityExceeded;
  }
  r.has_path = true;
  r.reachable = reached;
  r.outcome = reached ? PlanOutcome::kReachedGoal
                      : (geo.contains(gi, gj) ? PlanOutcome::kClosestReachable : PlanOutcome::kGoalOutsideMap);
  r.end = end;
  for (std::size_t q = 1; q < cells_.size(); ++q) {
    const int d = cells_[q] - cells_[q - 1];
    r.cell_path_length_m += (d == 1 || d == -1 || d == geo.width || d == -geo.width ? 1.0f : 1.41421356f);
  }
  r.cell_path_length_m *= geo.resolution_m;
  float best = cm.clearance_cap_m();  // clearances beyond the cap are not needed (nor exact)
  const std::size_t first = r.escaped_start ? 1 : 0;
  for (std::size_t q = 1; q < path_.size(); ++q) {
    const Point2 a = path_[q - 1], b = path_[q];
    r.path_length_m += std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    if (q - 1 >= first) {
      const float c = cm.segment_clearance_m(a.x_m, a.y_m, b.x_m, b.y_m, best);
      best = c < best ? c : best;
    }
  }
  if (path_.size() == 1) {
    best = cm.segment_clearance_m(start.x_m, start.y_m, start.x_m, start.y_m, best);
  }
  r.min_clearance_m = best;
  *result = r;
  return Status::kOk;
}

}  // namespace stereonav::plan
