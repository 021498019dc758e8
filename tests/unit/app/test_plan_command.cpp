// `stereonav plan` end to end on the real nav2 map and on small made-up maps: the JSON contract,
// collision-free waypoints, near-optimal length, unreachable goals, refused starts, the picture.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "shared_data.h"
#include "cli_harness.h"
#include "grid_builders.h"
#include "reference_planner.h"
#include "stereonav/algo/plan/costmap.h"
#include "stereonav/algo/plan/global_planner.h"
#include "stereonav/io/png.h"
#include "stereonav/io/ros_map.h"

namespace {

using namespace stereonav;
using namespace stereonav::test;

const std::string kNav2Map = shared_data("maps/tb3_sandbox.yaml");

std::string xy(double x, double y) { return std::to_string(x) + "," + std::to_string(y); }

std::vector<plan::Point2> waypoints_of(const Json& j) {
  std::vector<plan::Point2> out;
  for (const Json& p : at(j, "waypoints").items) {
    if (p.items.size() != 2) throw std::runtime_error("waypoint is not [x,y]");
    out.push_back({static_cast<float>(p.items[0].number), static_cast<float>(p.items[1].number)});
  }
  return out;
}

// Min distance from the polyline to any occupied (or unknown) cell's square, by brute force.
double brute_min_clearance(const map::StateGrid& g, const std::vector<plan::Point2>& w) {
  auto blocked = [&](int i, int j) { return g.at(i, j) != map::CellState::kFree; };
  double best = 1e9;
  for (std::size_t k = 1; k < w.size(); ++k) {
    best = std::min(best, brute_segment_clearance_m(g.geometry(), w[k - 1].x_m, w[k - 1].y_m, w[k].x_m, w[k].y_m,
                                                    blocked, 0.01));
  }
  return best;
}

// Small made-up maps, written by the tests themselves.
class PlanCommand : public StereonavRun {};

// The recorded nav2 map beside the project (skipped where ../shared is absent).
class PlanCommandNav2 : public StereonavRun {
 protected:
  void SetUp() override {
    STEREONAV_REQUIRE_SHARED_DATA(kNav2Map);
    StereonavRun::SetUp();
    io::load_ros_map(kNav2Map, &nav2_);
  }
  map::StateGrid nav2_;
};

TEST_F(PlanCommandNav2, JsonHasTheContractFieldsAndWaypointsRunFromStartToGoal) {
  const Json j = stereonav_json({"plan", "--map", kNav2Map, "--start", "-2,-0.5", "--goal", "1.5,0.5", "--json"});
  EXPECT_TRUE(boolean(j, "reachable"));
  const auto& end = at(j, "goal_reached_point").items;
  ASSERT_EQ(end.size(), 2u);
  EXPECT_NEAR(end[0].number, 1.5, 1e-6);
  EXPECT_NEAR(end[1].number, 0.5, 1e-6);
  const auto w = waypoints_of(j);
  ASSERT_GE(w.size(), 2u);
  EXPECT_NEAR(w.front().x_m, -2.0, 1e-6);
  EXPECT_NEAR(w.front().y_m, -0.5, 1e-6);
  EXPECT_NEAR(w.back().x_m, 1.5, 1e-6);
  double len = 0;
  for (std::size_t k = 1; k < w.size(); ++k) len += std::hypot(w[k].x_m - w[k - 1].x_m, w[k].y_m - w[k - 1].y_m);
  EXPECT_NEAR(num(j, "path_length_m"), len, 1e-4);
  EXPECT_GE(num(j, "min_clearance_m"), 0.35 - 1e-3);
  // Each stage did work on a 384x384 map: none can take no time at all.
  for (const char* t : {"timings_ms.inflate", "timings_ms.global", "timings_ms.local"}) EXPECT_GT(num(j, t), 0.0) << t;
  EXPECT_EQ(at(j, "outcome").text, "reached_goal");
}

TEST_F(PlanCommandNav2, PathsOnTheNav2MapAreCollisionFreeAndWithinFivePercentOfTheOptimum) {
  // Random reachable queries on the real map; the optimum is an independent 8-connected Dijkstra on
  // the same inflated map (pure length).
  plan::Costmap cm(nav2_.width(), nav2_.height());
  ASSERT_EQ(cm.build(nav2_, plan::InflationConfig{}), Status::kOk);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> ci(0, nav2_.width() - 1), cj(0, nav2_.height() - 1);
  int checked = 0;
  for (int t = 0; t < 200000 && checked < 6; ++t) {
    const int si = ci(rng), sj = cj(rng), gi = ci(rng), gj = cj(rng);
    if (!cm.traversable(si, sj) || !cm.traversable(gi, gj)) continue;
    const double opt = reference_dijkstra(cm, si, sj).dist_m[nav2_.geometry().index(gi, gj)];
    if (!std::isfinite(opt) || opt < 1.0) continue;
    float sx, sy, gx, gy;
    nav2_.geometry().cell_center(si, sj, &sx, &sy);
    nav2_.geometry().cell_center(gi, gj, &gx, &gy);
    const Json j = stereonav_json({"plan", "--map", kNav2Map, "--start", xy(sx, sy), "--goal", xy(gx, gy), "--json"});
    ASSERT_TRUE(boolean(j, "reachable"));
    EXPECT_LE(num(j, "path_length_m"), 1.05 * opt) << xy(sx, sy) << " -> " << xy(gx, gy);
    const double clearance = brute_min_clearance(nav2_, waypoints_of(j));
    EXPECT_GE(clearance, 0.30) << "a 0.30 m robot collides";
    EXPECT_NEAR(num(j, "min_clearance_m"), std::min(clearance, 0.35 + 0.5 + 0.5), 0.011);
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

TEST_F(PlanCommandNav2, GoalOutsideTheWallsGivesTheClosestReachablePoint) {
  // (6, 0) is unknown space beyond the sandbox's outer wall.
  const RunResult r = stereonav({"plan", "--map", kNav2Map, "--start", "-2,-0.5", "--goal", "6,0", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  const Json j = parse_json(r.out);
  EXPECT_FALSE(boolean(j, "reachable"));
  EXPECT_EQ(at(j, "outcome").text, "goal_unreachable");
  const auto w = waypoints_of(j);
  const auto& end = at(j, "goal_reached_point").items;
  EXPECT_NEAR(w.back().x_m, end[0].number, 1e-6);
  EXPECT_LT(end[0].number, 6.0);
  EXPECT_GT(end[0].number, 1.0);  // it went as far towards +x as the walls allow
  EXPECT_GE(brute_min_clearance(nav2_, w), 0.30);
}

TEST_F(PlanCommand, PathsOnAFloorPlanAreCollisionFreeAndWithinFivePercentOfTheOptimum) {
  // A synthetic building written by `stereonav synth-map`: rooms, doors, shelves, boxes.
  const std::string yaml = path("floor.yaml");
  const RunResult w = stereonav({"synth-map", "--out", yaml, "--width", "240", "--height", "200", "--room", "5"});
  ASSERT_EQ(w.exit_code, 0) << w;
  map::StateGrid g;
  io::load_ros_map(yaml, &g);
  plan::Costmap cm(g.width(), g.height());
  ASSERT_EQ(cm.build(g, plan::InflationConfig{}), Status::kOk);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> ci(0, g.width() - 1), cj(0, g.height() - 1);
  int checked = 0;
  for (int t = 0; t < 100000 && checked < 5; ++t) {
    const int si = ci(rng), sj = cj(rng), gi = ci(rng), gj = cj(rng);
    if (!cm.traversable(si, sj) || !cm.traversable(gi, gj)) continue;
    const double opt = reference_dijkstra(cm, si, sj).dist_m[g.geometry().index(gi, gj)];
    if (!std::isfinite(opt) || opt < 3.0) continue;
    float sx, sy, gx, gy;
    g.geometry().cell_center(si, sj, &sx, &sy);
    g.geometry().cell_center(gi, gj, &gx, &gy);
    const Json j = stereonav_json({"plan", "--map", yaml, "--start", xy(sx, sy), "--goal", xy(gx, gy), "--json"});
    ASSERT_TRUE(boolean(j, "reachable"));
    EXPECT_LE(num(j, "path_length_m"), 1.05 * opt) << xy(sx, sy) << " -> " << xy(gx, gy);
    EXPECT_GE(brute_min_clearance(g, waypoints_of(j)), 0.30) << "a 0.30 m robot collides";
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

TEST_F(PlanCommand, GapNarrowerThanMinWidthIsNotTaken) {
  // A wall with a 0.5 m gap between the two rooms of a small map.
  map::StateGrid g;
  free_grid(60, 40, 0.1f, &g);
  fill_rect(&g, 3.0f, 0.0f, 3.1f, 1.7f, map::CellState::kOccupied);  // rows 0..16; free 17..21
  fill_rect(&g, 3.0f, 2.25f, 3.1f, 4.0f, map::CellState::kOccupied);
  const std::string yaml = path("gap.yaml");
  io::save_ros_map(yaml, g);
  const Json narrow = stereonav_json({"plan", "--map", yaml, "--start", "1,2", "--goal", "5,2", "--json"});
  EXPECT_FALSE(boolean(narrow, "reachable"));
  EXPECT_LT(at(narrow, "goal_reached_point").items[0].number, 3.0);
  const Json wide = stereonav_json({"plan", "--map", yaml, "--start", "1,2", "--goal", "5,2", "--min-width", "0.4",
                                    "--robot-radius", "0.15", "--drift-margin", "0", "--json"});
  EXPECT_TRUE(boolean(wide, "reachable"));
}

TEST_F(PlanCommand, GoalInAnObstacleEndsBesideIt) {
  map::StateGrid g;
  free_grid(60, 60, 0.1f, &g);
  fill_rect(&g, 2.5f, 2.5f, 3.5f, 3.5f, map::CellState::kOccupied);
  const std::string yaml = path("block.yaml");
  io::save_ros_map(yaml, g);
  const Json j = stereonav_json({"plan", "--map", yaml, "--start", "0.8,0.8", "--goal", "3,3", "--json"});
  EXPECT_FALSE(boolean(j, "reachable"));
  const auto& end = at(j, "goal_reached_point").items;
  const double d = std::hypot(end[0].number - 3.0, end[1].number - 3.0);
  EXPECT_GT(d, 0.5 + 0.35 - 1e-3);
  EXPECT_LT(d, 0.5 + 0.35 + 0.2);
}

TEST_F(PlanCommand, StartInTheInflationEscapesFirst) {
  map::StateGrid g;
  free_grid(60, 40, 0.1f, &g);
  fill_rect(&g, 0.0f, 2.0f, 6.0f, 2.1f, map::CellState::kOccupied);
  const std::string yaml = path("wall.yaml");
  io::save_ros_map(yaml, g);
  const Json j = stereonav_json({"plan", "--map", yaml, "--start", "3,1.8", "--goal", "5,0.6", "--json"});
  EXPECT_TRUE(boolean(j, "reachable"));
  EXPECT_TRUE(boolean(j, "escaped_start"));
  EXPECT_NEAR(waypoints_of(j).front().y_m, 1.8, 1e-6);
}

TEST_F(PlanCommand, StartInAnObstacleIsRefusedWithTheReason) {
  map::StateGrid g;
  free_grid(40, 40, 0.1f, &g);
  fill_rect(&g, 1.0f, 1.0f, 1.5f, 1.5f, map::CellState::kOccupied);
  const std::string yaml = path("m.yaml");
  io::save_ros_map(yaml, g);
  const RunResult r = stereonav({"plan", "--map", yaml, "--start", "1.25,1.25", "--goal", "3,3"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find("start_in_obstacle"), std::string::npos) << r;
  const RunResult rj = stereonav({"plan", "--map", yaml, "--start", "1.25,1.25", "--goal", "3,3", "--json"});
  EXPECT_EQ(rj.exit_code, 1) << rj;
  const Json j = parse_json(rj.out);
  EXPECT_FALSE(boolean(j, "reachable"));
  EXPECT_EQ(at(j, "goal_reached_point").type, Json::Type::kNull);
  EXPECT_EQ(at(j, "outcome").text, "start_in_obstacle");
}

TEST_F(PlanCommand, RepeatedPlanningAllocatesNothing) {
  const std::string yaml = path("floor.yaml");
  ASSERT_EQ(stereonav({"synth-map", "--out", yaml, "--width", "300", "--height", "300"}).exit_code, 0);
  const Json j = stereonav_json(
      {"plan", "--map", yaml, "--start", "1.5,1.5", "--goal", "13.5,13.5", "--repeat", "4", "--json"});
  EXPECT_TRUE(boolean(j, "reachable"));
  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
  EXPECT_EQ(u64(j, "repeat"), 4u);
}

TEST_F(PlanCommand, OneRunReportsAllocationsAsNotMeasured) {
  // Only runs after the first are counted: with one run nothing was measured, and 0 would claim it.
  const std::string yaml = path("floor.yaml");
  ASSERT_EQ(stereonav({"synth-map", "--out", yaml, "--width", "300", "--height", "300"}).exit_code, 0);
  const Json j = stereonav_json({"plan", "--map", yaml, "--start", "1.5,1.5", "--goal", "13.5,13.5", "--json"});
  EXPECT_EQ(at(j, "heap_allocations").type, Json::Type::kNull);
  EXPECT_EQ(u64(j, "repeat"), 1u);
}

TEST_F(PlanCommandNav2, PngShowsTheMapAtTheChosenScale) {
  const std::string png = path("plan.png");
  stereonav_json({"plan", "--map", kNav2Map, "--start", "-2,-0.5", "--goal", "1.5,0.5", "--json", "--png", png,
                  "--png-scale", "2"});
  const io::PngImage img = io::read_png(png);
  EXPECT_EQ(img.width, 2 * 384);
  EXPECT_EQ(img.height, 2 * 384);
  EXPECT_EQ(img.channels, 3);
  // The start pixel is drawn green; a far corner (unknown) is gray.
  float gx, gy;
  nav2_.geometry().world_to_grid(-2.0f, -0.5f, &gx, &gy);
  const int px = static_cast<int>(gx * 2), py = static_cast<int>((384 - gy) * 2);
  EXPECT_GT(img.at(px, py, 1), 120);
  EXPECT_LT(img.at(px, py, 0), 60);
  EXPECT_EQ(img.at(0, 0, 0), 205);
}

TEST_F(PlanCommand, UsageAndFileErrorsAreClear) {
  // Usage errors are found before the map is read: the map need not exist.
  RunResult r = stereonav({"plan", "--start", "0,0", "--goal", "1,1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--map"), std::string::npos) << r;
  r = stereonav({"plan", "--map", kNav2Map, "--start", "0,x", "--goal", "1,1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--start"), std::string::npos) << r;
  r = stereonav({"plan", "--map", kNav2Map, "--start", "0,0", "--goal", "1,1,2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--goal"), std::string::npos) << r;
  r = stereonav({"plan", "--map", kNav2Map, "--start", "0,0", "--goal", "1,1", "--robot-radius", "-1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--robot-radius"), std::string::npos) << r;
  r = stereonav({"plan", "--map", path("missing.yaml"), "--start", "0,0", "--goal", "1,1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r;
  write_file(path("bad.yaml"), "image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                               "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  r = stereonav({"plan", "--map", path("bad.yaml"), "--start", "0,0", "--goal", "1,1"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nothere.pgm"), std::string::npos) << r;
  expect_no_json(r);
}

}  // namespace
