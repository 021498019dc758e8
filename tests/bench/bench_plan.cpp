// Planning benchmarks: inflation (costmap build) and global plan on floor plans of 400 x 400 and
// 1000 x 1700 cells (the sizes), corner to corner, and on the real nav2 map (tb3_sandbox,
// 384 x 384) across its pillars. Run: make bench (or build bench_plan).
#include <benchmark/benchmark.h>

#include <exception>
#include <string>

#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/io/ros_map.h"
#include "stereonav/sim/synthetic_floorplan.h"

namespace {

using namespace stereonav;

struct Scene {
  map::StateGrid grid;
  plan::Costmap costmap;
  plan::GlobalPlanner planner;
  plan::Point2 start, goal;
  Scene(int w, int h)
      : costmap(w, h), planner(w, h) {
    sim::FloorplanConfig c;
    c.width = w;
    c.height = h;
    sim::render_floorplan(c, &grid);
    const float r = c.resolution_m, b = c.unknown_border * r;
    start = {b + 1.0f, b + 1.0f};
    goal = {w * r - b - 1.0f, h * r - b - 1.0f};
  }
};

// The recorded nav2 map: from the sandbox's west side to its east side between the pillars.
struct Nav2Scene : Scene {
  Nav2Scene() : Scene(384, 384) {
    const std::string yaml = std::string(STEREONAV_SHARED_DATA) + "/maps/tb3_sandbox.yaml";
    try {
      stereonav::io::load_ros_map(yaml, &grid);
      start = {-2.0f, -0.5f};
      goal = {1.9f, 0.5f};
    } catch (const std::exception&) {
      missing = true;  // ../shared absent: the 384 x 384 benchmarks are skipped
    }
  }
  bool missing = false;
};

Scene& scene(int w, int /*h*/) {
  static Scene small(400, 400), large(1000, 1700);
  static Nav2Scene nav2;
  return w == 400 ? small : (w == 384 ? static_cast<Scene&>(nav2) : large);
}

bool skip_missing(benchmark::State& st) {
  static Nav2Scene& nav2 = static_cast<Nav2Scene&>(scene(384, 384));
  if (st.range(0) == 384 && nav2.missing) {
    st.SkipWithError("shared nav2 map not found");
    return true;
  }
  return false;
}

void BM_Inflate(benchmark::State& st) {
  if (skip_missing(st)) return;
  Scene& s = scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  for (auto _ : st) {
    s.costmap.invalidate();  // a whole build each time (an unchanged map would recompute nothing)
    benchmark::DoNotOptimize(s.costmap.build(s.grid, plan::InflationConfig{}));
  }
}

void BM_GlobalPlan(benchmark::State& st) {
  if (skip_missing(st)) return;
  Scene& s = scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  benchmark::DoNotOptimize(s.costmap.build(s.grid, plan::InflationConfig{}));
  plan::PlanResult r;
  for (auto _ : st) {
    benchmark::DoNotOptimize(s.planner.plan(s.costmap, s.start, s.goal, &r));
  }
  st.counters["reachable"] = r.reachable;
  st.counters["expanded"] = r.expanded;
  st.counters["path_m"] = r.path_length_m;
}

// Inflate + plan to a goal that cannot be reached (inside a 3 m solid block in the far corner),
// with and without the reachability labels (GlobalPlannerConfig::reachability; without: the
// search expands every reachable cell to find the closest one).
void BM_GlobalPlanUnreachable(benchmark::State& st) {
  if (skip_missing(st)) return;
  Scene& s = scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  static map::StateGrid walled;
  static plan::Costmap cm(1000, 1700);
  static bool built = false;
  const map::GridGeometry& g = s.grid.geometry();
  if (!built) {
    walled.reserve_at_init(g);
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) walled.at(i, j) = s.grid.at(i, j);
    }
    // A 3 m solid block around the goal.
    int gi = 0, gj = 0;
    g.world_to_cell(s.goal.x_m, s.goal.y_m, &gi, &gj);
    const int half = static_cast<int>(1.5f / g.resolution_m);
    for (int j = gj - half; j <= gj + half; ++j) {
      for (int i = gi - half; i <= gi + half; ++i) {
        if (g.contains(i, j)) walled.at(i, j) = map::CellState::kOccupied;
      }
    }
    (void)cm.build(walled, plan::InflationConfig{});
    built = true;
  }
  plan::GlobalPlannerConfig pc;
  pc.reachability = st.range(2) != 0;
  plan::GlobalPlanner planner(g.width, g.height, pc);
  plan::PlanResult r;
  for (auto _ : st) {
    // Inflate whole + plan, as after a change everywhere (the labels are redone too).
    cm.invalidate();
    benchmark::DoNotOptimize(cm.build(walled, plan::InflationConfig{}));
    benchmark::DoNotOptimize(planner.plan(cm, s.start, s.goal, &r));
  }
  st.counters["reachable"] = r.reachable;
  st.counters["expanded"] = r.expanded;
  st.counters["path_m"] = r.path_length_m;
}
BENCHMARK(BM_GlobalPlanUnreachable)->Args({1000, 1700, 0})->Args({1000, 1700, 1})->Unit(benchmark::kMillisecond);

void BM_InflateAndPlan(benchmark::State& st) {
  if (skip_missing(st)) return;
  Scene& s = scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  plan::PlanResult r;
  for (auto _ : st) {
    s.costmap.invalidate();
    benchmark::DoNotOptimize(s.costmap.build(s.grid, plan::InflationConfig{}));
    benchmark::DoNotOptimize(s.planner.plan(s.costmap, s.start, s.goal, &r));
  }
  st.counters["reachable"] = r.reachable;
}

// A replan after a local change, as in a run: a 0.5 m box appears or goes in the middle of the
// 1000 x 1700 floor plan (by turns, so every iteration changes the map), the costmap is updated
// (a window round the box) and the corner-to-corner query is planned again. Arg 2: 1 reachable
// goal, 0 the goal walled into a solid 3 m block.
void BM_ReplanAfterLocalChange(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  static map::StateGrid grid;
  const map::GridGeometry& g = s.grid.geometry();
  grid.reserve_at_init(g);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) grid.at(i, j) = s.grid.at(i, j);
  }
  int gi = 0, gj = 0;
  g.world_to_cell(s.goal.x_m, s.goal.y_m, &gi, &gj);
  if (st.range(2) == 0) {
    const int half = static_cast<int>(1.5f / g.resolution_m);
    for (int j = gj - half; j <= gj + half; ++j) {
      for (int i = gi - half; i <= gi + half; ++i) {
        if (g.contains(i, j)) grid.at(i, j) = map::CellState::kOccupied;
      }
    }
  }
  static plan::Costmap cm(1000, 1700);
  cm.invalidate();
  (void)cm.build(grid, plan::InflationConfig{});
  plan::GlobalPlanner planner(g.width, g.height);
  plan::PlanResult r;
  const int bi = g.width / 2, bj = g.height / 2, side = static_cast<int>(0.5f / g.resolution_m);
  bool box = false;
  std::size_t window = 0;
  for (auto _ : st) {
    box = !box;
    for (int j = bj; j < bj + side; ++j) {
      for (int i = bi; i < bi + side; ++i) grid.at(i, j) = box ? map::CellState::kOccupied : s.grid.at(i, j);
    }
    benchmark::DoNotOptimize(cm.build(grid, plan::InflationConfig{}));
    window = cm.last_build().cells_recomputed;
    benchmark::DoNotOptimize(planner.plan(cm, s.start, s.goal, &r));
  }
  st.counters["reachable"] = r.reachable;
  st.counters["expanded"] = r.expanded;
  st.counters["cells_recomputed"] = static_cast<double>(window);
  st.counters["path_m"] = r.path_length_m;
}
BENCHMARK(BM_ReplanAfterLocalChange)->Args({1000, 1700, 1})->Args({1000, 1700, 0})->Unit(benchmark::kMillisecond);

// Args: map width, height (384 x 384 = the nav2 map).
BENCHMARK(BM_Inflate)->Args({384, 384})->Args({400, 400})->Args({1000, 1700})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlobalPlan)->Args({384, 384})->Args({400, 400})->Args({1000, 1700})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InflateAndPlan)->Args({384, 384})->Args({400, 400})->Args({1000, 1700})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
