// The GigE backend over real GVCP/GVSP on loopback, against Aravis's fake GigE Vision camera:
// in-process (serving patterns of our own) and the arv-fake-gv-camera-0.8 process with 5% of the
// stream packets dropped. Only one fake camera can listen on 127.0.0.1 at a time, so each test
// holds a file lock for the loopback camera (ctest runs test cases in parallel processes).
#include <gtest/gtest.h>

#include <chrono>

#include <arv.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

#include "gige_loopback.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/aravis/aravis_camera.h"

extern char** environ;

namespace stereonav::hal::aravis {
namespace {

constexpr const char* kAddress = "127.0.0.1";


// Pixel values the in-process camera serves: 8-bit gradient, or 16-bit disparity.
std::uint8_t pattern8(std::uint32_t x, std::uint32_t y) { return static_cast<std::uint8_t>(x * 3 + y * 7); }
std::uint16_t pattern16(std::uint32_t x, std::uint32_t y) { return static_cast<std::uint16_t>(16 * (x + 1) + y); }

// The geometry comes from the fake camera's registers: the buffer's own width/height are set only
// after the fill callback returns (the first frame after a change would be filled wrongly), and
// arv_buffer_get_data reports the received size, still 0 here: the fake camera sizes the buffer
// for the whole payload.
void fill(ArvBuffer* buffer, void* fake, guint32, guint32, ArvPixelFormat pixel_format) {
  auto* p = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  std::uint32_t w = 0, h = 0;
  arv_fake_camera_read_register(static_cast<ArvFakeCamera*>(fake), ARV_FAKE_CAMERA_REGISTER_WIDTH, &w);
  arv_fake_camera_read_register(static_cast<ArvFakeCamera*>(fake), ARV_FAKE_CAMERA_REGISTER_HEIGHT, &h);
  const std::size_t bpp = pixel_format == ARV_PIXEL_FORMAT_MONO_16 ? 2 : 1;
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      if (bpp == 2) {
        const std::uint16_t v = pattern16(x, y);  // little-endian on the wire
        p[2 * (y * w + x)] = static_cast<std::uint8_t>(v & 0xff);
        p[2 * (y * w + x) + 1] = static_cast<std::uint8_t>(v >> 8);
      } else {
        p[y * w + x] = pattern8(x, y);
      }
    }
  }
}

class InProcessFake {
 public:
  InProcessFake() : camera_(arv_gv_fake_camera_new(kAddress, "SNTEST01")) {
    if (running()) {
      ArvFakeCamera* fake = arv_gv_fake_camera_get_fake_camera(camera_);
      arv_fake_camera_set_fill_pattern(fake, &fill, fake);
    }
  }
  ~InProcessFake() { g_object_unref(camera_); }
  bool running() const { return camera_ && arv_gv_fake_camera_is_running(camera_); }

 private:
  ArvGvFakeCamera* camera_;
};

std::unique_ptr<AravisCamera> camera_for(const std::string& spec) {
  GigeSpec g;
  std::string err;
  EXPECT_TRUE(parse_gige_spec(test::gige_test_uri(spec), &g, &err)) << err;
  return std::make_unique<AravisCamera>(g);
}

// A camera on the in-process fake, opened and started; null (and *err says why) when either fails.
std::unique_ptr<AravisCamera> started_camera(const std::string& query, std::string* err) {
  auto cam = camera_for(std::string(kAddress) + query);
  if (!cam->open(err) || !cam->start(err)) return nullptr;
  return cam;
}

struct Buffers {
  ImageBuffer left, right, disparity;
  StereoFrame frame;
  explicit Buffers(const CameraInfo& info) {
    (info.kind == FrameKind::kDisparity ? disparity : left).allocate(info.width, info.height, info.format);
    if (info.kind == FrameKind::kStereoPair) right.allocate(info.width, info.height, info.format);
    frame.left = left.view();
    frame.right = right.view();
    frame.disparity = disparity.view();
  }
};

constexpr std::int64_t kSecond = 1'000'000'000;

TEST(GigeSpec, ParsesParametersAndRefusesBadOnes) {
  GigeSpec g;
  std::string err;
  ASSERT_TRUE(parse_gige_spec("cam-L?right=cam-R&pixel=Mono8&packet_size=8000&timeout_ms=40&fps=30", &g, &err)) << err;
  EXPECT_EQ(g.left, "cam-L");
  EXPECT_EQ(g.right, "cam-R");
  EXPECT_EQ(g.layout, Layout::kPair);  // implied by right=
  EXPECT_EQ(g.pixel, "Mono8");
  EXPECT_EQ(g.packet_size, 8000);
  EXPECT_EQ(g.frame_retention_ms, 40);
  EXPECT_EQ(g.fps, 30.0);
  ASSERT_TRUE(parse_gige_spec("192.168.1.20", &g, &err));
  EXPECT_EQ(g.layout, Layout::kMono);
  ASSERT_TRUE(parse_gige_spec("nerian?layout=disparity&scale=16&sync=time", &g, &err)) << err;
  EXPECT_EQ(g.layout, Layout::kDisparity);
  EXPECT_FALSE(parse_gige_spec("", &g, &err));
  EXPECT_FALSE(parse_gige_spec("a?layout=pair", &g, &err));
  EXPECT_NE(err.find("needs right="), std::string::npos) << err;
  EXPECT_FALSE(parse_gige_spec("a?packet_size=12", &g, &err));
  EXPECT_NE(err.find("packet_size must be 576..16384"), std::string::npos) << err;
  EXPECT_FALSE(parse_gige_spec("a?colour=1", &g, &err));
  EXPECT_NE(err.find("unknown parameter 'colour'"), std::string::npos) << err;
  EXPECT_FALSE(parse_gige_spec("a?right=b&layout=sbs", &g, &err));
  ASSERT_TRUE(parse_gige_spec("a?socket=udp", &g, &err)) << err;
  EXPECT_TRUE(g.udp_socket);
  ASSERT_TRUE(parse_gige_spec("a?socket=auto", &g, &err)) << err;
  EXPECT_FALSE(g.udp_socket);
  EXPECT_FALSE(parse_gige_spec("a?socket=raw", &g, &err));
  EXPECT_NE(err.find("socket must be auto or udp"), std::string::npos) << err;
  ASSERT_TRUE(parse_gige_spec("a?socket_buffer=auto", &g, &err)) << err;
  EXPECT_EQ(g.socket_buffer, -1);
  ASSERT_TRUE(parse_gige_spec("a?socket_buffer=4194304", &g, &err)) << err;
  EXPECT_EQ(g.socket_buffer, 4194304);
  EXPECT_FALSE(parse_gige_spec("a?socket_buffer=100", &g, &err));
  EXPECT_NE(err.find("socket_buffer must be auto or 65536..1073741824 bytes"), std::string::npos) << err;
}

// The query rules every scheme shares (uri_query.h): empty items skipped, the last of a repeated
// key wins, numbers whole and in range, an empty value refused by the key's own rule.
TEST(GigeSpec, SharedQueryRules) {
  GigeSpec g;
  std::string err;
  ASSERT_TRUE(parse_gige_spec("a?&fps=10&&fps=20&", &g, &err)) << err;
  EXPECT_EQ(g.fps, 20.0);
  const std::pair<const char*, const char*> refused[] = {
      {"a?packet_size=+600", "gige: packet_size must be 576..16384 bytes, not '+600'"},
      {"a?packet_size= 600", "gige: packet_size must be 576..16384 bytes, not ' 600'"},
      {"a?packet_size=600x", "gige: packet_size must be 576..16384 bytes, not '600x'"},
      {"a?scale=inf", "gige: scale must be a positive number, not 'inf'"},
      {"a?right=", "gige: right must name the right camera, not ''"},
      {"a?resend", "gige: resend must be 0 or 1, not ''"},
  };
  for (const auto& [spec, message] : refused) {
    EXPECT_FALSE(parse_gige_spec(spec, &g, &err)) << spec;
    EXPECT_EQ(err, message);
  }
}

// The realtime -> monotonic conversion on injected clock readings (no camera needed).
TEST(ArrivalStamp, IsTheRealtimeAgeBeforeNowOnTheMonotonicClock) {
  constexpr std::int64_t kS = 1000000000;
  // Arrived 30 ms before the grab: stamped 30 ms before monotonic now.
  EXPECT_EQ(arrival_to_monotonic_ns(1700000000 * kS, 1700000000 * kS + 30000000, 500 * kS), 500 * kS - 30000000);
}

TEST(ArrivalStamp, RealtimeClockSteppedBackNeverGivesAFutureStamp) {
  constexpr std::int64_t kS = 1000000000;
  // Arrival read at realtime T; before the grab the realtime clock stepped back 2 s (NTP).
  const std::int64_t arrival = 1700000000 * kS, now_rt = arrival - 2 * kS + 10000000, now_mono = 500 * kS;
  const std::int64_t stamp = arrival_to_monotonic_ns(arrival, now_rt, now_mono);
  EXPECT_LE(stamp, now_mono) << "stamped " << (stamp - now_mono) / 1000000 << " ms in the future";
  // Stepped forward: the frame looks old (the gate stops), still never in the future.
  EXPECT_EQ(arrival_to_monotonic_ns(arrival, arrival + 5 * kS, now_mono), now_mono - 5 * kS);
}

TEST(AravisCamera, NoCameraIsAClearError) {
  auto cam = camera_for("no-such-camera-here");
  std::string err;
  EXPECT_FALSE(cam->open(&err));
  EXPECT_NE(err.find("cannot open camera 'no-such-camera-here'"), std::string::npos) << err;
}

TEST(AravisCamera, InProcessFakeMonoPixelsAndNoAllocationInOurThread) {
  test::LoopbackLock lock;
  InProcessFake fake;
  ASSERT_TRUE(fake.running());
  auto cam = camera_for(std::string(kAddress) + "?width=96&height=40&fps=200&pixel=Mono8&packet_size=1400");
  std::string err;
  ASSERT_TRUE(cam->open(&err)) << err;
  EXPECT_EQ(cam->info().kind, FrameKind::kMono);
  EXPECT_EQ(cam->info().width, 96);
  EXPECT_EQ(cam->info().height, 40);
  EXPECT_EQ(cam->info().format, PixelFormat::kMono8);
  ASSERT_TRUE(cam->start(&err)) << err;
  Buffers b(cam->info());
  ASSERT_EQ(cam->grab(b.frame, 5 * kSecond), FrameStatus::kOk);  // the first may warm GLib up
  alloc_guard::Scope ours;
  alloc_guard::ProcessScope everyone;
  int ok = 0;
  for (int i = 0; i < 30; ++i) {
    if (cam->grab(b.frame, 2 * kSecond) != FrameStatus::kOk) continue;
    ++ok;
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 96; ++x)
        ASSERT_EQ(b.frame.left.data[y * 96 + x], pattern8(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)));
  }
  EXPECT_EQ(ours.allocations(), 0u);
  std::printf("allocations over 30 grabs: this thread %llu, whole process (fake camera + Aravis threads) %llu\n",
              static_cast<unsigned long long>(ours.allocations()),
              static_cast<unsigned long long>(everyone.allocations()));
  EXPECT_EQ(ok, 30);
  const CameraCounters c = cam->counters();
  EXPECT_EQ(c.frames_ok, 31u);
  EXPECT_EQ(c.frames_incomplete, 0u);
  EXPECT_EQ(c.packets_lost, 0u);
  cam->stop();
}

TEST(AravisCamera, InProcessFakeSideBySideAndDisparity) {
  test::LoopbackLock lock;
  InProcessFake fake;
  ASSERT_TRUE(fake.running());
  std::string err;
  {
    auto cam = camera_for(std::string(kAddress) + "?layout=sbs&width=64&height=20&fps=200&pixel=Mono8");
    ASSERT_TRUE(cam->open(&err)) << err;
    EXPECT_EQ(cam->info().kind, FrameKind::kStereoPair);
    EXPECT_EQ(cam->info().width, 32);
    ASSERT_TRUE(cam->start(&err)) << err;
    Buffers b(cam->info());
    ASSERT_EQ(cam->grab(b.frame, 5 * kSecond), FrameStatus::kOk);
    for (std::uint32_t y = 0; y < 20; ++y) {
      for (std::uint32_t x = 0; x < 32; ++x) {
        ASSERT_EQ(b.frame.left.data[y * 32 + x], pattern8(x, y));
        ASSERT_EQ(b.frame.right.data[y * 32 + x], pattern8(x + 32, y));
      }
    }
  }
  {
    auto cam = camera_for(std::string(kAddress) + "?layout=disparity&pixel=Mono16&width=50&height=10&fps=200&scale=16");
    ASSERT_TRUE(cam->open(&err)) << err;
    EXPECT_EQ(cam->info().kind, FrameKind::kDisparity);
    EXPECT_EQ(cam->info().format, PixelFormat::kDisparity16);
    EXPECT_EQ(cam->info().disparity_scale, 16.0);
    ASSERT_TRUE(cam->start(&err)) << err;
    Buffers b(cam->info());
    ASSERT_EQ(cam->grab(b.frame, 5 * kSecond), FrameStatus::kOk);
    for (std::uint32_t y = 0; y < 10; ++y) {
      for (std::uint32_t x = 0; x < 50; ++x) {
        std::uint16_t v;
        std::memcpy(&v, b.frame.disparity.data + 2 * (y * 50 + x), 2);
        ASSERT_EQ(v, pattern16(x, y));
      }
    }
  }
  {
    auto cam = camera_for(std::string(kAddress) + "?layout=disparity&pixel=Mono8");
    EXPECT_FALSE(cam->open(&err));
    EXPECT_NE(err.find("layout=disparity needs PixelFormat Coord3D_C16 or Mono16"), std::string::npos) << err;
  }
}

// socket=udp: the plain UDP receive path (as root, Aravis otherwise takes its packet socket).
TEST(AravisCamera, InProcessFakeOverAPlainUdpSocket) {
  test::LoopbackLock lock;
  InProcessFake fake;
  ASSERT_TRUE(fake.running());
  std::string err;
  auto cam = started_camera("?width=32&height=8&fps=200&socket=udp", &err);
  ASSERT_NE(cam, nullptr) << err;
  Buffers b(cam->info());
  int ok = 0;
  for (int i = 0; i < 10; ++i) ok += cam->grab(b.frame, 5 * kSecond) == FrameStatus::kOk ? 1 : 0;
  EXPECT_EQ(ok, 10) << cam->last_error();
}

TEST(AravisCamera, ControlLossIsReportedThenReconnected) {
  test::LoopbackLock lock;
  InProcessFake fake;
  ASSERT_TRUE(fake.running());
  std::string err;
  auto cam = started_camera("?width=32&height=8&fps=200", &err);
  ASSERT_NE(cam, nullptr) << err;
  Buffers b(cam->info());
  ASSERT_EQ(cam->grab(b.frame, 5 * kSecond), FrameStatus::kOk);
  cam->simulate_control_lost();
  EXPECT_EQ(cam->grab(b.frame, kSecond), FrameStatus::kDisconnected);
  EXPECT_EQ(cam->counters().disconnects, 1u);
  // Reconnecting waits for the fake to give up the lost connection's control: on a busy host that
  // can take more than a few tries, so try until a generous deadline rather than a fixed count.
  FrameStatus s = FrameStatus::kDisconnected;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int tries = 0;
  while (s != FrameStatus::kOk && std::chrono::steady_clock::now() < deadline) {
    s = cam->grab(b.frame, 5 * kSecond);
    ++tries;
  }
  EXPECT_EQ(s, FrameStatus::kOk) << cam->last_error() << " after " << tries << " tries";
  EXPECT_EQ(cam->counters().reconnects, 1u);
}

// Two cameras: Aravis's non-network fake device ("Fake" interface) opened twice gives two
// independent cameras whose frame counters run alike, so frame-id pairing must give left and
// right images of the same frame (the fake pattern shifts with every frame).
TEST(AravisCamera, PairOfFakeDevicesIsPairedByFrameId) {
  arv_enable_interface("Fake");
  auto cam = camera_for("Fake_1?right=Fake_1&width=32&height=8&fps=100&pixel=Mono8");
  std::string err;
  ASSERT_TRUE(cam->open(&err)) << err;
  EXPECT_EQ(cam->info().kind, FrameKind::kStereoPair);
  EXPECT_EQ(cam->info().width, 32);
  EXPECT_NE(cam->info().description.find(" + "), std::string::npos) << cam->info().description;
  ASSERT_TRUE(cam->start(&err)) << err;
  Buffers b(cam->info());
  int ok = 0;
  std::uint64_t last = 0;
  for (int i = 0; i < 10; ++i) {
    if (cam->grab(b.frame, 2 * kSecond) != FrameStatus::kOk) continue;
    if (ok > 0) {
      EXPECT_GT(b.frame.sequence, last);
    }
    last = b.frame.sequence;
    ++ok;
    const std::uint8_t* l = b.frame.left.data;
    for (int p = 0; p < 32 * 8; ++p) {
      ASSERT_EQ(l[p], (l[0] + p % 32 + p / 32) % 255);
      ASSERT_EQ(b.frame.right.data[p], l[p]) << "left and right come from different frames";
    }
  }
  EXPECT_EQ(ok, 10);
  EXPECT_EQ(cam->counters().frames_ok, 10u);
}

// The fake camera process, killed at the end.
class FakeProcess {
 public:
  explicit FakeProcess(const char* loss_per_thousand) {
    const char* argv[] = {"arv-fake-gv-camera-0.8", "-i", kAddress, "-s", "SNLOSS01", "-r", loss_per_thousand, nullptr};
    started_ = posix_spawnp(&pid_, argv[0], nullptr, nullptr, const_cast<char**>(argv), environ) == 0;
  }
  ~FakeProcess() {
    if (!started_) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  bool started() const { return started_; }
  bool alive() const { return started_ && waitpid(pid_, nullptr, WNOHANG) == 0; }

 private:
  pid_t pid_ = 0;
  bool started_ = false;
};

TEST(AravisCamera, FakeProcessWithFivePercentPacketLoss) {
  test::LoopbackLock lock;
  FakeProcess fake("50");
  if (!fake.started()) GTEST_SKIP() << "arv-fake-gv-camera-0.8 not installed (Debian: aravis-tools)";
  // 64x32 Mono8 in 1400-byte packets: leader, 2 data packets, trailer; resend off (the fake
  // camera does not answer resend requests), so about one frame in five loses a packet.
  auto cam = camera_for(std::string(kAddress) + "?width=64&height=32&fps=200&packet_size=1400&resend=0&timeout_ms=20");
  std::string err;
  bool opened = false;
  for (int i = 0; i < 10 && !opened && fake.alive(); ++i) opened = cam->open(&err);  // waits for the process
  ASSERT_TRUE(opened) << err;
  ASSERT_TRUE(cam->start(&err)) << err;
  Buffers b(cam->info());
  constexpr int kGrabs = 200;
  int ok = 0, incomplete = 0, timeout = 0;
  ASSERT_EQ(cam->grab(b.frame, 5 * kSecond) == FrameStatus::kDisconnected, false);  // warm-up, not counted below
  const CameraCounters warm = cam->counters();
  alloc_guard::Scope ours;
  alloc_guard::ProcessScope everyone;  // the fake camera is another process: this is Aravis's threads + ours
  for (int i = 0; i < kGrabs; ++i) {
    const FrameStatus s = cam->grab(b.frame, kSecond);
    ASSERT_NE(s, FrameStatus::kDisconnected) << cam->last_error();
    if (s == FrameStatus::kIncomplete) ++incomplete;
    if (s == FrameStatus::kTimeout) ++timeout;
    if (s != FrameStatus::kOk) continue;
    ++ok;
    // The fake camera's own pattern: value(x, y) = (value(0, 0) + x + y) mod 255, shifting per frame.
    const std::uint8_t* p = b.frame.left.data;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 64; ++x) ASSERT_EQ(p[y * 64 + x], (p[0] + x + y) % 255) << "frame " << i << " x " << x << " y " << y;
  }
  const std::uint64_t ours_n = ours.allocations(), everyone_n = everyone.allocations();
  CameraCounters c = cam->counters();
  c.frames_ok -= warm.frames_ok;
  c.frames_incomplete -= warm.frames_incomplete;
  c.frames_timeout -= warm.frames_timeout;
  EXPECT_EQ(ours_n, 0u);
  std::printf("allocations over %d grabs: this thread %llu, process (Aravis stream + heartbeat threads) %llu\n", kGrabs,
              static_cast<unsigned long long>(ours_n), static_cast<unsigned long long>(everyone_n));
  std::printf("5%% loss, %d grabs: ok %d, incomplete %d, timeout %d; packets lost %llu, sequence gaps %llu\n", kGrabs,
              ok, incomplete, timeout, static_cast<unsigned long long>(c.packets_lost),
              static_cast<unsigned long long>(c.sequence_gaps));
  EXPECT_EQ(static_cast<std::uint64_t>(ok), c.frames_ok);
  EXPECT_EQ(static_cast<std::uint64_t>(incomplete), c.frames_incomplete);
  EXPECT_EQ(static_cast<std::uint64_t>(timeout), c.frames_timeout);
  EXPECT_EQ(c.frames_ok + c.frames_incomplete + c.frames_timeout, static_cast<std::uint64_t>(kGrabs));
  EXPECT_GT(ok, kGrabs / 2);
  EXPECT_GT(incomplete, 0);
  EXPECT_GT(c.packets_lost, 0u);
}

}  // namespace
}  // namespace stereonav::hal::aravis
