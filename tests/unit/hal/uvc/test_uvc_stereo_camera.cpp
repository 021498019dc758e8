// The uvc: camera's grab logic over a scripted device (no USB): good frames split into left and
// right, damaged ones reported as kIncomplete and counted, timeouts on the injected clock,
// sequence gaps, unplug -> kDisconnected -> reconnect at most once a second, no allocation per frame.
#include "uvc_stereo_camera.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "scripted_uvc_device.h"

namespace stereonav::hal::uvc {
namespace {

constexpr int kW = 8;  // whole side-by-side image: two 4x2 eyes
constexpr int kH = 2;
constexpr std::int64_t kSecond = 1'000'000'000;

// A YUYV side-by-side frame whose luma at (x, y) is base + 10*y + x.
std::vector<std::uint8_t> yuyv(std::uint8_t base) {
  std::vector<std::uint8_t> b(kW * kH * 2, 128);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) b[static_cast<std::size_t>((y * kW + x) * 2)] = static_cast<std::uint8_t>(base + 10 * y + x);
  return b;
}

RawFrame raw(const std::vector<std::uint8_t>& b, std::uint64_t seq) {
  RawFrame f;
  f.data = b.data();
  f.bytes = b.size();
  f.width = kW;
  f.height = kH;
  f.yuyv = true;
  f.sequence = seq;
  return f;
}

class UvcStereoCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    UvcSpec spec;
    spec.vid = 0x2b03;
    spec.pid = 0xf582;
    spec.width = kW;
    spec.height = kH;
    auto dev = std::make_unique<ScriptedDevice>();
    device_ = dev.get();
    camera_ = std::make_unique<UvcStereoCamera>(spec, std::move(dev), clock_);
  }
  void open_and_start() {
    std::string error;
    ASSERT_TRUE(camera_->open(&error)) << error;
    EXPECT_EQ(camera_->info().width, kW / 2);
    EXPECT_EQ(camera_->info().height, kH);
    EXPECT_EQ(camera_->info().kind, FrameKind::kStereoPair);
    left_.allocate(kW / 2, kH, PixelFormat::kMono8);
    right_.allocate(kW / 2, kH, PixelFormat::kMono8);
    frame_.left = left_.view();
    frame_.right = right_.view();
    ASSERT_TRUE(camera_->start(&error)) << error;
  }
  FrameStatus grab() { return camera_->grab(frame_, 0); }

  FakeClock clock_{5 * kSecond};
  ScriptedDevice* device_ = nullptr;
  std::unique_ptr<UvcStereoCamera> camera_;
  ImageBuffer left_, right_;
  StereoFrame frame_;
};

TEST_F(UvcStereoCameraTest, GoodFrameIsSplitIntoLeftAndRight) {
  open_and_start();
  const auto b = yuyv(0);
  device_->deliver(raw(b, 7));
  ASSERT_EQ(grab(), FrameStatus::kOk);
  EXPECT_EQ(frame_.sequence, 7u);
  EXPECT_EQ(frame_.timestamp_ns, 5 * kSecond);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW / 2; ++x) {
      EXPECT_EQ(left_.view().data[static_cast<std::size_t>(y) * left_.view().stride + static_cast<std::size_t>(x)], 10 * y + x);
      EXPECT_EQ(right_.view().data[static_cast<std::size_t>(y) * right_.view().stride + static_cast<std::size_t>(x)],
                10 * y + x + kW / 2);
    }
  }
  EXPECT_EQ(camera_->counters().frames_ok, 1u);
}

TEST_F(UvcStereoCameraTest, DamagedFramesAreReportedOneEachAndNeverCopied) {
  open_and_start();
  const auto first = yuyv(50);
  device_->deliver(raw(first, 1));
  ASSERT_EQ(grab(), FrameStatus::kOk);
  const auto bad = yuyv(100);
  RawFrame short_frame = raw(bad, 2);
  short_frame.bytes -= 2;
  RawFrame wrong_size = raw(bad, 3);
  wrong_size.width = kW / 2;
  RawFrame mjpeg = raw(bad, 4);
  mjpeg.yuyv = false;
  device_->deliver(short_frame);
  device_->deliver(wrong_size);
  device_->deliver(mjpeg);
  const auto good = yuyv(0);
  device_->deliver(raw(good, 5));
  EXPECT_EQ(grab(), FrameStatus::kIncomplete);
  EXPECT_EQ(grab(), FrameStatus::kIncomplete);
  EXPECT_EQ(grab(), FrameStatus::kIncomplete);
  EXPECT_EQ(left_.view().data[0], 50) << "a damaged frame's pixels reached the buffers";
  ASSERT_EQ(grab(), FrameStatus::kOk);
  EXPECT_EQ(frame_.sequence, 5u);
  EXPECT_EQ(left_.view().data[0], 0);
  const CameraCounters c = camera_->counters();
  EXPECT_EQ(c.frames_incomplete, 3u);
  EXPECT_EQ(c.frames_ok, 2u);
  EXPECT_EQ(c.frames_ok + c.frames_incomplete, 5u);
}

TEST_F(UvcStereoCameraTest, TimeoutOnTheInjectedClock) {
  open_and_start();
  EXPECT_EQ(grab(), FrameStatus::kTimeout);
  EXPECT_EQ(camera_->counters().frames_timeout, 1u);
}

TEST_F(UvcStereoCameraTest, SequenceGapsAndRingOverwriteAreCounted) {
  open_and_start();
  const auto b = yuyv(0);
  device_->deliver(raw(b, 1));
  ASSERT_EQ(grab(), FrameStatus::kOk);
  // Seven frames (2..8) while nobody grabs: the ring keeps the last four.
  for (std::uint64_t s = 2; s <= 8; ++s) device_->deliver(raw(b, s));
  std::vector<std::uint64_t> seen;
  while (grab() == FrameStatus::kOk) seen.push_back(frame_.sequence);
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{5, 6, 7, 8}));
  EXPECT_EQ(camera_->counters().sequence_gaps, 3u);  // 2, 3, 4 never delivered
}

TEST_F(UvcStereoCameraTest, NoAllocationPerFrame) {
  ASSERT_TRUE(alloc_guard::active());
  open_and_start();
  const auto b = yuyv(0);
  const RawFrame f = raw(b, 0);
  alloc_guard::Scope scope;
  for (std::uint64_t i = 1; i <= 50; ++i) {
    RawFrame g = f;
    g.sequence = i;
    device_->deliver(g);
    if (grab() != FrameStatus::kOk) ADD_FAILURE() << i;
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST_F(UvcStereoCameraTest, UnplugThenReconnectAtMostOnceASecond) {
  open_and_start();
  const auto b = yuyv(0);
  device_->unplugged = true;
  device_->connect_result = DeviceResult::kNoDevice;
  EXPECT_EQ(grab(), FrameStatus::kDisconnected);
  EXPECT_EQ(camera_->counters().disconnects, 1u);
  EXPECT_FALSE(device_->streaming);
  EXPECT_EQ(device_->disconnects, 1);
  const int connects_at_loss = device_->connects;

  EXPECT_EQ(grab(), FrameStatus::kDisconnected);  // first retry right away: fails
  EXPECT_EQ(device_->connects, connects_at_loss + 1);
  clock_.advance_ns(kSecond / 2);
  EXPECT_EQ(grab(), FrameStatus::kDisconnected);  // within the second: no new attempt
  EXPECT_EQ(device_->connects, connects_at_loss + 1);

  device_->unplugged = false;  // plugged back in
  device_->connect_result = DeviceResult::kOk;
  clock_.advance_ns(kSecond / 2);
  EXPECT_EQ(grab(), FrameStatus::kTimeout);  // reconnected, no frame yet
  EXPECT_EQ(device_->connects, connects_at_loss + 2);
  EXPECT_TRUE(device_->streaming);
  EXPECT_EQ(camera_->counters().reconnects, 1u);
  device_->deliver(raw(b, 1));
  EXPECT_EQ(grab(), FrameStatus::kOk);
  EXPECT_EQ(camera_->counters().disconnects, 1u);
}

// The device layer is told once that the device was lost (libuvc's layer then keeps the handle
// where closing it would abort the process, uvc_camera.cpp), and when it says no more reconnects,
// the camera stays disconnected without trying.
TEST_F(UvcStereoCameraTest, ALossIsReportedToTheDeviceOnceAndItsNoMoreReconnectsIsKept) {
  open_and_start();
  device_->unplugged = true;
  device_->reconnect_allowed = false;
  EXPECT_EQ(grab(), FrameStatus::kDisconnected);
  EXPECT_EQ(device_->losts, 1);
  const int connects = device_->connects;
  device_->unplugged = false;
  for (int k = 0; k < 3; ++k) {
    clock_.advance_ns(2 * kSecond);
    EXPECT_EQ(grab(), FrameStatus::kDisconnected);
  }
  EXPECT_EQ(device_->connects, connects);
  EXPECT_EQ(device_->losts, 1);
  device_->reconnect_allowed = true;
  clock_.advance_ns(2 * kSecond);
  EXPECT_EQ(grab(), FrameStatus::kTimeout);  // reconnected
  EXPECT_EQ(camera_->counters().reconnects, 1u);
}

TEST_F(UvcStereoCameraTest, DeviceGoneAtStartIsADisconnect) {
  std::string error;
  ASSERT_TRUE(camera_->open(&error)) << error;
  device_->start_result = DeviceResult::kNoDevice;
  EXPECT_FALSE(camera_->start(&error));
  EXPECT_EQ(error, "scripted start failure");
  EXPECT_EQ(camera_->counters().disconnects, 1u);
  device_->start_result = DeviceResult::kOk;
  EXPECT_EQ(camera_->grab(frame_, 0), FrameStatus::kTimeout);  // reconnected on this grab
  EXPECT_EQ(camera_->counters().reconnects, 1u);
}

TEST_F(UvcStereoCameraTest, OpenFailureIsPassedOn) {
  device_->connect_result = DeviceResult::kNoDevice;
  std::string error;
  EXPECT_FALSE(camera_->open(&error));
  EXPECT_EQ(error, "scripted connect failure");
  EXPECT_FALSE(camera_->start(&error));
}

}  // namespace
}  // namespace stereonav::hal::uvc
