// The map scored against the world: precision over occupied cells, recall over seen boundary cells.
#include <gtest/gtest.h>

#include <cmath>

#include "stereonav/sim/map_truth.h"

namespace stereonav::sim {
namespace {

WorldBox box(float x0, float y0, float x1, float y1, float z0, float z1) {
  WorldBox b;
  b.box.min_m = {x0, y0, z0};
  b.box.max_m = {x1, y1, z1};
  return b;
}

// A 0.6 m thick wall across x = 2.0 .. 2.6 and a shelf (bottom at 1 m: passes over a 0.6 m robot)
// in front of it; the lattice: x 0 .. 3 m, y -0.5 .. 0.5 m at 0.1 m (30 x 10 cells).
struct Fixture {
  Scenario s;
  map::GridGeometry g;
  Fixture() {
    s.boxes.push_back(box(2.0f, -3.f, 2.6f, 3.f, 0.f, 1.f));
    s.boxes.push_back(box(0.4f, -3.f, 0.8f, 3.f, 1.0f, 1.2f));
    g.width = 30;
    g.height = 10;
    g.resolution_m = 0.1f;
    g.origin_x_m = 0.f;
    g.origin_y_m = -0.5f;
  }
  MapTruthConfig config() const {
    MapTruthConfig c;
    c.view.half_fov_rad = 0.785f;
    c.view.min_range_m = 0.1f;
    c.view.max_range_m = 5.f;
    c.tolerance_m = 0.15f;
    c.robot_height_m = 0.6f;
    return c;
  }
  map::StateGrid map_free() const {
    map::StateGrid m(g);
    m.fill(map::CellState::kFree);
    return m;
  }
};

TEST(MapTruth, PrecisionAndRecallAreExactOnAConstructedWorldAndMap) {
  Fixture f;
  World w(f.s);
  MapTruth t(f.config(), f.g);
  t.observe(w, Pose2{0.f, 0.f, 0.f});
  map::StateGrid m = f.map_free();
  // Column 19 (centres x = 1.95, 0.05 before the wall): rows 0..5 occupied (true obstacles).
  for (int j = 0; j <= 5; ++j) m.at(19, j) = map::CellState::kOccupied;
  // Two false ones: 1.45 m and 0.95 m before the wall (the shelf above does not count).
  m.at(5, 0) = map::CellState::kOccupied;
  m.at(10, 9) = map::CellState::kOccupied;
  const MapQuality q = t.score(w, m);
  EXPECT_EQ(q.occupied_cells, 8u);
  EXPECT_EQ(q.false_occupied_cells, 2u);
  EXPECT_DOUBLE_EQ(q.precision, 0.75);
  // Seen: the wall's front boundary band, columns 19 and 20 (x = 1.95, 2.05), 10 rows each; its
  // back band (2.55, 2.65) is hidden by the wall itself. Rows 0..6 lie within 0.15 m of an occupied
  // cell (row 6 is 0.1 m from row 5, and (20, 6) 0.141 m from (19, 5)); rows 7..9 are missed.
  EXPECT_EQ(q.seen_cells, 20u);
  EXPECT_EQ(q.missed_cells, 6u);
  EXPECT_DOUBLE_EQ(q.recall, 0.7);
}

// A cell whose centre lies exactly the tolerance from a box is within it, on either side of any
// box: in floats 0.15 m from a wall face at y = -3.0 (centre -2.85) computes as 0.15000001 while
// the same distance at y = +3.0 computes as 0.14999998, and the default room's cells alongside
// its walls lie exactly there (0.1 m cells, walls on whole metres).
TEST(MapTruth, ACellCentreExactlyTheToleranceAwayIsNearOnEverySide) {
  Scenario s;
  s.boxes.push_back(box(-0.1f, -3.1f, 10.1f, -3.f, 0.f, 1.5f));  // the default room's walls
  s.boxes.push_back(box(-0.1f, 3.f, 10.1f, 3.1f, 0.f, 1.5f));
  map::GridGeometry g;
  g.width = 106;
  g.height = 66;
  g.resolution_m = 0.1f;
  g.origin_x_m = -0.3f;
  g.origin_y_m = -3.3f;
  World w(s);
  MapTruthConfig c;
  c.tolerance_m = 0.15f;
  MapTruth t(c, g);
  map::StateGrid m(g);
  m.fill(map::CellState::kFree);
  // Rows 0 and 4 (centres y = -3.25 and -2.85: 0.15 m from the lower wall's faces), rows 61 and 65
  // (2.85 and 3.25: the upper wall's), and row 33 (y = 0.05, far from both: false), at x = 4.45.
  const float expect_y[] = {-3.25f, -2.85f, 2.85f, 3.25f, 0.05f};
  int k = 0;
  for (int j : {0, 4, 61, 65, 33}) {
    m.at(47, j) = map::CellState::kOccupied;
    float x, y;
    g.grid_to_world(47.5f, static_cast<float>(j) + 0.5f, &x, &y);
    EXPECT_NEAR(y, expect_y[k++], 1e-5f);
  }
  const MapQuality q = t.score(w, m);
  EXPECT_EQ(q.occupied_cells, 5u);
  EXPECT_EQ(q.false_occupied_cells, 1u);
}

TEST(MapTruth, NothingOutsideTheViewWedgeIsSeen) {
  Fixture f;
  World w(f.s);
  {
    MapTruth t(f.config(), f.g);
    t.observe(w, Pose2{0.f, 0.f, 3.14159265f});  // facing away
    const MapQuality q = t.score(w, f.map_free());
    EXPECT_EQ(q.seen_cells, 0u);
    EXPECT_DOUBLE_EQ(q.recall, 1.0);
    EXPECT_EQ(q.occupied_cells, 0u);
    EXPECT_DOUBLE_EQ(q.precision, 1.0);
  }
  {
    MapTruthConfig c = f.config();
    c.view.max_range_m = 1.9f;  // the wall lies beyond the usable range
    MapTruth t(c, f.g);
    t.observe(w, Pose2{0.f, 0.f, 0.f});
    EXPECT_EQ(t.score(w, f.map_free()).seen_cells, 0u);
  }
  {
    // The camera 0.1 m ahead of the robot's centre, the robot 0.2 m before the wall's band: the
    // minimum range (0.5 m) hides it.
    MapTruthConfig c = f.config();
    c.view.x_m = 0.1f;
    c.view.min_range_m = 0.5f;
    MapTruth t(c, f.g);
    t.observe(w, Pose2{1.6f, 0.f, 0.f});
    EXPECT_EQ(t.score(w, f.map_free()).seen_cells, 0u);
  }
}

TEST(MapTruth, ABoxHidesWhatLiesBehindIt) {
  Fixture f;
  f.s.boxes.push_back(box(1.0f, -3.f, 1.4f, 3.f, 0.f, 0.5f));  // a low wall across the view
  World w(f.s);
  MapTruth t(f.config(), f.g);
  t.observe(w, Pose2{0.f, 0.f, 0.f});
  // Only the low wall's front band (x = 0.95, 1.05) is seen; the tall wall behind it is hidden.
  map::StateGrid m = f.map_free();
  for (int j = 0; j < 10; ++j) m.at(9, j) = map::CellState::kOccupied;
  const MapQuality q = t.score(w, m);
  EXPECT_EQ(q.seen_cells, 20u);
  EXPECT_EQ(q.missed_cells, 0u);
  EXPECT_EQ(q.false_occupied_cells, 0u);
}

}  // namespace
}  // namespace stereonav::sim
