// One TEB local-planner cycle on a realistic scene: a 10 m x 10 m map at 5 cm, a curved 7 m path
// with posts on it and boxes beside it, a 4 m horizon (a band of up to ~50 poses, 35 on average
// over a run), closed loop (the robot follows the commands, so each cycle is a warm start as on
// the robot), with the p99 and slowest cycle in thread CPU time; and the cold cycle (the band
// rebuilt from the path every time).
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <vector>

#include "stereonav/algo/map/grid.h"
#include "stereonav/algo/plan/teb_planner.h"

namespace stereonav::plan {
namespace {

struct Scene {
  map::Grid<float> clearance;
  std::vector<Eigen::Vector2f> path;
  TebConfig config;

  Scene() {
    map::GridGeometry g;
    g.width = 200;
    g.height = 200;
    g.resolution_m = 0.05f;
    g.origin_x_m = -2.0f;
    g.origin_y_m = -5.0f;
    clearance.reserve_at_init(g);
    // Obstacles: boxes beside the path and posts on it (map frame, metres).
    struct Box {
      float x0, y0, x1, y1;
    };
    // The path (below) is y = 0.6 - 0.6 cos(0.45 x). Two posts stand on it (the band must go
    // round them, with a free side at least 0.8 m wide), two boxes and a third post stand
    // 0.3-0.4 m beside it (inside the clearance margin), and two walls bound the room.
    const Box boxes[] = {{1.0f, 0.45f, 1.6f, 0.9f}, {3.6f, -0.3f, 4.2f, 0.2f}, {-2.0f, 3.0f, 8.0f, 3.2f},
                         {-2.0f, -3.4f, 8.0f, -3.2f}};
    struct Post {
      float x, y, r;
    };
    const Post posts[] = {{2.6f, 0.37f, 0.15f}, {4.6f, 0.89f, 0.2f}, {5.6f, 1.6f, 0.12f}};
    std::vector<std::pair<float, float>> blocked;
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        float x, y;
        g.cell_center(i, j, &x, &y);
        bool b = false;
        for (const Box& bx : boxes) b = b || (x >= bx.x0 && x <= bx.x1 && y >= bx.y0 && y <= bx.y1);
        for (const Post& p : posts) b = b || std::hypot(x - p.x, y - p.y) <= p.r;
        if (b) blocked.emplace_back(x, y);
      }
    }
    for (int j = 0; j < g.height; ++j) {
      for (int i = 0; i < g.width; ++i) {
        float x, y;
        g.cell_center(i, j, &x, &y);
        float best = 100.0f;
        for (const auto& b : blocked) best = std::min(best, std::hypot(x - b.first, y - b.second));
        clearance.at(i, j) = best;
      }
    }
    // A gentle S from (0, 0) to (7, 1.2), points every 5 cm (a global planner's resolution).
    for (int k = 0; k <= 140; ++k) {
      const float x = 0.05f * static_cast<float>(k);
      path.emplace_back(x, 0.6f - 0.6f * std::cos(0.45f * x));
    }
    config.horizon_m = 4.0f;
    config.capacity = 80;
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// The closed loop: robot state advanced by the planner's own commands (unicycle, one period).
struct Robot {
  Pose2 pose;
  Twist2 vel;
  void advance(const Twist2& c, float t) {
    vel = c;
    pose.x_m += c.v_mps * std::cos(pose.yaw_rad) * t;
    pose.y_m += c.v_mps * std::sin(pose.yaw_rad) * t;
    pose.yaw_rad += c.omega_radps * t;
  }
};

// Per-cycle times for the tail are thread CPU time: on a shared machine wall-clock tails are
// other processes preempting this one, not the planner.
double thread_cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

TebInput input_for(const Robot& r, const Scene& s) {
  TebInput in;
  in.pose = r.pose;
  in.velocity = r.vel;
  in.path = s.path.data();
  in.path_size = s.path.size();
  return in;
}

void BM_TebCycleClosedLoop(benchmark::State& state) {
  const Scene& s = scene();
  TebPlanner planner(s.config);
  Robot robot;
  double poses = 0, iterations = 0, cycles = 0, goals = 0, other_stops = 0;
  std::vector<double> ms;
  ms.reserve(1 << 20);
  for (auto _ : state) {
    const double t0 = thread_cpu_ms();
    const TebOutput out = planner.step(input_for(robot, s), s.clearance);
    const double t1 = thread_cpu_ms();
    if (ms.size() < ms.capacity()) ms.push_back(t1 - t0);
    benchmark::DoNotOptimize(out);
    poses += out.diagnostics.band_size;
    iterations += out.diagnostics.iterations;
    cycles += 1;
    robot.advance(out.command, s.config.control_period_s);
    if (out.stop != TebStop::kNone) {  // at the goal (or stopped): start the run again
      state.PauseTiming();
      (out.stop == TebStop::kGoalReached ? goals : other_stops) += 1;
      robot = Robot{};
      planner.reset();
      state.ResumeTiming();
    }
  }
  state.counters["band_poses"] = poses / cycles;
  state.counters["lm_iterations"] = iterations / cycles;
  // Runs that ended at the goal vs. with another stop reason: the scene must be drivable.
  state.counters["goals"] = goals;
  state.counters["other_stops"] = other_stops;
  std::sort(ms.begin(), ms.end());
  if (!ms.empty()) {
    state.counters["p99_ms"] = ms[ms.size() * 99 / 100];
    state.counters["max_ms"] = ms.back();
  }
}
BENCHMARK(BM_TebCycleClosedLoop)->Unit(benchmark::kMicrosecond);

void BM_TebCycleCold(benchmark::State& state) {
  const Scene& s = scene();
  TebPlanner planner(s.config);
  Robot robot;
  robot.pose.x_m = 0.8f;  // the posts and boxes are all within the horizon from here
  robot.pose.yaw_rad = 0.3f;
  double poses = 0, cycles = 0;
  for (auto _ : state) {
    planner.reset();
    const TebOutput out = planner.step(input_for(robot, s), s.clearance);
    benchmark::DoNotOptimize(out);
    poses += out.diagnostics.band_size;
    cycles += 1;
  }
  state.counters["band_poses"] = poses / cycles;
}
BENCHMARK(BM_TebCycleCold)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace stereonav::plan

BENCHMARK_MAIN();
