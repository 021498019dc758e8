// The uvc: backend without a USB device: URI parsing, the YUYV side-by-side split, the frame ring
// between libuvc's thread and grab(), and open() failing cleanly (no device; MJPEG without the decoder).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/uvc/uvc_camera.h"
#include "uvc_frame_ring.h"
#include "uvc_spec.h"

namespace stereonav::hal::uvc {
namespace {

#define EXPECT_CONTAINS(text, fragment) \
  EXPECT_NE(std::string(text).find(fragment), std::string::npos) << "'" << (text) << "' lacks '" << (fragment) << "'"

TEST(UvcSpec, DeviceIdAndDefaults) {
  UvcSpec s;
  std::string error;
  ASSERT_TRUE(parse_uvc_spec("2b03:F582", &s, &error)) << error;
  EXPECT_EQ(s.vid, 0x2b03);
  EXPECT_EQ(s.pid, 0xf582);
  EXPECT_TRUE(s.serial.empty());
  EXPECT_EQ(s.width, 1280);
  EXPECT_EQ(s.height, 480);
  EXPECT_EQ(s.fps, 30);
  EXPECT_EQ(s.format, UvcFormat::kYuyv);
  EXPECT_EQ(s.id(), "2b03:f582");
}

TEST(UvcSpec, SerialAndParameters) {
  UvcSpec s;
  std::string error;
  ASSERT_TRUE(parse_uvc_spec("32e4:9750:SN0042?width=2560&height=720&fps=15&format=mjpeg", &s, &error)) << error;
  EXPECT_EQ(s.vid, 0x32e4);
  EXPECT_EQ(s.pid, 0x9750);
  EXPECT_EQ(s.serial, "SN0042");
  EXPECT_EQ(s.width, 2560);
  EXPECT_EQ(s.height, 720);
  EXPECT_EQ(s.fps, 15);
  EXPECT_EQ(s.format, UvcFormat::kMjpeg);
  EXPECT_EQ(s.id(), "32e4:9750:SN0042");
  ASSERT_TRUE(parse_uvc_spec("1:2?format=yuyv", &s, &error)) << error;
  EXPECT_EQ(s.id(), "0001:0002");
}

// The query rules every scheme shares (uri_query.h): empty items skipped, the last of a repeated
// key wins, integers whole decimals.
TEST(UvcSpec, SharedQueryRules) {
  UvcSpec s;
  std::string error;
  ASSERT_TRUE(parse_uvc_spec("1:2?&fps=10&&fps=15&", &s, &error)) << error;
  EXPECT_EQ(s.fps, 15);
  ASSERT_TRUE(parse_uvc_spec("1:2?", &s, &error)) << error;
  for (const char* spec : {"1:2?fps=+15", "1:2?fps= 15", "1:2?fps=1e1"}) {
    EXPECT_FALSE(parse_uvc_spec(spec, &s, &error)) << spec;
    EXPECT_NE(error.find("bad fps '"), std::string::npos) << error;
  }
  EXPECT_FALSE(parse_uvc_spec("1:2?fps=", &s, &error));
  EXPECT_NE(error.find("parameter 'fps=' needs a value (key=value)"), std::string::npos) << error;
}

TEST(UvcSpec, ErrorsNameTheProblem) {
  const std::pair<const char*, const char*> cases[] = {
      {"2b03", "expected <vid>:<pid>"},
      {"2b0g:f582", "vendor id '2b0g' is not 1-4 hex digits"},
      {"2b03:12345", "product id '12345' is not 1-4 hex digits"},
      {"2b03:", "product id '' is not"},
      {"2b03:f582:", "empty serial number"},
      {"2b03:f582?width=1281", "bad width '1281'"},
      {"2b03:f582?height=0", "bad height '0'"},
      {"2b03:f582?fps=fast", "bad fps 'fast'"},
      {"2b03:f582?format=h264", "bad format 'h264' (yuyv or mjpeg)"},
      {"2b03:f582?exposure=3", "unknown parameter 'exposure'"},
      {"2b03:f582?width", "parameter 'width' needs a value"},
  };
  for (const auto& [spec, message] : cases) {
    UvcSpec s;
    std::string error;
    EXPECT_FALSE(parse_uvc_spec(spec, &s, &error)) << spec;
    EXPECT_CONTAINS(error, message);
    EXPECT_CONTAINS(error, std::string("uvc:") + spec);
  }
  std::string error;
  EXPECT_EQ(make_uvc_camera("nope", CameraOptions{}, &error), nullptr);
  EXPECT_CONTAINS(error, "expected <vid>:<pid>");
}

TEST(UvcYuyv, SplitsLumaIntoLeftAndRightWithoutAllocating) {
  constexpr int kW = 8, kH = 3;  // side-by-side: two 4x3 images
  std::vector<std::uint8_t> yuyv(kW * kH * 2);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      yuyv[static_cast<std::size_t>((y * kW + x) * 2)] = static_cast<std::uint8_t>(10 * y + x);  // Y
      yuyv[static_cast<std::size_t>((y * kW + x) * 2 + 1)] = 200;                               // U or V
    }
  }
  ImageBuffer left(kW / 2, kH, PixelFormat::kMono8);
  ImageBuffer right(kW / 2, kH, PixelFormat::kMono8);
  alloc_guard::Scope scope;
  ASSERT_TRUE(split_yuyv_side_by_side(yuyv.data(), yuyv.size(), kW, kH, left.view(), right.view()));
  EXPECT_EQ(scope.allocations(), 0u);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW / 2; ++x) {
      EXPECT_EQ(left.view().data[static_cast<std::size_t>(y) * left.view().stride + static_cast<std::size_t>(x)], 10 * y + x);
      EXPECT_EQ(right.view().data[static_cast<std::size_t>(y) * right.view().stride + static_cast<std::size_t>(x)],
                10 * y + x + kW / 2);
    }
  }
  // Refusals: wrong byte count, wrong view size or format.
  EXPECT_FALSE(split_yuyv_side_by_side(yuyv.data(), yuyv.size() - 2, kW, kH, left.view(), right.view()));
  ImageBuffer small(kW / 2 - 1, kH, PixelFormat::kMono8);
  EXPECT_FALSE(split_yuyv_side_by_side(yuyv.data(), yuyv.size(), kW, kH, left.view(), small.view()));
  ImageBuffer colour(kW / 2, kH, PixelFormat::kBgr8);
  EXPECT_FALSE(split_yuyv_side_by_side(yuyv.data(), yuyv.size(), kW, kH, colour.view(), right.view()));
}

TEST(UvcFrameRing, DeliversInOrderAndOverwritesTheOldestWhenFull) {
  FrameRing ring(3, 8);
  FakeClock clock(100);
  const std::uint8_t a[] = {1, 2, 3, 4};
  for (std::uint64_t seq = 1; seq <= 5; ++seq) {
    std::uint8_t data[4] = {static_cast<std::uint8_t>(seq), 0, 0, 0};
    ASSERT_TRUE(ring.push(data, sizeof data, static_cast<std::int64_t>(seq * 10), seq));
  }
  EXPECT_EQ(ring.overwritten(), 2u);  // frames 1 and 2 were never read
  std::vector<std::uint64_t> seen;
  while (ring.wait(clock, clock.now_ns())) {
    ring.pop([&](const std::uint8_t* d, std::size_t n, std::int64_t ts, std::uint64_t seq) {
      EXPECT_EQ(n, 4u);
      EXPECT_EQ(d[0], seq);
      EXPECT_EQ(ts, static_cast<std::int64_t>(seq * 10));
      seen.push_back(seq);
    });
  }
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{3, 4, 5}));
  EXPECT_FALSE(ring.push(a, 9, 0, 9)) << "larger than a slot";
  EXPECT_FALSE(ring.pop([](const std::uint8_t*, std::size_t, std::int64_t, std::uint64_t) {}));
}

TEST(UvcFrameRing, PushAndPopDoNotAllocate) {
  FrameRing ring(4, 1024);
  FakeClock clock;
  std::vector<std::uint8_t> frame(1024, 7);
  std::uint64_t sum = 0;
  alloc_guard::Scope scope;
  for (std::uint64_t i = 0; i < 100; ++i) {
    ring.push(frame.data(), frame.size(), 0, i);
    ASSERT_TRUE(ring.wait(clock, 0));
    ring.pop([&](const std::uint8_t*, std::size_t, std::int64_t, std::uint64_t seq) { sum += seq; });
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(sum, 4950u);
}

TEST(UvcFrameRing, WaitTimesOutOnTheInjectedClockAndCanBeInterrupted) {
  FrameRing ring(2, 16);
  FakeClock clock(1'000'000);
  EXPECT_FALSE(ring.wait(clock, 1'000'000)) << "deadline reached: no wait";
  EXPECT_FALSE(ring.wait(clock, 0)) << "deadline in the past";
  ring.interrupt();
  EXPECT_FALSE(ring.wait(clock, 1'000'000'000'000)) << "interrupted: returns at once, FakeClock never moves";
}

TEST(UvcCamera, OpenWithoutTheDeviceFailsCleanly) {
  std::string error;
  // A serial no real camera has, so a ZED (2b03:f582) plugged into this machine does not change the result.
  auto cam = make_uvc_camera("2b03:f582:NO-SUCH-SERIAL-0", CameraOptions{}, &error);
  ASSERT_NE(cam, nullptr) << error;
  EXPECT_FALSE(cam->open(&error));
  EXPECT_CONTAINS(error, "no UVC device 2b03:f582:NO-SUCH-SERIAL-0 found");
  // Nothing started: start() refuses, grab() returns without touching the buffers.
  EXPECT_FALSE(cam->start(&error));
  EXPECT_CONTAINS(error, "start() before a successful open()");
  StereoFrame frame;
  EXPECT_EQ(cam->grab(frame, 0), FrameStatus::kTimeout);
  EXPECT_EQ(cam->counters().frames_ok, 0u);
}

// With libjpeg-turbo, format=mjpeg opens like yuyv (here: no such device); without it, it is
// refused at open with what to install.
TEST(UvcCamera, MjpegOpensWithTheDecoderAndIsRefusedWithoutIt) {
  std::string error;
  auto cam = make_uvc_camera("2b03:f582?format=mjpeg", CameraOptions{}, &error);
  ASSERT_NE(cam, nullptr) << error;
  EXPECT_FALSE(cam->open(&error));
#if defined(STEREONAV_HAVE_TURBOJPEG)
  EXPECT_CONTAINS(error, "no UVC device 2b03:f582 found");
#else
  EXPECT_CONTAINS(error, "format=mjpeg is not supported");
  EXPECT_CONTAINS(error, "libturbojpeg0-dev");
#endif
}

}  // namespace
}  // namespace stereonav::hal::uvc
