// The simulated world: boxes appearing at their time, movers along their path, true clearance.
#include <gtest/gtest.h>

#include "stereonav/sim/sim_world.h"

namespace stereonav::sim {
namespace {

WorldBox box(float x0, float y0, float x1, float y1, float h, double appear = 0.0) {
  WorldBox b;
  b.box.min_m = {x0, y0, 0.f};
  b.box.max_m = {x1, y1, h};
  b.appear_s = appear;
  return b;
}

TEST(SimWorld, ABoxExistsFromItsAppearTimeOn) {
  Scenario s;
  s.boxes.push_back(box(0, 0, 1, 1, 1));
  s.boxes.push_back(box(5, 0, 6, 1, 1, 9.0));
  World w(s);
  w.update(8.9);
  EXPECT_EQ(w.box_count(), 1u);
  w.update(9.0);
  EXPECT_EQ(w.box_count(), 2u);
  w.update(1.0);  // time is a parameter: going back removes it again
  EXPECT_EQ(w.box_count(), 1u);
}

TEST(SimWorld, ClearanceIsTheFootprintDistanceToTheNearestBoxBelowTheRobotsHeight) {
  Scenario s;
  s.boxes.push_back(box(2, -1, 3, 1, 1));
  s.boxes.push_back(box(-3, -1, -2, 1, 1));
  s.boxes.back().box.min_m.z() = 1.0f;  // a shelf above a 0.6 m robot: passes over it
  World w(s);
  EXPECT_NEAR(w.clearance_m(0.f, 0.f, 0.25f, 0.6f), 2.0f - 0.25f, 1e-6f);
  EXPECT_NEAR(w.clearance_m(2.5f, 1.5f, 0.25f, 0.6f), 0.25f, 1e-6f);
  EXPECT_LT(w.clearance_m(2.5f, 0.f, 0.25f, 0.6f), 0.f);  // inside: overlap
  EXPECT_NEAR(w.clearance_m(3.3f, 1.4f, 0.f, 0.6f), 0.5f, 1e-6f);  // corner: Euclidean
}

TEST(SimWorld, AMoverFollowsItsPathAtItsSpeedAndBouncesBack) {
  Scenario s;
  MovingBox m;
  m.path_x_m = {0.f, 2.f};
  m.path_y_m = {0.f, 0.f};
  m.speed_mps = 1.f;
  m.start_s = 1.0;
  m.size_x_m = m.size_y_m = 0.2f;
  s.movers.push_back(m);
  World w(s);
  auto centre_x = [&](double t) {
    w.update(t);
    return 0.5f * (w.boxes()[0].box.min_m.x() + w.boxes()[0].box.max_m.x());
  };
  EXPECT_NEAR(centre_x(0.5), 0.f, 1e-5f);  // not started
  EXPECT_NEAR(centre_x(2.5), 1.5f, 1e-5f);
  EXPECT_NEAR(centre_x(4.0), 1.0f, 1e-5f);  // 3 m along a 2 m path: back at 1 m
  s.movers[0].bounce = false;
  World once(s);
  once.update(10.0);
  EXPECT_NEAR(0.5f * (once.boxes()[0].box.min_m.x() + once.boxes()[0].box.max_m.x()), 2.f, 1e-5f);
}

}  // namespace
}  // namespace stereonav::sim
