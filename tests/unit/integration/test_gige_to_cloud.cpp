// End to end: Aravis's in-process fake GigE Vision camera serves a side-by-side stereo pair that
// StereoRenderer drew of a scene of known geometry, over real GVCP/GVSP on 127.0.0.1; the camera is
// opened through hal::make_camera("gige:...?layout=sbs..."), every frame goes through the stereo
// front end (fixed-bm, the allocation-free matcher) and the cloud is checked against the
// renderer's depth. A second case drops 5 % of the stream packets: no damaged frame may reach the
// pipeline and every grab is one of ok / incomplete / timeout.
//
// Size: the fake camera's sensor is at most 2048 x 2048, so a 1280x720 pair side by side (2560
// wide) does not fit; 1024x576 per eye (2048x576 side by side, same 16:9 and the same field of
// view as the 1280x720 test rig) is the largest that does.
#include <gtest/gtest.h>

#include <arv.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../stereo/stereo_test_calibration.h"
#include "../stereo/stereo_test_scene.h"
#include "gige_loopback.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/camera.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav {
namespace {

constexpr const char* kAddress = "127.0.0.1";
constexpr std::int64_t kSecond = 1'000'000'000;
// Columns 0..3 of the left image carry the frame's serial number in every row (little-endian), so a
// frame patched together from packets of different frames is detectable. The matcher never yields
// a point there (the leftmost num_disparities columns have no match), so the stamp costs nothing.
constexpr int kStampColumns = 4;


// What the fake camera serves: the rendered pair side by side (left | right), 2W x H Mono8, with
// the serial stamp. Filled from the fake camera's thread.
struct SideBySideSource {
  int eye_width = 0, height = 0;
  std::vector<std::uint8_t> image;  // 2W x H
  std::atomic<std::uint32_t> serial{0};
  std::atomic<std::uint32_t> wrong_geometry{0};  // fill calls whose registers did not match
  ArvFakeCamera* fake = nullptr;
};

void fill_side_by_side(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {
  auto* src = static_cast<SideBySideSource*>(data);
  auto* p = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  const std::size_t w2 = static_cast<std::size_t>(2 * src->eye_width);
  // The fake camera sizes the buffer for its Width x Height registers (set through the URI); the
  // buffer's own width/height are only set after this callback returns.
  std::uint32_t w = 0, h = 0;
  arv_fake_camera_read_register(src->fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, &w);
  arv_fake_camera_read_register(src->fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, &h);
  if (w != w2 || h != static_cast<std::uint32_t>(src->height)) {
    src->wrong_geometry.fetch_add(1);
    return;
  }
  std::memcpy(p, src->image.data(), src->image.size());
  const std::uint32_t s = src->serial.fetch_add(1) + 1;
  for (int y = 0; y < src->height; ++y) std::memcpy(p + static_cast<std::size_t>(y) * w2, &s, kStampColumns);
}

class FakeGige {
 public:
  // lost_per_thousand > 0: the fake camera drops that many of every 1000 stream packets.
  FakeGige(SideBySideSource* source, int lost_per_thousand) {
    GObjectClass* klass = G_OBJECT_CLASS(g_type_class_ref(ARV_TYPE_GV_FAKE_CAMERA));
    GParamSpec* loss = g_object_class_find_property(klass, "gvsp-lost-ratio");
    if (lost_per_thousand == 0 || loss == nullptr) {
      camera_ = arv_gv_fake_camera_new(kAddress, "SNE2E001");
    } else if (G_PARAM_SPEC_VALUE_TYPE(loss) == G_TYPE_DOUBLE) {
      camera_ = ARV_GV_FAKE_CAMERA(g_object_new(ARV_TYPE_GV_FAKE_CAMERA, "interface-name", kAddress, "serial-number",
                                                "SNE2E002", "gvsp-lost-ratio", lost_per_thousand / 1000.0, nullptr));
    }
    loss_supported_ = loss != nullptr && G_PARAM_SPEC_VALUE_TYPE(loss) == G_TYPE_DOUBLE;
    g_type_class_unref(klass);
    if (running()) {
      source->fake = arv_gv_fake_camera_get_fake_camera(camera_);
      arv_fake_camera_set_fill_pattern(source->fake, &fill_side_by_side, source);
    }
  }
  ~FakeGige() {
    if (camera_ != nullptr) g_object_unref(camera_);
  }
  bool running() const { return camera_ != nullptr && arv_gv_fake_camera_is_running(camera_); }
  bool loss_supported() const { return loss_supported_; }

 private:
  ArvGvFakeCamera* camera_ = nullptr;
  bool loss_supported_ = false;
};

// A rendered pair of the stereo test room and its depth truth, with the side-by-side image.
struct Truth {
  sim::PinholeCamera cam;
  test::RenderedPair pair;
};

std::unique_ptr<Truth> render(const sim::PinholeCamera& cam, SideBySideSource* source) {
  auto t = std::make_unique<Truth>();
  t->cam = cam;
  t->pair = test::render_test_pair(cam);
  const int w = static_cast<int>(cam.width), h = static_cast<int>(cam.height);
  source->eye_width = w;
  source->height = h;
  source->image.assign(static_cast<std::size_t>(2 * w) * h, 0);
  for (int y = 0; y < h; ++y) {
    std::memcpy(&source->image[static_cast<std::size_t>(y) * 2 * w], t->pair.left.view().data + y * t->pair.left.view().stride, w);
    std::memcpy(&source->image[static_cast<std::size_t>(y) * 2 * w + w], t->pair.right.view().data + y * t->pair.right.view().stride, w);
  }
  return t;
}

// A good frame is exactly what was served: one serial in every row, the rest the rendered pair.
bool frame_is_intact(const hal::StereoFrame& f, const Truth& t, std::uint32_t* serial) {
  const int w = static_cast<int>(t.cam.width), h = static_cast<int>(t.cam.height);
  std::memcpy(serial, f.left.data, kStampColumns);
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* l = f.left.data + y * f.left.stride;
    const std::uint8_t* r = f.right.data + y * f.right.stride;
    if (std::memcmp(l, serial, kStampColumns) != 0) return false;
    if (std::memcmp(l + kStampColumns, t.pair.left.view().data + y * t.pair.left.view().stride + kStampColumns,
                    w - kStampColumns) != 0)
      return false;
    if (std::memcmp(r, t.pair.right.view().data + y * t.pair.right.view().stride, w) != 0) return false;
  }
  return true;
}

struct Geometry {
  double valid_fraction = 0;  // points / pixels
  double within_3pc = 0;      // of the points where the renderer has depth: within 3 % of it
};

Geometry geometry(const cloud::PointCloud& cloud, const std::vector<float>& depth) {
  std::size_t valid = 0, with_truth = 0, good = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float z = cloud.z()[i];
    if (!std::isfinite(z)) continue;
    ++valid;
    const float t = depth[i];
    if (!std::isfinite(t)) continue;
    ++with_truth;
    if (std::fabs(z - t) <= 0.03f * t) ++good;
  }
  return {static_cast<double>(valid) / static_cast<double>(cloud.size()),
          with_truth ? static_cast<double>(good) / static_cast<double>(with_truth) : 0.0};
}

struct Opened {
  std::unique_ptr<hal::StereoCamera> camera;
  hal::ImageBuffer left, right;
  hal::StereoFrame frame;
};

void open_sbs(const std::string& uri, int eye_width, int height, Opened* o) {
  std::string err;
  o->camera = hal::make_camera(test::gige_test_uri(uri), hal::CameraOptions{}, &err);
  ASSERT_NE(o->camera, nullptr) << err;
  ASSERT_TRUE(o->camera->open(&err)) << err;
  const hal::CameraInfo& info = o->camera->info();
  ASSERT_EQ(info.kind, hal::FrameKind::kStereoPair);
  ASSERT_EQ(info.format, hal::PixelFormat::kMono8);
  ASSERT_EQ(info.width, eye_width);
  ASSERT_EQ(info.height, height);
  o->left.allocate(info.width, info.height, info.format);
  o->right.allocate(info.width, info.height, info.format);
  o->frame.left = o->left.view();
  o->frame.right = o->right.view();
  ASSERT_TRUE(o->camera->start(&err)) << err;
}

stereo::StereoPipelineConfig fixed_bm() {
  stereo::StereoPipelineConfig cfg;
  cfg.matcher.kind = stereo::MatcherKind::kFixedBm;
  return cfg;
}

// 1024x576 per eye at the 1280x720 rig's field of view (f 560 px, B 0.12 m): disparities ~10..48 px.
sim::PinholeCamera eye_1024x576() { return sim::PinholeCamera{1024, 576, 560.f, 560.f, 511.5f, 287.5f, 0.12f}; }

TEST(GigeToCloud, SideBySideFramesReachTheCloudWithTheRenderedGeometry) {
  test::LoopbackLock lock;
  SideBySideSource source;
  const std::unique_ptr<Truth> truth = render(eye_1024x576(), &source);
  FakeGige fake(&source, 0);
  ASSERT_TRUE(fake.running());
  Opened cam;
  // The fake camera ignores resend requests; 8 KiB packets keep the burst short on loopback.
  open_sbs(std::string("gige:") + kAddress + "?layout=sbs&width=2048&height=576&pixel=Mono8&packet_size=8192&fps=20",
           1024, 576, &cam);
  if (HasFatalFailure()) return;

  stereo::StereoPipeline pipeline;
  pipeline.init(test::calibration_for(truth->cam), fixed_bm());
  cloud::PointCloud cloud(pipeline.points_capacity());

  // Under emulation the first frame after start is often lost whole (134 packets): the emulated
  // stream thread is still setting up while the fake camera sends it. Counted from after it there.
  hal::CameraCounters warm{};
  if (test::kUnderEmulation) {
    ASSERT_NE(cam.camera->grab(cam.frame, 5 * kSecond), hal::FrameStatus::kDisconnected);
    warm = cam.camera->counters();
  }
  // Loopback drops nothing, but a receiver starved of CPU (emulation, a loaded host) overflows its
  // socket and loses whole frames, which the fake camera never resends. What must hold under any
  // load: every grab is accounted for, and the whole frames that arrive are intact and measured.
  constexpr int kGrabs = 6;
  constexpr int kMaxGrabs = 3 * kGrabs;
  int ok = 0, grabs = 0;
  std::uint32_t last_serial = 0;
  std::uint64_t frame_allocations = 0;
  for (int i = 0; i < kMaxGrabs && ok < kGrabs; ++i) {
    ++grabs;
    const hal::FrameStatus s = cam.camera->grab(cam.frame, 5 * kSecond);
    ASSERT_NE(s, hal::FrameStatus::kDisconnected);
    if (s != hal::FrameStatus::kOk) continue;
    ++ok;
    std::uint32_t serial = 0;
    ASSERT_TRUE(frame_is_intact(cam.frame, *truth, &serial)) << "grab " << i;
    EXPECT_GT(serial, last_serial);
    last_serial = serial;
    hal::alloc_guard::Scope ours;  // grab -> cloud in this thread: the pipeline part
    ASSERT_EQ(pipeline.process(cam.frame, cloud), Status::kOk);
    frame_allocations += ours.allocations();
    ASSERT_EQ(cloud.width(), 1024u);
    ASSERT_EQ(cloud.height(), 576u);
    const Geometry g = geometry(cloud, truth->pair.depth);
    std::printf("frame %u: points for %.4f of the pixels, %.4f of them within 3%% of the rendered depth\n", serial,
                g.valid_fraction, g.within_3pc);
    EXPECT_GE(g.valid_fraction, 0.60);
    EXPECT_GE(g.within_3pc, 0.95);
  }
  cam.camera->stop();
  EXPECT_EQ(frame_allocations, 0u);
  EXPECT_EQ(source.wrong_geometry.load(), 0u);
  hal::CameraCounters c = cam.camera->counters();
  c.frames_ok -= warm.frames_ok;
  c.frames_incomplete -= warm.frames_incomplete;
  c.frames_timeout -= warm.frames_timeout;
  c.packets_lost -= warm.packets_lost;
  EXPECT_EQ(static_cast<std::uint64_t>(ok), c.frames_ok);
  EXPECT_EQ(c.frames_ok + c.frames_incomplete + c.frames_timeout, static_cast<std::uint64_t>(grabs));
  std::printf("%d grabs: ok %d, incomplete %llu, timeout %llu, packets lost %llu\n", grabs, ok,
              static_cast<unsigned long long>(c.frames_incomplete), static_cast<unsigned long long>(c.frames_timeout),
              static_cast<unsigned long long>(c.packets_lost));
  // A lost frame is a whole burst overflowed, never a corrupt one passed on (checked above).
  EXPECT_EQ(ok, kGrabs) << "fewer than " << kGrabs << " whole frames in " << kMaxGrabs << " grabs";
}

// 320x240 per eye (the simulator's size) so that a frame is 11 packets of 16 KiB and about half of
// the frames survive 5 % packet loss; f 350 px, B 0.24 m keep the room's disparities at 6..30 px.
sim::PinholeCamera eye_320x240() { return sim::PinholeCamera{320, 240, 350.f, 350.f, 159.5f, 119.5f, 0.24f}; }

TEST(GigeToCloud, WithFivePercentPacketLossOnlyWholeFramesReachThePipeline) {
  test::LoopbackLock lock;
  SideBySideSource source;
  const std::unique_ptr<Truth> truth = render(eye_320x240(), &source);
  FakeGige fake(&source, 50);
  if (!fake.loss_supported()) GTEST_SKIP() << "this Aravis has no gvsp-lost-ratio property on its fake camera";
  ASSERT_TRUE(fake.running());
  Opened cam;
  open_sbs(std::string("gige:") + kAddress +
               "?layout=sbs&width=640&height=240&pixel=Mono8&packet_size=16384&fps=100&resend=0&timeout_ms=30",
           320, 240, &cam);
  if (HasFatalFailure()) return;

  stereo::StereoPipeline pipeline;
  stereo::StereoPipelineConfig cfg = fixed_bm();
  cfg.matcher.block_size = 9;  // a 15 px block at 320x240 smears depth edges over many pixels
  pipeline.init(test::calibration_for(truth->cam), cfg);
  cloud::PointCloud cloud(pipeline.points_capacity());

  constexpr int kGrabs = 120;
  int ok = 0, incomplete = 0, timeout = 0, processed = 0, geometry_good = 0;
  double worst_within = 1.0;
  for (int i = 0; i < kGrabs; ++i) {
    const hal::FrameStatus s = cam.camera->grab(cam.frame, kSecond);
    ASSERT_NE(s, hal::FrameStatus::kDisconnected);
    if (s == hal::FrameStatus::kIncomplete) ++incomplete;
    if (s == hal::FrameStatus::kTimeout) ++timeout;
    if (s != hal::FrameStatus::kOk) continue;  // what the run loop does: only kOk goes on
    ++ok;
    std::uint32_t serial = 0;
    ASSERT_TRUE(frame_is_intact(cam.frame, *truth, &serial)) << "a damaged frame was returned as ok, grab " << i;
    ASSERT_EQ(pipeline.process(cam.frame, cloud), Status::kOk);
    ++processed;
    const Geometry g = geometry(cloud, truth->pair.depth);
    worst_within = std::min(worst_within, g.within_3pc);
    if (g.within_3pc >= 0.95 && g.valid_fraction >= 0.5) ++geometry_good;
  }
  cam.camera->stop();
  const hal::CameraCounters c = cam.camera->counters();
  std::printf("5%% loss, %d grabs: ok %d, incomplete %d, timeout %d; packets lost %llu, sequence gaps %llu; "
              "worst frame %.4f of points within 3%%\n",
              kGrabs, ok, incomplete, timeout, static_cast<unsigned long long>(c.packets_lost),
              static_cast<unsigned long long>(c.sequence_gaps), worst_within);
  EXPECT_EQ(static_cast<std::uint64_t>(ok), c.frames_ok);
  EXPECT_EQ(static_cast<std::uint64_t>(incomplete), c.frames_incomplete);
  EXPECT_EQ(static_cast<std::uint64_t>(timeout), c.frames_timeout);
  EXPECT_EQ(c.frames_ok + c.frames_incomplete + c.frames_timeout, static_cast<std::uint64_t>(kGrabs));
  EXPECT_GT(incomplete, 0);  // the loss did happen and was counted
  EXPECT_GT(c.packets_lost, 0u);
  EXPECT_GT(ok, 10);
  EXPECT_EQ(processed, ok);
  EXPECT_EQ(geometry_good, ok);
}

}  // namespace
}  // namespace stereonav
