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

void BM_InflateAndPlan(benchmark::State& st) {
  if (skip_missing(st)) return;
  Scene& s = scene(static_cast<int>(st.range(0)), static_cast<int>(st.range(1)));
  plan::PlanResult r;
  for (auto _ : st) {
    benchmark::DoNotOptimize(s.costmap.build(s.grid, plan::InflationConfig{}));
    benchmark::DoNotOptimize(s.planner.plan(s.costmap, s.start, s.goal, &r));
  }
  st.counters["reachable"] = r.reachable;
}

// Args: map width, height (384 x 384 = the nav2 map).
BENCHMARK(BM_Inflate)->Args({384, 384})->Args({400, 400})->Args({1000, 1700})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GlobalPlan)->Args({384, 384})->Args({400, 400})->Args({1000, 1700})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InflateAndPlan)->Args({384, 384})->Args({400, 400})->Args({1000, 1700})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
