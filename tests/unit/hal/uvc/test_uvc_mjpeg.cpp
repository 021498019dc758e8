// format=mjpeg in the uvc: camera over a scripted device: real JPEGs (made here by libjpeg-turbo's
// encoder, 4:2:2 as USB cameras send them) decoded to luma on the device's thread and split side
// by side; corrupt, truncated and wrongly sized ones counted as incomplete and never passed on;
// grab() allocates nothing, and what the decoder allocates per frame is measured.
#include <gtest/gtest.h>
#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "mjpeg_decoder.h"
#include "scripted_uvc_device.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "uvc_stereo_camera.h"

namespace stereonav::hal::uvc {
namespace {

constexpr int kW = 128;  // whole side-by-side image: two 64x32 eyes
constexpr int kH = 32;
constexpr std::int64_t kSecond = 1'000'000'000;

// Colour at (x, y) of pattern `base`: smooth (JPEG keeps it), different in each eye and channel.
void colour(int base, int x, int y, std::uint8_t* rgb) {
  rgb[0] = static_cast<std::uint8_t>(base + x);
  rgb[1] = static_cast<std::uint8_t>(40 + 2 * y + x / 2);
  rgb[2] = static_cast<std::uint8_t>(200 - x);
}
// Its luma (JFIF: Y = 0.299 R + 0.587 G + 0.114 B).
double luma(int base, int x, int y) {
  std::uint8_t c[3];
  colour(base, x, y, c);
  return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
}

std::vector<std::uint8_t> jpeg(int base, int w = kW, int h = kH) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w * h * 3));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) colour(base, x, y, &rgb[static_cast<std::size_t>((y * w + x) * 3)]);
  tjhandle enc = tjInitCompress();
  unsigned char* out = nullptr;
  unsigned long size = 0;
  EXPECT_EQ(tjCompress2(enc, rgb.data(), w, 0, h, TJPF_RGB, &out, &size, TJSAMP_422, 95, 0), 0) << tjGetErrorStr2(enc);
  std::vector<std::uint8_t> v(out, out + size);
  tjFree(out);
  tjDestroy(enc);
  return v;
}

RawFrame raw(const std::vector<std::uint8_t>& b, std::uint64_t seq) {
  RawFrame f;
  f.data = b.data();
  f.bytes = b.size();
  f.width = kW;
  f.height = kH;
  f.mjpeg = true;
  f.sequence = seq;
  return f;
}

class UvcMjpegTest : public ::testing::Test {
 protected:
  void SetUp() override {
    UvcSpec spec;
    spec.vid = 0x2b03;
    spec.pid = 0xf582;
    spec.width = kW;
    spec.height = kH;
    spec.format = UvcFormat::kMjpeg;
    auto dev = std::make_unique<ScriptedDevice>();
    device_ = dev.get();
    camera_ = std::make_unique<UvcStereoCamera>(spec, std::move(dev), clock_);
    std::string error;
    ASSERT_TRUE(camera_->open(&error)) << error;
    left_.allocate(kW / 2, kH, PixelFormat::kMono8);
    right_.allocate(kW / 2, kH, PixelFormat::kMono8);
    frame_.left = left_.view();
    frame_.right = right_.view();
    ASSERT_TRUE(camera_->start(&error)) << error;
  }
  FrameStatus grab() { return camera_->grab(frame_, 0); }
  // The largest difference between the eyes and pattern `base`'s luma.
  double worst(int base) const {
    double w = 0.0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW / 2; ++x) {
        const double l = left_.view().data[static_cast<std::size_t>(y) * left_.view().stride + static_cast<std::size_t>(x)];
        const double r = right_.view().data[static_cast<std::size_t>(y) * right_.view().stride + static_cast<std::size_t>(x)];
        w = std::max({w, std::abs(l - luma(base, x, y)), std::abs(r - luma(base, x + kW / 2, y))});
      }
    }
    return w;
  }

  FakeClock clock_{5 * kSecond};
  ScriptedDevice* device_ = nullptr;
  std::unique_ptr<UvcStereoCamera> camera_;
  ImageBuffer left_, right_;
  StereoFrame frame_;
};

TEST_F(UvcMjpegTest, AFrameIsDecodedToItsLumaAndSplitIntoLeftAndRight) {
  EXPECT_EQ(camera_->info().wire_format, "mjpeg");
  EXPECT_NE(camera_->info().description.find("MJPEG"), std::string::npos) << camera_->info().description;
  EXPECT_EQ(camera_->info().width, kW / 2);
  const auto j = jpeg(10);
  ASSERT_LT(j.size(), static_cast<std::size_t>(kW * kH));  // compressed: smaller than the grey frame
  device_->deliver(raw(j, 3));
  ASSERT_EQ(grab(), FrameStatus::kOk);
  EXPECT_EQ(frame_.sequence, 3u);
  EXPECT_LE(worst(10), 4.0);   // JPEG at quality 95 on a smooth pattern
  EXPECT_GT(worst(60), 10.0);  // and it is this pattern, not any (red + 50: luma + 15)
  EXPECT_EQ(camera_->counters().frames_ok, 1u);
}

TEST_F(UvcMjpegTest, CorruptTruncatedAndWronglySizedJpegsAreIncompleteAndNeverPassedOn) {
  const auto first = jpeg(10);
  device_->deliver(raw(first, 1));
  ASSERT_EQ(grab(), FrameStatus::kOk);
  const auto good = jpeg(60);
  std::vector<std::uint8_t> truncated(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() * 6 / 10));
  std::vector<std::uint8_t> garbage(good.size());
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<std::uint8_t>(i * 37 + 11);
  const auto smaller = jpeg(60, kW / 2, kH);  // a valid JPEG, but not of the negotiated size
  RawFrame yuyv_flagged = raw(good, 6);
  yuyv_flagged.mjpeg = false;
  yuyv_flagged.yuyv = true;
  device_->deliver(raw(truncated, 2));
  device_->deliver(raw(garbage, 3));
  device_->deliver(raw(smaller, 4));
  device_->deliver(yuyv_flagged);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(grab(), FrameStatus::kIncomplete) << k;
  EXPECT_LE(worst(10), 4.0) << "a damaged frame's pixels reached the buffers";
  EXPECT_EQ(camera_->mjpeg_rejected(), 3u);  // the fourth was refused before the decoder
  device_->deliver(raw(good, 7));
  ASSERT_EQ(grab(), FrameStatus::kOk);
  EXPECT_LE(worst(60), 4.0);
  const CameraCounters c = camera_->counters();
  EXPECT_EQ(c.frames_ok, 2u);
  EXPECT_EQ(c.frames_incomplete, 4u);
}

// grab() (the control thread's side) allocates nothing. The decoder, on the device's thread,
// allocates libjpeg's per-image working memory each frame: the same count every frame, printed
// for docs/camera-uvc.md.
TEST_F(UvcMjpegTest, GrabAllocatesNothingAndTheDecoderTheSameEveryFrame) {
  ASSERT_TRUE(alloc_guard::active());
  const auto j = jpeg(10);
  device_->deliver(raw(j, 1));  // the first decode may set up more than later ones
  ASSERT_EQ(grab(), FrameStatus::kOk);
  std::vector<std::uint64_t> per_frame;
  std::uint64_t grab_allocations = 0;
  for (std::uint64_t i = 2; i <= 11; ++i) {
    {
      alloc_guard::Scope decode;
      device_->deliver(raw(j, i));
      per_frame.push_back(decode.allocations());
    }
    alloc_guard::Scope g;
    if (grab() != FrameStatus::kOk) ADD_FAILURE() << i;
    grab_allocations += g.allocations();
  }
  EXPECT_EQ(grab_allocations, 0u);
  for (std::uint64_t n : per_frame) EXPECT_EQ(n, per_frame.front());
  std::printf("MJPEG %dx%d 4:2:2 decode: %llu allocations per frame (libjpeg's per-image pools)\n", kW, kH,
              static_cast<unsigned long long>(per_frame.front()));
}

TEST(MjpegDecoder, RefusesNullEmptyAndNonJpegInput) {
  MjpegDecoder d(16, 8);
  ASSERT_TRUE(d.ok());
  std::vector<std::uint8_t> grey(16 * 8);
  const std::uint8_t junk[4] = {0xff, 0xd8, 0x00, 0x01};
  EXPECT_EQ(d.decode(nullptr, 10, grey.data()), MjpegResult::kCorrupt);
  EXPECT_EQ(d.decode(junk, 0, grey.data()), MjpegResult::kCorrupt);
  EXPECT_EQ(d.decode(junk, sizeof junk, grey.data()), MjpegResult::kCorrupt);
  EXPECT_STREQ(to_string(MjpegResult::kWrongSize), "wrong_size");
}

}  // namespace
}  // namespace stereonav::hal::uvc
