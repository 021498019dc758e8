// Occupancy grid: hits where obstacles stand, free along the rays, unknown elsewhere; evidence that
// accumulates, clears and decays by the config's numbers; rolling window, prior, zero allocations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "cloud_builders.h"
#include "stereonav/algo/map/occupancy_grid.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::map {
namespace {

using XY = std::vector<std::pair<float, float>>;

// Points at a fixed obstacle height (z is ignored by the grid).
cloud::PointCloud cloud_xy(const XY& pts) {
  std::vector<Eigen::Vector3f> v;
  for (const auto& p : pts) v.emplace_back(p.first, p.second, 0.3f);
  return test::cloud_of(v);
}

const cloud::PointCloud& none() {
  static const cloud::PointCloud empty(1);
  return empty;
}

Status frame(OccupancyGrid& g, const XY& obstacles, const XY& floor, const Pose2& pose = {},
             float sensor_x = 0.0f, float sensor_y = 0.0f, float dt_s = 0.0f, UpdateStats* st = nullptr) {
  const cloud::PointCloud o = cloud_xy(obstacles), f = cloud_xy(floor);
  return g.integrate(o.view(), f.view(), pose, sensor_x, sensor_y, dt_s, st);
}

std::int8_t evidence_at(const OccupancyGrid& g, float x, float y) {
  int i = -1, j = -1;
  EXPECT_TRUE(g.geometry().world_to_cell(x, y, &i, &j)) << x << "," << y;
  return g.geometry().contains(i, j) ? g.evidence().at(i, j) : std::int8_t{-128};
}

CellState state_at(const OccupancyGrid& g, float x, float y) {
  int i = -1, j = -1;
  EXPECT_TRUE(g.geometry().world_to_cell(x, y, &i, &j)) << x << "," << y;
  return g.geometry().contains(i, j) ? g.state(i, j) : CellState::kUnknown;
}

CellState expected_state(const OccupancyConfig& c, int e) {
  return e > c.occupied_above ? CellState::kOccupied : (e < c.free_below ? CellState::kFree : CellState::kUnknown);
}

std::vector<std::int8_t> evidence_copy(const OccupancyGrid& g) {
  const Grid<std::int8_t>& e = g.evidence();
  return std::vector<std::int8_t>(e.data(), e.data() + e.size());
}

TEST(OccupancyGrid, WallBecomesOccupiedAtItsMapPositionWithFreeCellsBeforeAndUnknownBehind) {
  OccupancyGrid g(OccupancyConfig{});
  ASSERT_TRUE(g.ready());
  // Robot at (2.02, 1.02) facing +y; the camera 0.3 m ahead of the robot origin.
  const Pose2 pose{2.02f, 1.02f, 1.57079633f};
  XY wall;
  for (int k = 0; k < 20; ++k) wall.emplace_back(3.05f, -0.95f + 0.1f * static_cast<float>(k));
  UpdateStats st;
  ASSERT_EQ(frame(g, wall, {}, pose, 0.3f, 0.0f, 0.0f, &st), Status::kOk);
  EXPECT_EQ(st.hit_cells, 20u);
  EXPECT_EQ(st.points_outside, 0u);

  // Robot (3.05, y) is map (2.02 - y, 4.07): cells i = 210..229 of row 240.
  const GridGeometry& geo = g.geometry();
  for (int i = 210; i <= 229; ++i) EXPECT_EQ(g.state(i, 240), CellState::kOccupied) << i;
  StateGrid s(geo);
  ASSERT_EQ(g.to_states(&s), Status::kOk);
  int occupied = 0;
  for (std::size_t k = 0; k < s.size(); ++k) occupied += s[k] == CellState::kOccupied ? 1 : 0;
  EXPECT_EQ(occupied, 20);
  // The sensor is at map (2.02, 1.32): cell (220, 213). Straight ahead up to the wall: free.
  for (int j = 213; j <= 239; ++j) EXPECT_EQ(g.state(220, j), CellState::kFree) << j;
  for (int j = 241; j <= 260; ++j) EXPECT_EQ(g.state(220, j), CellState::kUnknown) << j;  // behind
  EXPECT_EQ(g.state(220, 210), CellState::kUnknown);  // the robot origin, behind the camera
  EXPECT_EQ(g.state(240, 225), CellState::kUnknown);  // beside the wall's fan of rays
}

TEST(OccupancyGrid, ChangeSummaryMatchesTheStatesThatChanged) {
  OccupancyGrid g(OccupancyConfig{});
  XY wall, floor;
  for (int k = 0; k < 15; ++k) wall.emplace_back(2.55f, -0.7f + 0.1f * static_cast<float>(k));
  for (int k = 0; k < 15; ++k) floor.emplace_back(1.25f, 1.0f + 0.1f * static_cast<float>(k));
  const Pose2 pose{-3.3f, 4.1f, 0.7f};
  ASSERT_EQ(frame(g, wall, floor, pose), Status::kOk);
  // The grid started unknown: the changed cells are exactly the known ones now.
  StateGrid s(g.geometry());
  EXPECT_EQ(g.to_states(&s), Status::kOk);
  std::uint32_t known = 0, occ = 0, fre = 0;
  int min_i = 1 << 30, min_j = 1 << 30, max_i = -1, max_j = -1;
  for (int j = 0; j < s.height(); ++j) {
    for (int i = 0; i < s.width(); ++i) {
      if (s.at(i, j) == CellState::kUnknown) continue;
      ++known;
      occ += s.at(i, j) == CellState::kOccupied ? 1u : 0u;
      fre += s.at(i, j) == CellState::kFree ? 1u : 0u;
      min_i = std::min(min_i, i);
      min_j = std::min(min_j, j);
      max_i = std::max(max_i, i);
      max_j = std::max(max_j, j);
    }
  }
  const ChangeSummary& c = g.last_change();
  EXPECT_EQ(c.changed_cells, known);
  EXPECT_EQ(c.newly_occupied, occ);
  EXPECT_EQ(c.newly_free, fre);
  EXPECT_GT(occ, 0u);
  EXPECT_EQ(c.min_i, min_i);
  EXPECT_EQ(c.min_j, min_j);
  EXPECT_EQ(c.max_i, max_i);
  EXPECT_EQ(c.max_j, max_j);
  // The same frame again strengthens evidence but changes no state.
  ASSERT_EQ(frame(g, wall, floor, pose), Status::kOk);
  EXPECT_TRUE(g.last_change().empty());
}

TEST(OccupancyGrid, SeenThroughObstacleLeavesOccupiedAndBecomesFreeExactlyWhenTheConfigSays) {
  const OccupancyConfig c;
  OccupancyGrid g(c);
  const float ox = 2.05f, oy = 0.05f;
  const int to_saturate = (c.evidence_max + c.hit - 1) / c.hit;
  for (int n = 0; n < to_saturate; ++n) EXPECT_EQ(frame(g, {{ox, oy}}, {}), Status::kOk);
  ASSERT_EQ(evidence_at(g, ox, oy), c.evidence_max);
  // Frames that look through the cell to the floor behind it.
  int k_leave = 0, k_free = 0;
  for (int k = 1; k_free == 0; ++k) {
    const int e = c.evidence_max - k * c.miss;
    if (k_leave == 0 && e <= c.occupied_above) k_leave = k;
    if (e < c.free_below) k_free = k;
  }
  ASSERT_LT(k_leave, k_free);  // the defaults pass through unknown on the way
  for (int k = 1; k <= k_free + 2; ++k) {
    ASSERT_EQ(frame(g, {}, {{4.05f, 0.05f}}), Status::kOk);
    const CellState want = k < k_leave ? CellState::kOccupied : (k < k_free ? CellState::kUnknown : CellState::kFree);
    EXPECT_EQ(state_at(g, ox, oy), want) << "frame " << k;
    EXPECT_EQ(evidence_at(g, ox, oy), std::max(c.evidence_min, c.evidence_max - k * c.miss)) << "frame " << k;
  }
}

TEST(OccupancyGrid, UnknownStaysDistinctFromFree) {
  const OccupancyConfig c;
  OccupancyGrid g(c);
  StateGrid s(g.geometry());
  EXPECT_EQ(g.to_states(&s), Status::kOk);
  for (std::size_t k = 0; k < s.size(); ++k) ASSERT_EQ(s[k], CellState::kUnknown);
  EXPECT_EQ(frame(g, {{1.05f, 0.05f}}, {{-1.05f, 0.05f}}), Status::kOk);
  EXPECT_EQ(state_at(g, -0.55f, 0.05f), CellState::kFree);
  EXPECT_EQ(state_at(g, -0.55f, 1.05f), CellState::kUnknown);  // never observed
  // A hit cell seen through: evidence falls through the unknown band before it reads free.
  bool saw_unknown = false;
  for (int k = 1; k <= 4; ++k) {
    EXPECT_EQ(frame(g, {}, {{2.05f, 0.05f}}), Status::kOk);
    const int e = std::max(c.evidence_min, c.hit - k * c.miss);
    EXPECT_EQ(evidence_at(g, 1.05f, 0.05f), e);
    EXPECT_EQ(state_at(g, 1.05f, 0.05f), expected_state(c, e)) << k;
    saw_unknown |= expected_state(c, e) == CellState::kUnknown;
  }
  EXPECT_TRUE(saw_unknown);
}

TEST(OccupancyGrid, FiftyPointsInOneCellAreOneHit) {
  const OccupancyConfig c;
  OccupancyGrid g(c);
  test::TestRng rng(3);
  XY pts;
  for (int k = 0; k < 50; ++k) pts.emplace_back(rng.uniform(2.01f, 2.09f), rng.uniform(0.31f, 0.39f));
  UpdateStats st;
  EXPECT_EQ(frame(g, pts, {}, {}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
  EXPECT_EQ(evidence_at(g, 2.05f, 0.35f), c.hit);
  EXPECT_EQ(st.hit_cells, 1u);
  EXPECT_EQ(st.rays_cast, 1u);  // one ray per end cell: the rest share it
  EXPECT_EQ(st.rays_shared, 49u);
}

TEST(OccupancyGrid, AnObstacleOnLongSeenFreeFloorIsOccupiedInItsFirstFrame) {
  // Eq. 9: a cell with an obstacle point is not free, however long it was seen free before.
  const OccupancyConfig c;
  OccupancyGrid g(c);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(frame(g, {}, {{4.05f, 0.05f}}), Status::kOk);
  ASSERT_EQ(evidence_at(g, 2.05f, 0.05f), c.evidence_min);
  EXPECT_EQ(frame(g, {{2.05f, 0.05f}}, {}), Status::kOk);
  EXPECT_EQ(state_at(g, 2.05f, 0.05f), CellState::kOccupied);
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), c.hit);
  EXPECT_EQ(g.last_change().newly_occupied, 1u);
}

TEST(OccupancyGrid, HitWinsOverRaysThroughTheSameCellInTheSameFrame) {
  const OccupancyConfig c;
  OccupancyGrid g(c);
  // Floor behind the obstacle and a floor point in the obstacle's own cell.
  EXPECT_EQ(frame(g, {{2.05f, 0.05f}}, {{4.05f, 0.05f}, {2.06f, 0.04f}}), Status::kOk);
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), c.hit);
  EXPECT_EQ(state_at(g, 3.05f, 0.05f), CellState::kFree);
  EXPECT_EQ(evidence_at(g, 3.05f, 0.05f), -c.miss);
}

TEST(OccupancyGrid, PointsOutsideTheGridAreCountedAndTheirRaysStopAtTheBorder) {
  OccupancyConfig c;
  c.width_m = c.height_m = 4.0f;
  c.origin_x_m = c.origin_y_m = -2.0f;
  OccupancyGrid g(c);
  UpdateStats st;
  const float nan = std::nanf(""), inf = INFINITY;
  EXPECT_EQ(frame(g, {{3.05f, 0.05f}, {nan, 0.0f}}, {{0.05f, 5.05f}, {1.0f, inf}}, {}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
  EXPECT_EQ(st.points_outside, 2u);
  EXPECT_EQ(st.points_invalid, 2u);
  EXPECT_EQ(st.hit_cells, 0u);
  EXPECT_EQ(st.rays_cast, 2u);
  for (float x = 0.05f; x < 2.0f; x += 0.1f) EXPECT_EQ(state_at(g, x, 0.05f), CellState::kFree) << x;
  for (float y = 0.05f; y < 2.0f; y += 0.1f) EXPECT_EQ(state_at(g, 0.05f, y), CellState::kFree) << y;
  EXPECT_EQ(state_at(g, 1.05f, 1.05f), CellState::kUnknown);
}

TEST(OccupancyGrid, RaysFromASensorOutsideTheGridCarveTheStretchInside) {
  OccupancyConfig c;
  c.width_m = c.height_m = 4.0f;
  c.origin_x_m = c.origin_y_m = -2.0f;
  OccupancyGrid g(c);
  UpdateStats st;
  EXPECT_EQ(frame(g, {{4.1f, 0.0f}}, {}, Pose2{-3.05f, 0.05f, 0.0f}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
  EXPECT_EQ(st.rays_cast, 1u);
  for (float x = -1.95f; x < 1.0f; x += 0.1f) EXPECT_EQ(state_at(g, x, 0.05f), CellState::kFree) << x;
  EXPECT_EQ(state_at(g, 1.05f, 0.05f), CellState::kOccupied);
  EXPECT_EQ(state_at(g, 1.55f, 0.05f), CellState::kUnknown);
}

TEST(OccupancyGrid, RaysLongerThanMaxRayCarveOnlyThatFar) {
  const OccupancyConfig c;  // sensor cell centre at (0.05, 0.05)
  OccupancyGrid g(c);
  UpdateStats st;
  EXPECT_EQ(frame(g, {{12.05f, 1.05f}}, {{12.05f, 0.05f}}, {}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
  EXPECT_EQ(st.rays_clipped, 2u);
  EXPECT_EQ(state_at(g, 0.05f + c.max_ray_m - c.resolution_m, 0.05f), CellState::kFree);
  EXPECT_EQ(state_at(g, 0.05f + c.max_ray_m, 0.05f), CellState::kFree);  // the clipped end
  EXPECT_EQ(state_at(g, 0.05f + c.max_ray_m + c.resolution_m, 0.05f), CellState::kUnknown);
  EXPECT_EQ(state_at(g, 12.05f, 0.05f), CellState::kUnknown);
  EXPECT_EQ(state_at(g, 12.05f, 1.05f), CellState::kOccupied);  // hits are not limited by the ray
}

// Length of the segment p0 -> p1 (parameter t in [0,1]) inside the square [i,i+1] x [j,j+1].
double overlap(double x0, double y0, double x1, double y1, int i, int j) {
  double lo = 0.0, hi = 1.0;
  const double p[2] = {x0, y0}, d[2] = {x1 - x0, y1 - y0}, a[2] = {double(i), double(j)};
  for (int ax = 0; ax < 2; ++ax) {
    if (d[ax] == 0.0) {
      if (p[ax] <= a[ax] || p[ax] >= a[ax] + 1.0) return 0.0;
      continue;
    }
    double t0 = (a[ax] - p[ax]) / d[ax], t1 = (a[ax] + 1.0 - p[ax]) / d[ax];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return hi - lo;
}

TEST(OccupancyGrid, RayCarvesExactlyTheCellsItsSegmentCrosses) {
  OccupancyConfig c;
  c.resolution_m = 0.25f;
  c.width_m = c.height_m = 20.0f;
  c.origin_x_m = c.origin_y_m = -10.0f;
  c.max_ray_m = 100.0f;
  test::TestRng rng(11);
  const int n = 80;
  for (int r = 0; r < 300; ++r) {
    OccupancyGrid g(c);
    const int i0 = static_cast<int>(rng.next() % n), j0 = static_cast<int>(rng.next() % n);
    // Shallow, steep, diagonal and long rays all come up; a third are exact diagonals.
    int i1 = static_cast<int>(rng.next() % n), j1 = static_cast<int>(rng.next() % n);
    if (r % 3 == 0) {
      const int len = std::min(std::min(n - 1 - i0, n - 1 - j0), static_cast<int>(rng.next() % 40));
      i1 = i0 + len;
      j1 = j0 + len;
    }
    const auto world = [&](int cell) { return (static_cast<float>(cell) + rng.uniform(0.2f, 0.8f)) * 0.25f - 10.0f; };
    const float sx = world(i0), sy = world(j0), px = world(i1), py = world(j1);
    EXPECT_EQ(frame(g, {}, {{px, py}}, {}, sx, sy), Status::kOk);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const bool crosses = overlap(i0 + 0.5, j0 + 0.5, i1 + 0.5, j1 + 0.5, i, j) > 1e-9;
        ASSERT_EQ(g.state(i, j) == CellState::kFree, crosses)
            << "ray (" << i0 << "," << j0 << ")->(" << i1 << "," << j1 << ") cell " << i << "," << j;
      }
    }
  }
}

// Every cell of the moved window holds what the old window held at the same world position, or
// unknown where the old window did not reach.
void expect_shifted(const OccupancyGrid& g, const GridGeometry& old_geo, const std::vector<std::int8_t>& old_ev) {
  const GridGeometry& geo = g.geometry();
  int kept = 0;
  for (int j = 0; j < geo.height; ++j) {
    for (int i = 0; i < geo.width; ++i) {
      float x, y;
      geo.cell_center(i, j, &x, &y);
      int oi, oj;
      const std::int8_t want = old_geo.world_to_cell(x, y, &oi, &oj) ? old_ev[old_geo.index(oi, oj)] : 0;
      kept += old_geo.world_to_cell(x, y, &oi, &oj) ? 1 : 0;
      ASSERT_EQ(g.evidence().at(i, j), want) << i << "," << j;
    }
  }
  EXPECT_GT(kept, 0);
}

TEST(OccupancyGrid, RollingWindowRecentersAndKeepsEvidenceAtItsWorldPosition) {
  OccupancyConfig c;
  c.rolling = true;
  c.width_m = c.height_m = 10.0f;
  OccupancyGrid g(c);
  EXPECT_NEAR(g.geometry().origin_x_m, -5.0f, 1e-5f);
  test::TestRng rng(5);
  XY obs, floor;
  for (int k = 0; k < 300; ++k) obs.emplace_back(rng.uniform(-4.9f, 4.9f), rng.uniform(-4.9f, 4.9f));
  for (int k = 0; k < 300; ++k) floor.emplace_back(rng.uniform(-4.9f, 4.9f), rng.uniform(-4.9f, 4.9f));
  EXPECT_EQ(frame(g, {{1.55f, 0.55f}}, {{-4.55f, 0.55f}}), Status::kOk);
  EXPECT_EQ(frame(g, obs, floor), Status::kOk);
  const std::int8_t hit_ev = evidence_at(g, 1.55f, 0.55f);
  ASSERT_EQ(state_at(g, -4.45f, 0.55f), CellState::kFree);

  GridGeometry old_geo = g.geometry();
  std::vector<std::int8_t> old_ev = evidence_copy(g);
  ASSERT_EQ(g.recenter(Pose2{2.34f, -1.27f, 0.3f}), Status::kOk);
  // Robot cell (23, -13) sits at window cell (50, 50).
  EXPECT_NEAR(g.geometry().origin_x_m, -2.7f, 1e-4f);
  EXPECT_NEAR(g.geometry().origin_y_m, -6.3f, 1e-4f);
  expect_shifted(g, old_geo, old_ev);
  EXPECT_EQ(evidence_at(g, 1.55f, 0.55f), hit_ev);
  EXPECT_EQ(state_at(g, 7.0f, -6.0f), CellState::kUnknown);

  // Back the other way: what left the window is forgotten, what stayed is kept.
  old_geo = g.geometry();
  old_ev = evidence_copy(g);
  ASSERT_EQ(g.recenter(Pose2{-0.04f, 0.02f, 0.0f}), Status::kOk);
  expect_shifted(g, old_geo, old_ev);
  EXPECT_EQ(state_at(g, -4.45f, 0.55f), CellState::kUnknown);
  EXPECT_EQ(evidence_at(g, 1.55f, 0.55f), hit_ev);

  // The trinary view follows the window.
  StateGrid s(g.geometry());
  ASSERT_EQ(g.to_states(&s), Status::kOk);
  EXPECT_FLOAT_EQ(s.geometry().origin_x_m, g.geometry().origin_x_m);
  int i, j;
  ASSERT_TRUE(s.geometry().world_to_cell(1.55f, 0.55f, &i, &j));
  EXPECT_EQ(s.at(i, j), CellState::kOccupied);

  // A jump farther than the window forgets everything.
  ASSERT_EQ(g.recenter(Pose2{50.0f, 0.0f, 0.0f}), Status::kOk);
  for (std::size_t k = 0; k < g.evidence().size(); ++k) ASSERT_EQ(g.evidence()[k], 0);
}

TEST(OccupancyGrid, RecenterIsRefusedOnAFixedMap) {
  OccupancyGrid g(OccupancyConfig{});
  EXPECT_EQ(g.recenter(Pose2{1.0f, 1.0f, 0.0f}), Status::kInvalidArgument);
  EXPECT_FLOAT_EQ(g.geometry().origin_x_m, -20.0f);
}

TEST(OccupancyGrid, LoadPriorThenToStatesIsEqualCellForCell) {
  const OccupancyConfig c;
  OccupancyGrid g(c);
  StateGrid rec(g.geometry());
  test::TestRng rng(9);
  for (std::size_t k = 0; k < rec.size(); ++k) rec[k] = static_cast<CellState>(rng.next() % 3);
  PriorStats ps;
  ASSERT_EQ(g.load_prior(rec, &ps), Status::kOk);
  EXPECT_EQ(ps.cells_loaded, rec.size());
  EXPECT_EQ(ps.recorded_cells_outside, 0u);
  StateGrid out(g.geometry());
  ASSERT_EQ(g.to_states(&out), Status::kOk);
  for (std::size_t k = 0; k < rec.size(); ++k) {
    ASSERT_EQ(out[k], rec[k]) << k;
    const int want =
        rec[k] == CellState::kOccupied ? c.evidence_max : (rec[k] == CellState::kFree ? c.evidence_min : 0);
    ASSERT_EQ(g.evidence()[k], want) << k;
  }
}

TEST(OccupancyGrid, PriorWithAnotherExtentOnTheSameLatticeCopiesTheOverlap) {
  OccupancyConfig c;
  c.width_m = c.height_m = 4.0f;
  c.origin_x_m = c.origin_y_m = -2.0f;
  OccupancyGrid g(c);
  EXPECT_EQ(frame(g, {{1.05f, 1.05f}}, {}), Status::kOk);  // replaced by the load
  GridGeometry rg;
  rg.width = 30;
  rg.height = 10;
  rg.resolution_m = 0.1f;
  rg.origin_x_m = -0.5f;  // cells 15..44 of the grid along x, 5 of them beyond it
  rg.origin_y_m = -2.3f;  // rows -3..6: 3 below it
  StateGrid rec(rg);
  rec.fill(CellState::kOccupied);
  PriorStats ps;
  ASSERT_EQ(g.load_prior(rec, &ps), Status::kOk);
  EXPECT_EQ(ps.cells_loaded, 25u * 7u);
  EXPECT_EQ(ps.recorded_cells_outside, 300u - 25u * 7u);
  for (int j = 0; j < 40; ++j) {
    for (int i = 0; i < 40; ++i) {
      const bool inside = i >= 15 && j <= 6;
      ASSERT_EQ(g.state(i, j), inside ? CellState::kOccupied : CellState::kUnknown) << i << "," << j;
    }
  }
}

TEST(OccupancyGrid, PriorOfAnotherResolutionRotationOrLatticeIsRefusedAndChangesNothing) {
  OccupancyGrid g(OccupancyConfig{});
  EXPECT_EQ(frame(g, {{1.05f, 1.05f}}, {{-1.0f, 0.5f}}), Status::kOk);
  const std::vector<std::int8_t> before = evidence_copy(g);
  GridGeometry base = g.geometry();
  for (int variant = 0; variant < 3; ++variant) {
    GridGeometry rg = base;
    if (variant == 0) rg.resolution_m = 0.05f;
    if (variant == 1) rg.origin_yaw_rad = 0.1f;
    if (variant == 2) rg.origin_x_m += 0.05f;  // half a cell off the lattice
    StateGrid rec(rg);
    rec.fill(CellState::kFree);
    EXPECT_EQ(g.load_prior(rec), Status::kInvalidArgument) << variant;
  }
  EXPECT_EQ(evidence_copy(g), before);
}

TEST(OccupancyGrid, InvalidConfigIsRefusedWithTheFieldNamed) {
  EXPECT_FALSE(validate(OccupancyConfig{}));
  struct Case {
    void (*mutate)(OccupancyConfig&);
    const char* field;
  };
  const Case cases[] = {
      {[](OccupancyConfig& c) { c.resolution_m = 0.0f; }, "resolution_m"},
      {[](OccupancyConfig& c) { c.resolution_m = std::nanf(""); }, "resolution_m"},
      {[](OccupancyConfig& c) { c.width_m = -1.0f; }, "width_m"},
      {[](OccupancyConfig& c) { c.width_m = 0.01f; }, "width_m"},  // rounds to no cell
      {[](OccupancyConfig& c) { c.width_m = 1000.0f; }, "width_m"},
      {[](OccupancyConfig& c) { c.height_m = INFINITY; }, "height_m"},
      {[](OccupancyConfig& c) { c.width_m = c.height_m = 800.0f; }, "height_m"},  // too many cells
      {[](OccupancyConfig& c) { c.origin_x_m = std::nanf(""); }, "origin_x_m"},
      {[](OccupancyConfig& c) { c.origin_y_m = INFINITY; }, "origin_y_m"},
      {[](OccupancyConfig& c) { c.evidence_min = 0; }, "evidence_min"},
      {[](OccupancyConfig& c) { c.evidence_min = -128; }, "evidence_min"},
      {[](OccupancyConfig& c) { c.evidence_max = 128; }, "evidence_max"},
      {[](OccupancyConfig& c) { c.occupied_above = c.evidence_max; }, "occupied_above"},
      {[](OccupancyConfig& c) { c.occupied_above = -1; }, "occupied_above"},
      {[](OccupancyConfig& c) { c.free_below = 1; }, "free_below"},
      {[](OccupancyConfig& c) { c.free_below = c.evidence_min; }, "free_below"},
      {[](OccupancyConfig& c) { c.hit = 0; }, "hit"},
      {[](OccupancyConfig& c) { c.min_support = 0; }, "min_support"},
      {[](OccupancyConfig& c) { c.min_support = 256; }, "min_support"},
      {[](OccupancyConfig& c) { c.full_weight_range_m = -1.0f; }, "full_weight_range_m"},
      {[](OccupancyConfig& c) { c.miss = 0; }, "miss"},
      {[](OccupancyConfig& c) { c.max_ray_m = 0.0f; }, "max_ray_m"},
      {[](OccupancyConfig& c) { c.max_ray_m = 2000.0f; }, "max_ray_m"},
      {[](OccupancyConfig& c) { c.decay_interval_s = -1.0f; }, "decay_interval_s"},
  };
  for (const Case& k : cases) {
    OccupancyConfig c;
    k.mutate(c);
    const char* f = validate(c).field;
    ASSERT_NE(f, nullptr) << k.field;
    EXPECT_STREQ(f, k.field);
  }
  OccupancyConfig rolling;
  rolling.rolling = true;
  rolling.origin_x_m = std::nanf("");  // unused by a rolling window
  EXPECT_FALSE(validate(rolling));

  OccupancyConfig bad;
  bad.miss = 0;
  OccupancyGrid g(bad);
  EXPECT_FALSE(g.ready());
  EXPECT_EQ(frame(g, {{1.0f, 0.0f}}, {}), Status::kInvalidArgument);
  StateGrid s(GridGeometry{4, 4});
  EXPECT_EQ(g.to_states(&s), Status::kInvalidArgument);
}

TEST(OccupancyGrid, InvalidFrameInputsAreRefusedAndChangeNothing) {
  OccupancyGrid g(OccupancyConfig{});
  EXPECT_EQ(frame(g, {{1.05f, 1.05f}}, {{-1.0f, 0.5f}}), Status::kOk);
  const std::vector<std::int8_t> before = evidence_copy(g);
  const float nan = std::nanf("");
  EXPECT_EQ(frame(g, {{2.0f, 0.0f}}, {}, Pose2{nan, 0.0f, 0.0f}), Status::kInvalidArgument);
  EXPECT_EQ(frame(g, {{2.0f, 0.0f}}, {}, Pose2{0.0f, 0.0f, INFINITY}), Status::kInvalidArgument);
  EXPECT_EQ(frame(g, {{2.0f, 0.0f}}, {}, {}, nan, 0.0f), Status::kInvalidArgument);
  EXPECT_EQ(frame(g, {{2.0f, 0.0f}}, {}, {}, 0.0f, 0.0f, -0.1f), Status::kInvalidArgument);
  cloud::CloudView no_xy;
  no_xy.size = 3;
  EXPECT_EQ(g.integrate(no_xy, none().view(), Pose2{}, 0.0f, 0.0f, 0.0f), Status::kInvalidArgument);
  EXPECT_EQ(evidence_copy(g), before);
}

TEST(OccupancyGrid, ToStatesRefusesAnUndersizedOutput) {
  OccupancyGrid g(OccupancyConfig{});
  StateGrid small(GridGeometry{10, 10});
  EXPECT_EQ(g.to_states(&small), Status::kCapacityExceeded);
  EXPECT_EQ(g.to_states(nullptr), Status::kInvalidArgument);
}

// Obstacle support: a cell takes a hit only from a frame with min_support points in it; a cell
// with fewer takes neither a hit nor a miss (the ray to a farther point crosses it unharmed).
TEST(OccupancyGrid, ACellTakesAHitOnlyWithEnoughPointsInOneFrame) {
  OccupancyConfig c;
  c.min_support = 3;
  OccupancyGrid g(c);
  UpdateStats st;
  // Two points in the cell at x 2.05 and three in the one at x 3.05, in line with the sensor.
  ASSERT_EQ(frame(g, {{2.02f, 0.05f}, {2.08f, 0.05f}, {3.02f, 0.05f}, {3.05f, 0.05f}, {3.08f, 0.05f}}, {}, {}, 0.f, 0.f,
                  0.f, &st),
            Status::kOk);
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), 0);      // too little support: no hit, and no miss
  EXPECT_EQ(evidence_at(g, 3.05f, 0.05f), c.hit);  // enough
  EXPECT_EQ(evidence_at(g, 1.05f, 0.05f), -c.miss);  // the ray still carves before them
  EXPECT_EQ(st.hit_cells, 1u);
  EXPECT_EQ(st.weak_cells, 1u);
  OccupancyGrid one(OccupancyConfig{});  // the default (1): any point hits
  ASSERT_EQ(frame(one, {{2.02f, 0.05f}}, {}), Status::kOk);
  EXPECT_EQ(state_at(one, 2.05f, 0.05f), CellState::kOccupied);
}

// Evidence over frames (hit 4, occupied above 7): one frame does not occupy a cell, two do; an
// established obstacle survives a frame whose rays cross it (a bad frame), and a new obstacle
// shows up on its second frame.
TEST(OccupancyGrid, OneFrameNeitherCreatesNorErasesAnObstacleWhenEvidenceAccumulates) {
  OccupancyConfig c;
  c.hit = 4;
  c.occupied_above = 7;
  ASSERT_FALSE(validate(c));
  OccupancyGrid g(c);
  ASSERT_EQ(frame(g, {{2.05f, 0.05f}}, {}), Status::kOk);
  EXPECT_EQ(state_at(g, 2.05f, 0.05f), CellState::kUnknown);  // a single (perhaps bad) frame
  ASSERT_EQ(frame(g, {{2.05f, 0.05f}}, {}), Status::kOk);
  EXPECT_EQ(state_at(g, 2.05f, 0.05f), CellState::kOccupied);
  for (int k = 0; k < 6; ++k) ASSERT_EQ(frame(g, {{2.05f, 0.05f}}, {}), Status::kOk);
  ASSERT_EQ(evidence_at(g, 2.05f, 0.05f), 32);
  ASSERT_EQ(frame(g, {}, {{4.05f, 0.05f}}), Status::kOk);  // a bad frame: the ray passes through it
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), 32 - c.miss);
  EXPECT_EQ(state_at(g, 2.05f, 0.05f), CellState::kOccupied);
  // Free space that a single frame of false points lands on stays unoccupied.
  for (int k = 0; k < 3; ++k) ASSERT_EQ(frame(g, {}, {{1.05f, 1.05f}}), Status::kOk);
  ASSERT_EQ(frame(g, {{1.05f, 1.05f}}, {}), Status::kOk);
  EXPECT_EQ(state_at(g, 1.05f, 1.05f), CellState::kUnknown);
}

// Distance weighting: within full_weight_range_m a hit adds `hit`; at r beyond it
// round(hit * (range / r)^2), at least 1.
TEST(OccupancyGrid, HitsWeighLessWithDistanceBeyondTheFullWeightRange) {
  OccupancyConfig c;
  c.hit = 8;
  c.full_weight_range_m = 1.0f;
  OccupancyGrid g(c);
  // Cell centres at 0.5 m, 2 m (8 / 4 = 2) and 5 m (8 / 25 = 0.32: the floor of 1); the sensor
  // at the grid's cell centre (0.05, 0.05).
  ASSERT_EQ(frame(g, {{0.55f, 0.05f}, {0.05f, 2.05f}, {5.05f, 0.05f}}, {}, {}, 0.05f, 0.05f), Status::kOk);
  EXPECT_EQ(evidence_at(g, 0.55f, 0.05f), 8);
  EXPECT_EQ(evidence_at(g, 0.05f, 2.05f), 2);
  EXPECT_EQ(evidence_at(g, 5.05f, 0.05f), 1);
}

TEST(OccupancyGrid, UnobservedEvidenceDecaysTowardUnknownOneUnitPerInterval) {
  OccupancyConfig c;
  c.decay_interval_s = 1.0f;
  OccupancyGrid g(c);
  EXPECT_EQ(frame(g, {{2.05f, 0.05f}}, {{-1.05f, 0.05f}}), Status::kOk);  // hit = 8 at x 2.05, -4 at x -1.05
  ASSERT_EQ(evidence_at(g, 2.05f, 0.05f), c.hit);
  ASSERT_EQ(evidence_at(g, -1.05f, 0.05f), -c.miss);
  // Quarter-second frames that observe something else (a ray along -y).
  const XY elsewhere = {{0.05f, -3.05f}};
  for (int q = 1; q <= 4 * 12; ++q) {
    UpdateStats st;
    EXPECT_EQ(frame(g, {}, elsewhere, {}, 0.0f, 0.0f, 0.25f, &st), Status::kOk);
    const int secs = q / 4;
    EXPECT_EQ(st.decay_steps, q % 4 == 0 ? 1u : 0u);
    const int occ = std::max(0, c.hit - secs), fre = std::min(0, -c.miss + secs);
    ASSERT_EQ(evidence_at(g, 2.05f, 0.05f), occ) << q;
    ASSERT_EQ(evidence_at(g, -1.05f, 0.05f), fre) << q;
    EXPECT_EQ(state_at(g, 2.05f, 0.05f), expected_state(c, occ)) << q;
    EXPECT_EQ(state_at(g, -1.05f, 0.05f), expected_state(c, fre)) << q;
    if (q == 4 * (c.hit - c.occupied_above)) {
      EXPECT_EQ(g.last_change().changed_cells, 1u);  // the decayed hit left occupied this frame
    }
  }
  // The cells observed every frame did not decay: they kept falling to the clamp.
  EXPECT_EQ(evidence_at(g, 0.05f, -2.05f), c.evidence_min);
  EXPECT_EQ(state_at(g, 2.05f, 0.05f), CellState::kUnknown);  // rests at unknown, not free
}

TEST(OccupancyGrid, DecayReturnsToTheRecordedPriorAndNeedsTime) {
  OccupancyConfig c;
  c.decay_interval_s = 0.5f;
  OccupancyGrid g(c);
  StateGrid rec(g.geometry());
  rec.fill(CellState::kUnknown);
  int i, j;
  ASSERT_TRUE(g.geometry().world_to_cell(2.05f, 0.05f, &i, &j));
  rec.at(i, j) = CellState::kOccupied;
  ASSERT_EQ(g.load_prior(rec), Status::kOk);
  for (int k = 0; k < 20; ++k) EXPECT_EQ(frame(g, {}, {{4.05f, 0.05f}}), Status::kOk);  // seen through, no time passes
  ASSERT_EQ(evidence_at(g, 2.05f, 0.05f), c.evidence_min);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(frame(g, {}, {}), Status::kOk);  // dt = 0: no decay
  ASSERT_EQ(evidence_at(g, 2.05f, 0.05f), c.evidence_min);
  EXPECT_EQ(frame(g, {}, {}, {}, 0.0f, 0.0f, 0.5f * 10.0f), Status::kOk);
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), c.evidence_min + 10);
  EXPECT_EQ(frame(g, {}, {}, {}, 0.0f, 0.0f, 1000.0f), Status::kOk);  // long enough to get all the way back
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), c.evidence_max);
  EXPECT_EQ(state_at(g, 3.05f, 0.05f), CellState::kUnknown);  // no prior there: back to unknown
}

TEST(OccupancyGrid, NoDecayWhenItIsOff) {
  OccupancyGrid g(OccupancyConfig{});
  EXPECT_EQ(frame(g, {{2.05f, 0.05f}}, {}), Status::kOk);
  UpdateStats st;
  for (int k = 0; k < 10; ++k) EXPECT_EQ(frame(g, {}, {}, {}, 0.0f, 0.0f, 100.0f, &st), Status::kOk);
  EXPECT_EQ(st.decay_steps, 0u);
  EXPECT_EQ(evidence_at(g, 2.05f, 0.05f), OccupancyConfig{}.hit);
}

TEST(OccupancyGrid, FrameStampsKeepWorkingPastTheirWrap) {
  // Frames alternate between an obstacle in a cell and a ray through it; every frame must update
  // the cell exactly once, across many wraps of the 16-bit frame stamps.
  OccupancyConfig c;
  c.width_m = c.height_m = 1.0f;
  c.origin_x_m = c.origin_y_m = -0.5f;
  OccupancyGrid g(c);
  const cloud::PointCloud o = cloud_xy({{0.25f, 0.05f}, {0.26f, 0.06f}}), f = cloud_xy({{0.45f, 0.05f}});
  int want = 0;
  for (int k = 0; k < 70000; ++k) {
    const bool hit = k % 3 == 0;
    EXPECT_EQ(g.integrate(hit ? o.view() : none().view(), hit ? none().view() : f.view(), Pose2{}, 0.0f, 0.0f, 0.0f), Status::kOk);
    want = hit ? std::min(std::max(want, 0) + c.hit, c.evidence_max) : std::max(want - c.miss, c.evidence_min);
    ASSERT_EQ(evidence_at(g, 0.25f, 0.05f), want) << "frame " << k;
  }
}

TEST(OccupancyGrid, HundredIntegrateAndRecenterCallsAllocateNothing) {
  ASSERT_TRUE(hal::alloc_guard::active());
  OccupancyConfig c;
  c.rolling = true;
  c.width_m = c.height_m = 20.0f;
  c.decay_interval_s = 0.1f;
  OccupancyGrid g(c);
  test::TestRng rng(1);
  XY obs, floor;
  for (int k = 0; k < 2000; ++k) obs.emplace_back(rng.uniform(0.5f, 9.0f), rng.uniform(-4.0f, 4.0f));
  for (int k = 0; k < 8000; ++k) floor.emplace_back(rng.uniform(0.3f, 7.0f), rng.uniform(-3.0f, 3.0f));
  const cloud::PointCloud o = cloud_xy(obs), f = cloud_xy(floor);
  StateGrid states(g.geometry());
  std::uint32_t hits = 0, shifts = 0;
  hal::alloc_guard::Scope guard;
  for (int k = 0; k < 100; ++k) {
    const Pose2 pose{0.07f * static_cast<float>(k), 0.03f * static_cast<float>(k), 0.02f * static_cast<float>(k)};
    const float before = g.geometry().origin_x_m;
    EXPECT_EQ(g.recenter(pose), Status::kOk);
    shifts += g.geometry().origin_x_m != before ? 1u : 0u;
    UpdateStats st;
    EXPECT_EQ(g.integrate(o.view(), f.view(), pose, 0.25f, 0.0f, 0.05f, &st), Status::kOk);
    hits += st.hit_cells;
    EXPECT_EQ(g.to_states(&states), Status::kOk);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(hits, 0u);
  EXPECT_GT(shifts, 50u);
}

// A box dropped in space already seen free is seen from one side: the free cells beside and
// behind its face that the frame did not observe are no longer known free (stale_radius_m).
TEST(OccupancyGrid, FreeSpaceBesideANewObstacleIsStaleUntilObservedAgain) {
  for (const float radius : {0.4f, 0.0f}) {
    SCOPED_TRACE(radius);
    OccupancyConfig c;
    c.stale_radius_m = radius;
    OccupancyGrid g(c);
    ASSERT_TRUE(g.ready());
    XY floor;
    for (int i = 0; i <= 10; ++i) {
      for (int j = -5; j <= 5; ++j) floor.emplace_back(1.05f + 0.1f * static_cast<float>(i), 0.05f + 0.1f * static_cast<float>(j));
    }
    ASSERT_EQ(frame(g, {}, floor), Status::kOk);
    ASSERT_EQ(state_at(g, 1.45f, 0.05f), CellState::kFree);
    // The box's face at x = 1.25, y -0.15 .. 0.15, faces the robot at the origin.
    XY face;
    for (int j = -1; j <= 1; ++j) face.emplace_back(1.25f, 0.05f + 0.1f * static_cast<float>(j));
    UpdateStats st;
    ASSERT_EQ(frame(g, face, {}, {}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
    ASSERT_EQ(state_at(g, 1.25f, 0.05f), CellState::kOccupied);
    const bool on = radius > 0.0f;
    // Behind the face (occluded) and beside it (no ray this frame), within 0.4 m: stale.
    for (const auto& [x, y] : XY{{1.35f, 0.05f}, {1.55f, -0.05f}, {1.25f, 0.45f}, {1.45f, -0.25f}}) {
      EXPECT_EQ(state_at(g, x, y), on ? CellState::kUnknown : CellState::kFree) << x << "," << y;
      int i, j;
      ASSERT_TRUE(g.geometry().world_to_cell(x, y, &i, &j));
      EXPECT_EQ(g.stale(i, j), on) << x << "," << y;
    }
    // In front, on this frame's rays: still free; farther than the radius: still free.
    for (const auto& [x, y] : XY{{1.15f, 0.05f}, {0.85f, 0.05f}, {1.95f, 0.05f}, {1.75f, 0.35f}}) {
      EXPECT_EQ(state_at(g, x, y), CellState::kFree) << x << "," << y;
      int i, j;
      ASSERT_TRUE(g.geometry().world_to_cell(x, y, &i, &j));
      EXPECT_FALSE(g.stale(i, j)) << x << "," << y;
    }
    EXPECT_EQ(st.staled_cells > 0, on);
    EXPECT_GE(g.last_change().changed_cells, 1u + st.staled_cells);  // the face and the stale cells
    // The same face again: nothing new turns occupied, nothing more turns stale.
    ASSERT_EQ(frame(g, face, {}, {}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
    EXPECT_EQ(st.staled_cells, 0u);
    // Seen again, from beside the box (robot at (1.55, -1.0) facing +y: the floor point 0.95 m
    // ahead): one miss makes it free (0 - miss), and no longer stale.
    ASSERT_EQ(frame(g, {}, XY{{0.95f, 0.0f}}, Pose2{1.55f, -1.0f, 1.5707963f}), Status::kOk);
    int i, j;
    ASSERT_TRUE(g.geometry().world_to_cell(1.55f, -0.05f, &i, &j));
    EXPECT_EQ(g.state(i, j), CellState::kFree);
    EXPECT_FALSE(g.stale(i, j));
    ASSERT_TRUE(g.geometry().world_to_cell(1.35f, 0.05f, &i, &j));
    EXPECT_EQ(g.stale(i, j), on);  // not seen by that frame
  }
}

// An obstacle found where the map knew nothing (its cells unknown until now) is no change in the
// world: the free cells around it stay known free.
TEST(OccupancyGrid, AnObstacleFoundInUnseenSpaceStalesNothing) {
  OccupancyConfig c;
  c.stale_radius_m = 0.4f;
  OccupancyGrid g(c);
  XY floor;
  for (int i = 0; i <= 10; ++i) {
    for (int j = -5; j <= 5; ++j) floor.emplace_back(1.05f + 0.1f * static_cast<float>(i), 0.05f + 0.1f * static_cast<float>(j));
  }
  ASSERT_EQ(frame(g, {}, floor), Status::kOk);  // free up to x = 2.1
  ASSERT_EQ(state_at(g, 2.25f, 0.05f), CellState::kUnknown);
  UpdateStats st;
  ASSERT_EQ(frame(g, XY{{2.25f, 0.05f}, {2.25f, 0.15f}}, {}, {}, 0.0f, 0.0f, 0.0f, &st), Status::kOk);
  ASSERT_EQ(state_at(g, 2.25f, 0.05f), CellState::kOccupied);
  EXPECT_EQ(st.staled_cells, 0u);
  EXPECT_EQ(state_at(g, 2.05f, 0.45f), CellState::kFree);  // 0.32 m away, not observed by that frame
  EXPECT_EQ(state_at(g, 2.05f, -0.25f), CellState::kFree);
}

// With evidence that accumulates (the run's map: hit 4, miss 2, occupied above 5), one weak hit or
// miss leaves a stale cell unknown: it stays stale until it is free or occupied again.
TEST(OccupancyGrid, AStaleCellStaysStaleUntilItsEvidenceIsDecided) {
  OccupancyConfig c;
  c.hit = 4;
  c.miss = 2;
  c.occupied_above = 5;
  c.stale_radius_m = 0.4f;
  OccupancyGrid g(c);
  XY floor;
  for (int i = 0; i <= 6; ++i) floor.emplace_back(1.05f + 0.1f * static_cast<float>(i), 0.05f);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(frame(g, {}, floor), Status::kOk);  // -6: free
  const XY face{{1.25f, 0.05f}};
  for (int k = 0; k < 2; ++k) ASSERT_EQ(frame(g, face, {}), Status::kOk);  // 0 + 4 + 4 > 5: occupied
  ASSERT_EQ(state_at(g, 1.25f, 0.05f), CellState::kOccupied);
  int i, j;
  ASSERT_TRUE(g.geometry().world_to_cell(1.45f, 0.05f, &i, &j));
  ASSERT_TRUE(g.stale(i, j));
  // Seen from above the box (robot at (1.45, 1.0) facing -y): one miss, 0 - 2: unknown, still stale.
  const Pose2 beside{1.45f, 1.0f, -1.5707963f};
  ASSERT_EQ(frame(g, {}, XY{{0.95f, 0.0f}}, beside), Status::kOk);
  EXPECT_EQ(g.state(i, j), CellState::kUnknown);
  EXPECT_TRUE(g.stale(i, j));
  ASSERT_EQ(frame(g, {}, XY{{0.95f, 0.0f}}, beside), Status::kOk);  // -4: free
  EXPECT_EQ(g.state(i, j), CellState::kFree);
  EXPECT_FALSE(g.stale(i, j));
  // One hit on another stale cell (0 + 4, unknown): still stale; a second occupies it.
  ASSERT_TRUE(g.geometry().world_to_cell(1.55f, 0.05f, &i, &j));
  ASSERT_TRUE(g.stale(i, j));
  ASSERT_EQ(frame(g, {}, XY{{1.55f, 0.05f}}), Status::kOk);  // a floor point there: one miss first
  ASSERT_TRUE(g.stale(i, j));
  const XY hit{{0.95f, 0.0f}};
  const Pose2 facing{0.6f, 0.05f, 0.0f};
  ASSERT_EQ(frame(g, hit, {}, facing), Status::kOk);
  EXPECT_EQ(g.state(i, j), CellState::kUnknown);
  EXPECT_TRUE(g.stale(i, j));
  ASSERT_EQ(frame(g, hit, {}, facing), Status::kOk);
  EXPECT_EQ(g.state(i, j), CellState::kOccupied);
  EXPECT_FALSE(g.stale(i, j));
}

}  // namespace
}  // namespace stereonav::map
