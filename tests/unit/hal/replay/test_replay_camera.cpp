// The replay camera: directory layouts, rate on an injected clock, the end of the files, damaged
// files, and no allocation per grab.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <cstring>
#include <filesystem>

#include "png_test_writer.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/replay/replay_camera.h"

namespace stereonav::hal::replay {
namespace {
namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "replay_test_XXXXXX").string();
    path_ = mkdtemp(&tmpl[0]);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (fs::path(path_) / name).string(); }
  const std::string& str() const { return path_; }

 private:
  std::string path_;
};

// Image `i` of a recording: a gradient shifted by i (left) or i + 100 (right).
std::vector<int> image(int w, int h, int shift) {
  std::vector<int> v;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v.push_back((x + 2 * y + shift) % 256);
  return v;
}

constexpr int kW = 24, kH = 10;

void write_pairs(const TempDir& d, int n, const std::string& left_fmt = "left_%06d.png",
                 const std::string& right_fmt = "right_%06d.png") {
  for (int i = 0; i < n; ++i) {
    char l[64], r[64];
    std::snprintf(l, sizeof l, left_fmt.c_str(), i);
    std::snprintf(r, sizeof r, right_fmt.c_str(), i);
    test::write_file(d / l, test::png_bytes(kW, kH, 8, 0, image(kW, kH, i)));
    test::write_file(d / r, test::png_bytes(kW, kH, 8, 0, image(kW, kH, i + 100)));
  }
}

struct Buffers {
  ImageBuffer left, right, disparity;
  StereoFrame frame;
  explicit Buffers(const CameraInfo& info) {
    if (info.kind == FrameKind::kDisparity) {
      disparity.allocate(info.width, info.height, info.format);
    } else {
      left.allocate(info.width, info.height, info.format);
      right.allocate(info.width, info.height, info.format);
    }
    frame.left = left.view();
    frame.right = right.view();
    frame.disparity = disparity.view();
  }
};

ReplaySpec spec_of(const std::string& dir) {
  ReplaySpec s;
  s.dir = dir;
  return s;
}

TEST(ReplayCamera, PlaysPairsInKeyOrderThenTimesOut) {
  TempDir d;
  write_pairs(d, 3);
  test::write_file(d / "calibration.yaml", "%YAML:1.0\n");
  FakeClock clock(1000);
  FakeClockWaiter waiter(clock);
  ReplayCamera cam(spec_of(d.str()), CameraOptions{}, clock, waiter);
  std::string err;
  ASSERT_TRUE(cam.open(&err)) << err;
  EXPECT_EQ(cam.info().kind, FrameKind::kStereoPair);
  EXPECT_EQ(cam.info().width, kW);
  EXPECT_EQ(cam.info().height, kH);
  EXPECT_EQ(cam.info().format, PixelFormat::kMono8);
  EXPECT_EQ(cam.info().calibration_file, d / "calibration.yaml");
  ASSERT_TRUE(cam.start(&err));
  Buffers b(cam.info());
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(cam.grab(b.frame, 1000000), FrameStatus::kOk);
    EXPECT_EQ(b.frame.sequence, static_cast<std::uint64_t>(i));
    const auto l = image(kW, kH, i), r = image(kW, kH, i + 100);
    for (int p = 0; p < kW * kH; ++p) {
      ASSERT_EQ(b.frame.left.data[p], l[static_cast<std::size_t>(p)]);
      ASSERT_EQ(b.frame.right.data[p], r[static_cast<std::size_t>(p)]);
    }
  }
  // As fast as possible: no time passed. At the end, a grab waits its timeout and says so.
  EXPECT_EQ(clock.now_ns(), 1000);
  EXPECT_EQ(cam.grab(b.frame, 5000000), FrameStatus::kTimeout);
  EXPECT_EQ(clock.now_ns(), 1000 + 5000000);
  const CameraCounters c = cam.counters();
  EXPECT_EQ(c.frames_ok, 3u);
  EXPECT_EQ(c.frames_timeout, 1u);
  EXPECT_EQ(c.frames_incomplete, 0u);
}

TEST(ReplayCamera, LeftAndRightFoldersPairByNameAndLoop) {
  TempDir d;
  fs::create_directory(d / "left");
  fs::create_directory(d / "right");
  write_pairs(d, 2, "left/%03d.png", "right/%03d.png");
  FakeClock clock;
  FakeClockWaiter waiter(clock);
  CameraOptions opt;
  opt.replay_loop = true;
  ReplayCamera cam(spec_of(d.str()), opt, clock, waiter);
  std::string err;
  ASSERT_TRUE(cam.open(&err)) << err;
  EXPECT_EQ(cam.frame_count(), 2u);
  EXPECT_TRUE(cam.info().calibration_file.empty());
  ASSERT_TRUE(cam.start(&err));
  Buffers b(cam.info());
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ(cam.grab(b.frame, 0), FrameStatus::kOk);
    EXPECT_EQ(b.frame.sequence, static_cast<std::uint64_t>(i));
    EXPECT_EQ(b.frame.left.data[0], i % 2);  // file 0, 1, 0, 1, 0
  }
}

TEST(ReplayCamera, FixedRateOnTheInjectedClock) {
  TempDir d;
  write_pairs(d, 4);
  FakeClock clock(5'000'000'000);
  FakeClockWaiter waiter(clock);
  CameraOptions opt;
  opt.replay_fps = 10.0;
  ReplayCamera cam(spec_of(d.str()), opt, clock, waiter);
  std::string err;
  ASSERT_TRUE(cam.open(&err)) << err;
  EXPECT_EQ(cam.info().nominal_fps, 10.0);
  ASSERT_TRUE(cam.start(&err));
  Buffers b(cam.info());
  ASSERT_EQ(cam.grab(b.frame, 0), FrameStatus::kOk);  // frame 0 is due at start
  EXPECT_EQ(b.frame.timestamp_ns, 5'000'000'000);
  // Frame 1 is due 100 ms later: a 30 ms timeout expires first, and the clock moved by 30 ms.
  EXPECT_EQ(cam.grab(b.frame, 30'000'000), FrameStatus::kTimeout);
  EXPECT_EQ(clock.now_ns(), 5'030'000'000);
  ASSERT_EQ(cam.grab(b.frame, 1'000'000'000), FrameStatus::kOk);
  EXPECT_EQ(b.frame.timestamp_ns, 5'100'000'000);
  EXPECT_EQ(clock.now_ns(), 5'100'000'000);
  EXPECT_EQ(b.frame.sequence, 1u);
  // A late caller gets the overdue frame at once, stamped with its due time.
  clock.advance_ns(250'000'000);
  ASSERT_EQ(cam.grab(b.frame, 0), FrameStatus::kOk);
  EXPECT_EQ(b.frame.timestamp_ns, 5'200'000'000);
  EXPECT_EQ(cam.counters().frames_timeout, 1u);
  EXPECT_EQ(cam.counters().frames_ok, 3u);
}

TEST(ReplayCamera, DisparityFilesWithScaleAndColourPairs) {
  TempDir d;
  std::vector<int> disp;
  for (int i = 0; i < kW * kH; ++i) disp.push_back(i * 256);
  test::write_file(d / "disparity_0001.png", test::png_bytes(kW, kH, 16, 0, disp));
  FakeClock clock;
  FakeClockWaiter waiter(clock);
  ReplaySpec s = spec_of(d.str());
  std::string err;
  ASSERT_TRUE(parse_replay_spec(d.str() + "?scale=256&rectified=1", &s, &err)) << err;
  ReplayCamera cam(s, CameraOptions{}, clock, waiter);
  ASSERT_TRUE(cam.open(&err)) << err;
  EXPECT_EQ(cam.info().kind, FrameKind::kDisparity);
  EXPECT_EQ(cam.info().format, PixelFormat::kDisparity16);
  EXPECT_EQ(cam.info().disparity_scale, 256.0);
  EXPECT_TRUE(cam.info().rectified);
  ASSERT_TRUE(cam.start(&err));
  Buffers b(cam.info());
  ASSERT_EQ(cam.grab(b.frame, 0), FrameStatus::kOk);
  std::uint16_t v;
  std::memcpy(&v, b.frame.disparity.data + 2 * 7, 2);
  EXPECT_EQ(v, 7 * 256);

  TempDir c;
  test::write_file(c / "left_0.png", test::png_bytes(kW, kH, 8, 2, std::vector<int>(kW * kH * 3, 200)));
  test::write_file(c / "right_0.png", test::png_bytes(kW, kH, 8, 2, std::vector<int>(kW * kH * 3, 100)));
  ReplayCamera colour(spec_of(c.str()), CameraOptions{}, clock, waiter);
  ASSERT_TRUE(colour.open(&err)) << err;
  EXPECT_EQ(colour.info().format, PixelFormat::kBgr8);
}

TEST(ReplayCamera, BadDirectoriesAreRefusedByName) {
  FakeClock clock;
  FakeClockWaiter waiter(clock);
  std::string err;
  {
    ReplayCamera cam(spec_of("/nonexistent/replay"), CameraOptions{}, clock, waiter);
    EXPECT_FALSE(cam.open(&err));
    EXPECT_NE(err.find("is not a directory"), std::string::npos) << err;
  }
  TempDir d;
  {
    ReplayCamera cam(spec_of(d.str()), CameraOptions{}, clock, waiter);
    EXPECT_FALSE(cam.open(&err));
    EXPECT_NE(err.find("no frames"), std::string::npos) << err;
  }
  write_pairs(d, 2);
  test::write_file(d / "left_000002.png", test::png_bytes(kW, kH, 8, 0, image(kW, kH, 0)));
  {
    ReplayCamera cam(spec_of(d.str()), CameraOptions{}, clock, waiter);
    EXPECT_FALSE(cam.open(&err));
    EXPECT_NE(err.find("left_000002.png has no right image"), std::string::npos) << err;
  }
  test::write_file(d / "right_000002.png", test::png_bytes(kW + 2, kH, 8, 0, image(kW + 2, kH, 0)));
  {
    ReplayCamera cam(spec_of(d.str()), CameraOptions{}, clock, waiter);
    EXPECT_FALSE(cam.open(&err));
    EXPECT_NE(err.find("right_000002.png is 26x10"), std::string::npos) << err;
  }
  ReplaySpec s;
  EXPECT_FALSE(parse_replay_spec("dir?fps=3", &s, &err));
  EXPECT_NE(err.find("unknown parameter 'fps'"), std::string::npos) << err;
  EXPECT_FALSE(parse_replay_spec("dir?scale=-1", &s, &err));
  EXPECT_FALSE(parse_replay_spec("", &s, &err));
  // The query rules every scheme shares (uri_query.h).
  ASSERT_TRUE(parse_replay_spec("dir?scale=16&&scale=32&", &s, &err)) << err;
  EXPECT_EQ(s.disparity_scale, 32.0);  // the last of a repeated key wins
  for (const char* spec : {"dir?scale=inf", "dir?scale=", "dir?scale= 16"}) {
    EXPECT_FALSE(parse_replay_spec(spec, &s, &err)) << spec;
    EXPECT_NE(err.find("replay: scale must be a positive number, not '"), std::string::npos) << err;
  }
  EXPECT_FALSE(parse_replay_spec("dir?rectified", &s, &err));
  EXPECT_NE(err.find("replay: rectified must be 0 or 1, not ''"), std::string::npos) << err;
}

TEST(ReplayCamera, AFileDamagedAfterOpenIsIncompleteAndSkipped) {
  TempDir d;
  write_pairs(d, 3);
  FakeClock clock;
  FakeClockWaiter waiter(clock);
  ReplayCamera cam(spec_of(d.str()), CameraOptions{}, clock, waiter);
  std::string err;
  ASSERT_TRUE(cam.open(&err)) << err;
  const std::string good = test::png_bytes(kW, kH, 8, 0, image(kW, kH, 101));
  test::write_file(d / "right_000001.png", good.substr(0, good.size() - 25));
  ASSERT_TRUE(cam.start(&err));
  Buffers b(cam.info());
  EXPECT_EQ(cam.grab(b.frame, 0), FrameStatus::kOk);
  EXPECT_EQ(cam.grab(b.frame, 0), FrameStatus::kIncomplete);
  EXPECT_STREQ(cam.last_error(), "truncated PNG chunk");
  EXPECT_EQ(cam.grab(b.frame, 0), FrameStatus::kOk);
  EXPECT_EQ(b.frame.sequence, 2u);
  EXPECT_EQ(b.frame.left.data[0], 2);
  EXPECT_EQ(cam.counters().frames_incomplete, 1u);
  EXPECT_EQ(cam.counters().frames_ok, 2u);
}

TEST(ReplayCamera, GrabDoesNotAllocate) {
  ASSERT_TRUE(alloc_guard::active());
  TempDir d;
  write_pairs(d, 3);
  FakeClock clock;
  FakeClockWaiter waiter(clock);
  CameraOptions opt;
  opt.replay_loop = true;
  opt.replay_fps = 30.0;
  ReplayCamera cam(spec_of(d.str()), opt, clock, waiter);
  std::string err;
  ASSERT_TRUE(cam.open(&err)) << err;
  ASSERT_TRUE(cam.start(&err));
  Buffers b(cam.info());
  alloc_guard::ProcessScope scope;
  for (int i = 0; i < 20; ++i) ASSERT_EQ(cam.grab(b.frame, 1'000'000'000), FrameStatus::kOk);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::hal::replay
