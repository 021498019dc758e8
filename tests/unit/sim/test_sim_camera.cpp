// The simulated camera: frames on simulated time at its rate, scripted dropouts, disparity of the
// world from the robot's pose, no allocation per grab.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace stereonav::sim
