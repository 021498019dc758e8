// A* with an indexed binary heap over the costmap, escape from the inflation, string pulling.
#include "stereonav/algo/plan/global_planner.h"

#include <cmath>

namespace stereonav::plan {
namespace {

constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr float kStep[8] = {1.0f, 1.41421356f, 1.0f, 1.41421356f, 1.0f, 1.41421356f, 1.0f, 1.41421356f};
constexpr std::uint8_t kRoot = 8;
constexpr float kReportCapM = 5.0f;

inline float octile(int di, int dj) {
  di = di < 0 ? -di : di;
  dj = dj < 0 ? -dj : dj;
  const int lo = di < dj ? di : dj, hi = di < dj ? dj : di;
  return static_cast<float>(hi - lo) + 1.41421356f * static_cast<float>(lo);
}

inline bool finite2(Point2 p) { return std::isfinite(p.x_m) && std::isfinite(p.y_m); }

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

const char* GlobalPlannerConfig::invalid_field() const {
  if (!std::isfinite(cost_weight) || cost_weight < 0.0f || cost_weight > 100.0f) return "cost_weight";
  if (!std::isfinite(max_escape_m) || max_escape_m < 0.0f || max_escape_m > 100.0f) return "max_escape_m";
  if (!std::isfinite(keep_clearance_m) || keep_clearance_m < 0.0f || keep_clearance_m > 10.0f) {
    return "keep_clearance_m";
  }
  return nullptr;
}

GlobalPlanner::GlobalPlanner(int max_width, int max_height, const GlobalPlannerConfig& c) : config_(c) {
  const std::size_t n = static_cast<std::size_t>(max_width > 0 ? max_width : 0) *
                        static_cast<std::size_t>(max_height > 0 ? max_height : 0);
  seen_.reserve_at_init(n);
  seen_.resize(n);
  for (auto& s : seen_) s = 0;
  g_.reserve_at_init(n);
  g_.resize(n);
  parent_dir_.reserve_at_init(n);
  parent_dir_.resize(n);
  heap_pos_.reserve_at_init(n);
  heap_pos_.resize(n);
  heap_.reserve_at_init(n);
  cells_.reserve_at_init(n);
  scratch_cells_.reserve_at_init(n);
  path_.reserve_at_init(n + 2);
}

void GlobalPlanner::sift_up(std::int32_t k) {
  HeapEntry e = heap_[static_cast<std::size_t>(k)];
  while (k > 0) {
    const std::int32_t p = (k - 1) >> 1;
    const HeapEntry& q = heap_[static_cast<std::size_t>(p)];
    // Ties on f go to the deeper node (larger g): fewer expansions on open ground.
    if (q.f < e.f || (q.f == e.f && q.g >= e.g)) break;
    heap_[static_cast<std::size_t>(k)] = q;
    heap_pos_[static_cast<std::size_t>(q.cell)] = k;
    k = p;
  }
  heap_[static_cast<std::size_t>(k)] = e;
  heap_pos_[static_cast<std::size_t>(e.cell)] = k;
}

void GlobalPlanner::sift_down(std::int32_t k) {
  const std::int32_t n = static_cast<std::int32_t>(heap_.size());
  HeapEntry e = heap_[static_cast<std::size_t>(k)];
  for (;;) {
    std::int32_t c = 2 * k + 1;
    if (c >= n) break;
    if (c + 1 < n) {
      const HeapEntry& a = heap_[static_cast<std::size_t>(c)];
      const HeapEntry& b = heap_[static_cast<std::size_t>(c + 1)];
      if (b.f < a.f || (b.f == a.f && b.g > a.g)) ++c;
    }
    const HeapEntry& q = heap_[static_cast<std::size_t>(c)];
    if (e.f < q.f || (e.f == q.f && e.g >= q.g)) break;
    heap_[static_cast<std::size_t>(k)] = q;
    heap_pos_[static_cast<std::size_t>(q.cell)] = k;
    k = c;
  }
  heap_[static_cast<std::size_t>(k)] = e;
  heap_pos_[static_cast<std::size_t>(e.cell)] = k;
}

void GlobalPlanner::heap_push_or_decrease(std::int32_t cell, float f, float g) {
  const std::size_t c = static_cast<std::size_t>(cell);
  if (seen_[c] == stamp_ && heap_pos_[c] >= 0) {
    heap_[static_cast<std::size_t>(heap_pos_[c])].f = f;
    heap_[static_cast<std::size_t>(heap_pos_[c])].g = g;
    sift_up(heap_pos_[c]);
    return;
  }
  // Capacity is the cell count and each cell is in the heap at most once: this cannot overflow.
  (void)heap_.push_back(HeapEntry{f, g, cell});
  sift_up(static_cast<std::int32_t>(heap_.size() - 1));
}

GlobalPlanner::HeapEntry GlobalPlanner::heap_pop() {
  HeapEntry top = heap_[0];
  heap_pos_[static_cast<std::size_t>(top.cell)] = -1;
  const HeapEntry last = heap_[heap_.size() - 1];
  (void)heap_.resize(heap_.size() - 1);
  if (!heap_.empty()) {
    heap_[0] = last;
    heap_pos_[static_cast<std::size_t>(last.cell)] = 0;
    sift_down(0);
  }
  return top;
}

// escape = false: A* to (goal_i, goal_j) over traversable cells; *end_cell = the goal, or the closed
// cell nearest to it when the goal cannot be reached. escape = true: Dijkstra over every cell that
// is not an obstacle, stopping at the first traversable cell within max_escape_m.
bool GlobalPlanner::search(const Costmap& cm, std::int32_t start, std::int32_t goal_i, std::int32_t goal_j,
                           bool escape, std::int32_t* end_cell) {
  const map::GridGeometry& geo = cm.geometry();
  const int w = geo.width, h = geo.height;
  const std::uint8_t* cost = cm.costs().data();
  const float weight = config_.cost_weight / static_cast<float>(cost::kMaxInflated);
  const float escape_cells = config_.max_escape_m / geo.resolution_m;
  ++stamp_;
  if (stamp_ == 0) {  // wrapped after 2^32 searches: forget everything once
    for (auto& s : seen_) s = 0;
    stamp_ = 1;
  }
  heap_.clear();
  const std::size_t s0 = static_cast<std::size_t>(start);
  seen_[s0] = stamp_;
  g_[s0] = 0.0f;
  parent_dir_[s0] = kRoot;
  heap_pos_[s0] = -1;
  const int si = start % w, sj = start / w;
  heap_push_or_decrease(start, escape ? 0.0f : octile(goal_i - si, goal_j - sj), 0.0f);

  const bool goal_inside = geo.contains(goal_i, goal_j);
  const std::int32_t goal = goal_inside ? static_cast<std::int32_t>(geo.index(goal_i, goal_j)) : -1;
  std::int32_t best = start;
  float best_d2 = 1e30f;
  std::uint32_t expanded = 0;
  while (!heap_.empty()) {
    const HeapEntry e = heap_pop();
    const std::int32_t cell = e.cell;
    const int i = cell % w, j = cell / w;
    ++expanded;
    if (escape) {
      if (cost[cell] <= cost::kMaxInflated) {
        *end_cell = cell;
        return true;
      }
      if (e.g > escape_cells) return false;
    } else {
      if (cell == goal) {
        *end_cell = cell;
        expanded_ = expanded;
        return true;
      }
      const float di = static_cast<float>(i - goal_i), dj = static_cast<float>(j - goal_j);
      const float d2 = di * di + dj * dj;
      if (d2 < best_d2) {
        best_d2 = d2;
        best = cell;
      }
    }
    const float gc = g_[static_cast<std::size_t>(cell)];
    for (int k = 0; k < 8; ++k) {
      const int ni = i + kDx[k], nj = j + kDy[k];
      if (ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
      const std::int32_t nb = cell + kDy[k] * w + kDx[k];
      const std::uint8_t c = cost[nb];
      if (escape ? c == cost::kObstacle : c > cost::kMaxInflated) continue;
      if ((k & 1) != 0) {
        // Diagonal: both orthogonal neighbours must be passable too (no cutting corners).
        const std::uint8_t ca = cost[cell + kDx[k]], cb = cost[cell + kDy[k] * w];
        if (escape ? (ca == cost::kObstacle || cb == cost::kObstacle)
                   : (ca > cost::kMaxInflated || cb > cost::kMaxInflated)) {
          continue;
        }
      }
      const std::size_t nu = static_cast<std::size_t>(nb);
      const float step = escape ? kStep[k] : kStep[k] * (1.0f + weight * static_cast<float>(c));
      const float gn = gc + step;
      if (seen_[nu] == stamp_) {
        if (heap_pos_[nu] < 0 || gn >= g_[nu]) continue;  // closed (consistent heuristic), or no better
      } else {
        seen_[nu] = stamp_;
        heap_pos_[nu] = -1;
      }
      g_[nu] = gn;
      parent_dir_[nu] = static_cast<std::uint8_t>((k + 4) & 7);
      heap_push_or_decrease(nb, gn + (escape ? 0.0f : octile(goal_i - ni, goal_j - nj)), gn);
    }
  }
  expanded_ = expanded;
  if (escape) return false;
  *end_cell = best;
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
  if (config_.invalid_field() != nullptr || !geo.valid() || geo.cell_count() > seen_.size() || !finite2(start) ||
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
      const std::uint8_t d = parent_dir_[static_cast<std::size_t>(c)];
      if (d == kRoot) break;
      c += kDy[d] * geo.width + kDx[d];
    }
    for (std::size_t k = scratch_cells_.size(); k-- > 0;) (void)cells_.push_back(scratch_cells_[k]);
    scratch_cells_.clear();
    escape_cells = cells_.size() - 1;
    r.escaped_start = true;
    s = free_cell;
  }

  float gx, gy;
  geo.world_to_grid(goal.x_m, goal.y_m, &gx, &gy);
  const int gi = static_cast<int>(std::floor(gx)), gj = static_cast<int>(std::floor(gy));
  std::int32_t end_cell = s;
  const bool reached = search(cm, s, gi, gj, false, &end_cell);
  r.expanded = expanded_;
  // Reconstruct end -> s, then append reversed after any escape prefix (s itself is its last cell).
  scratch_cells_.clear();
  for (std::int32_t c = end_cell;;) {
    if (scratch_cells_.push_back(c) != Status::kOk) {
      r.outcome = PlanOutcome::kPathCapacity;
      *result = r;
      return Status::kCapacityExceeded;
    }
    const std::uint8_t d = parent_dir_[static_cast<std::size_t>(c)];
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
  float best = kReportCapM;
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
