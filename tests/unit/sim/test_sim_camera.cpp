// The simulated camera: frames on simulated time at its rate, scripted dropouts, disparity of the
// world from the robot's pose, no allocation per grab; pair mode through the module's sensor
// (reproducible per seed, no allocation per grab) with the scenario's texture strengths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/sim_camera.h"

namespace stereonav::sim {
namespace {

struct Rig {
  Rig() : world(scenario()), robot(RobotGeometry{}, {0.f, 0.f, 0.f}) {}
  static Scenario scenario() {
    Scenario s;
    WorldBox wall;
    wall.box.min_m = {3.f, -5.f, 0.f};
    wall.box.max_m = {3.2f, 5.f, 2.f};
    s.boxes.push_back(wall);
    return s;
  }
  World world;
  SimRobot robot;
  hal::FakeClock clock;
};

SimCameraConfig level_camera() {
  SimCameraConfig c;
  c.extrinsics = cloud::Extrinsics{0.5f, 0.f};  // level: the centre pixel looks straight ahead
  c.fps = 10.0;
  c.dropouts_s = {{1.0, 1.5}};
  return c;
}

TEST(SimCamera, DeliversAtItsRateOnTheInjectedClockAndNotDuringADropout) {
  Rig rig;
  SimCamera cam(level_camera(), rig.world, rig.robot, rig.clock);
  std::string err;
  ASSERT_TRUE(cam.open(&err)) << err;
  ASSERT_EQ(cam.info().kind, hal::FrameKind::kDisparity);
  hal::ImageBuffer disp(cam.info().width, cam.info().height, hal::PixelFormat::kDisparity16);
  hal::StereoFrame f;
  f.disparity = disp.view();
  ASSERT_TRUE(cam.start(&err));
  EXPECT_EQ(cam.grab(f, 0), hal::FrameStatus::kOk);
  EXPECT_EQ(cam.grab(f, 0), hal::FrameStatus::kTimeout);  // the next frame is due at 0.1 s
  int ok = 0;
  for (int k = 1; k <= 20; ++k) {  // 0.05 s steps up to 1.0 s
    rig.clock.set_ns(k * 50000000LL);
    if (cam.grab(f, 0) == hal::FrameStatus::kOk) ++ok;
  }
  EXPECT_EQ(ok, 9);  // 0.1 .. 0.9 s; 1.0 s is inside the dropout
  rig.clock.set_ns(1400000000LL);
  EXPECT_EQ(cam.grab(f, 0), hal::FrameStatus::kTimeout);
  rig.clock.set_ns(1600000000LL);
  EXPECT_EQ(cam.grab(f, 0), hal::FrameStatus::kOk);
  EXPECT_EQ(f.timestamp_ns, 1600000000LL);
}

TEST(SimCamera, DisparityShowsTheWallAtItsDistanceAndGrabsWithoutAllocating) {
  Rig rig;
  const SimCameraConfig c = level_camera();
  SimCamera cam(c, rig.world, rig.robot, rig.clock);
  std::string err;
  ASSERT_TRUE(cam.open(&err) && cam.start(&err)) << err;
  hal::ImageBuffer disp(cam.info().width, cam.info().height, hal::PixelFormat::kDisparity16);
  hal::StereoFrame f;
  f.disparity = disp.view();
  hal::alloc_guard::Scope guard;
  ASSERT_EQ(cam.grab(f, 0), hal::FrameStatus::kOk);
  EXPECT_EQ(guard.allocations(), 0u);
  // Centre pixel: the wall face at x = 3 m (camera at x = 0): d = f B / Z.
  const int u = cam.info().width / 2, v = cam.info().height / 2;
  const auto* row = reinterpret_cast<const std::uint16_t*>(disp.view().data + v * disp.view().stride);
  const double d = row[u] / c.disparity_scale;
  EXPECT_NEAR(d, c.camera.fx * c.camera.baseline_m / 3.0, 0.1);
  // Turned around, the wall is behind: nothing closer than the range (no ceiling, no walls).
  rig.robot.push(0.f, 0.f, 3.14159265f);
  rig.clock.set_ns(100000000LL);
  ASSERT_EQ(cam.grab(f, 0), hal::FrameStatus::kOk);
  EXPECT_EQ(row[u], 0u);
}

// Pair mode: grab `frames` frames 0.1 s apart; the last pair into left / right.
void grab_pairs(SimCamera& cam, hal::FakeClock& clock, int frames, hal::ImageBuffer& left, hal::ImageBuffer& right) {
  std::string err;
  ASSERT_TRUE(cam.open(&err) && cam.start(&err)) << err;
  ASSERT_EQ(cam.info().kind, hal::FrameKind::kStereoPair);
  left.allocate(cam.info().width, cam.info().height, hal::PixelFormat::kMono8);
  right.allocate(cam.info().width, cam.info().height, hal::PixelFormat::kMono8);
  hal::StereoFrame f;
  f.left = left.view();
  f.right = right.view();
  for (int k = 0; k < frames; ++k) {
    clock.set_ns(k * 100000000LL);
    hal::alloc_guard::ProcessScope guard;  // all threads: the right eye renders on the worker
    ASSERT_EQ(cam.grab(f, 0), hal::FrameStatus::kOk);
    EXPECT_EQ(guard.allocations(), 0u) << "frame " << k;
  }
}

bool same(const hal::ImageBuffer& a, const hal::ImageBuffer& b) {
  const std::size_t n = static_cast<std::size_t>(a.view().stride) * a.view().height;
  return std::equal(a.view().data, a.view().data + n, b.view().data);
}

TEST(SimCamera, PairFramesAreReproducibleForASeedAndNoisyFrameToFrame) {
  SimCameraConfig c = level_camera();
  c.pair_mode = true;
  c.dropouts_s.clear();
  hal::ImageBuffer l[4], r[4];
  {
    Rig rig;
    SimCamera cam(c, rig.world, rig.robot, rig.clock);
    grab_pairs(cam, rig.clock, 2, l[0], r[0]);
  }
  {
    Rig rig;
    SimCamera cam(c, rig.world, rig.robot, rig.clock);
    grab_pairs(cam, rig.clock, 2, l[1], r[1]);
  }
  {
    Rig rig;  // one frame fewer: frame 0's noise
    SimCamera cam(c, rig.world, rig.robot, rig.clock);
    grab_pairs(cam, rig.clock, 1, l[2], r[2]);
  }
  c.sensor.seed = 99;
  {
    Rig rig;
    SimCamera cam(c, rig.world, rig.robot, rig.clock);
    grab_pairs(cam, rig.clock, 2, l[3], r[3]);
  }
  EXPECT_TRUE(same(l[0], l[1]) && same(r[0], r[1]));
  EXPECT_FALSE(same(l[0], l[2]));  // the same view, the next frame's noise
  EXPECT_FALSE(same(l[0], l[3]));  // another seed
}

TEST(SimCamera, PairModeRendersTheScenariosTextureStrengths) {
  // The wall filling the view without texture: what the left eye sees is the sensor's noise alone.
  Scenario flat = Rig::scenario();
  flat.boxes[0].texture_strength = 0.f;
  SimCameraConfig c = level_camera();
  c.pair_mode = true;
  c.dropouts_s.clear();
  c.extrinsics = cloud::Extrinsics{1.0f, 0.f};  // level at the wall's middle height: all wall
  c.camera.fx = c.camera.fy = 400.f;             // narrow enough for the wall to fill the view
  World world(flat);
  SimRobot robot(RobotGeometry{}, {0.f, 0.f, 0.f});
  hal::FakeClock clock;
  SimCamera cam(c, world, robot, clock);
  hal::ImageBuffer left, right;
  grab_pairs(cam, clock, 1, left, right);
  const hal::ImageView& v = left.view();
  double s = 0, s2 = 0;
  const std::size_t n = static_cast<std::size_t>(v.width) * v.height;
  for (std::size_t i = 0; i < n; ++i) {
    s += v.data[i];
    s2 += static_cast<double>(v.data[i]) * v.data[i];
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 127.5, 0.5);
  EXPECT_LT(sd, 3.0);  // ~2.3 DN of noise; the textured wall spreads over ~100 DN
  EXPECT_GT(sd, 1.5);
}

}  // namespace
}  // namespace stereonav::sim
