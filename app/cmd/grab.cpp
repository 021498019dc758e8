// `stereonav grab`: open any supported camera by URI, grab N frames and account for every one
// (ok / incomplete / timeout / disconnected) with the backend's counters: a camera diagnostic.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/camera.h"
#include "stereonav/hal/clock.h"
#include "stereonav/io/png.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav grab --camera URI [--frames N] [--timeout-ms T] [--fps F] [--loop] [--save DIR] [--json]\n"
    "  --camera URI: replay:<dir>, gige:<name-or-address>[?...], uvc:<vid:pid[:serial]>[?...]\n"
    "      (docs/cameras.md). A single GigE camera is accepted as a mono source.\n"
    "  --frames N (default 10): grabs to make; each ends ok, incomplete, timeout or disconnected.\n"
    "  --timeout-ms T (default 1000): how long one grab waits for a frame.\n"
    "  --fps F, --loop: replay only: play at F frames/s (default: as fast as possible), start over at the end.\n"
    "  --save DIR: write every ok frame: left_NNNNNN.png, right_NNNNNN.png (pairs), mono_NNNNNN.png,\n"
    "      disparity_NNNNNN.png (16-bit gray, the raw values: `replay:DIR?scale=S` reads them back,\n"
    "      S the camera's disparity_scale in the JSON).\n"
    "  --json: one JSON object: frames_ok, frames_incomplete, frames_timeout, frames_disconnected, fps, elapsed_s,\n"
    "      the camera counters, width, height, kind, format, heap_allocations (in grab, after the first).\n";

const char* kind_name(hal::FrameKind k) {
  switch (k) {
    case hal::FrameKind::kStereoPair: return "stereo_pair";
    case hal::FrameKind::kDisparity: return "disparity";
    case hal::FrameKind::kMono: return "mono";
  }
  return "unknown";
}

const char* format_name(hal::PixelFormat f) {
  switch (f) {
    case hal::PixelFormat::kMono8: return "mono8";
    case hal::PixelFormat::kBgr8: return "bgr8";
    case hal::PixelFormat::kDisparity16: return "disparity16";
  }
  return "unknown";
}

// An 8-bit image as PNG (BGR turned to PNG's RGB).
void save_png(const std::string& path, const hal::ImageView& v) {
  const int ch = v.format == hal::PixelFormat::kBgr8 ? 3 : 1;
  std::vector<std::uint8_t> px(static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.height) * ch);
  for (int y = 0; y < v.height; ++y) {
    const std::uint8_t* s = v.data + static_cast<std::size_t>(y) * v.stride;
    std::uint8_t* d = px.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(v.width) * ch;
    for (int x = 0; x < v.width; ++x) {
      for (int c = 0; c < ch; ++c) d[x * ch + c] = s[x * ch + (ch == 3 ? 2 - c : 0)];
    }
  }
  io::write_png(path, v.width, v.height, ch, px.data());
}

// A 16-bit disparity image as a 16-bit gray PNG of its raw values (what `replay:` reads back).
void save_png16(const std::string& path, const hal::ImageView& v) {
  std::vector<std::uint16_t> px(static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.height));
  for (int y = 0; y < v.height; ++y) {
    std::memcpy(px.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(v.width),
                v.data + static_cast<std::size_t>(y) * v.stride, static_cast<std::size_t>(v.width) * 2);
  }
  io::write_png16(path, v.width, v.height, px.data());
}

void save_frame(const std::string& dir, std::uint64_t n, const hal::CameraInfo& info, const hal::StereoFrame& frame) {
  char idx[32];
  std::snprintf(idx, sizeof idx, "%06llu", static_cast<unsigned long long>(n));
  switch (info.kind) {
    case hal::FrameKind::kStereoPair:
      save_png(dir + "/left_" + idx + ".png", frame.left);
      save_png(dir + "/right_" + idx + ".png", frame.right);
      break;
    case hal::FrameKind::kMono: save_png(dir + "/mono_" + idx + ".png", frame.left); break;
    case hal::FrameKind::kDisparity: save_png16(dir + "/disparity_" + idx + ".png", frame.disparity); break;
  }
}

}  // namespace

int cmd_grab(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {{"help", false},      {"camera", true}, {"frames", true},
                                         {"timeout-ms", true}, {"fps", true},    {"loop", false},
                                         {"save", true},       {"json", false}};
  const CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto uri = args.str("camera");
  if (!uri) throw UsageError("--camera URI is required");
  const auto frames = static_cast<std::uint64_t>(args.integer_or("frames", 10, 1, 100000000));
  const std::int64_t timeout_ns = args.integer_or("timeout-ms", 1000, 0, 3600000) * 1000000;
  hal::CameraOptions options;
  options.replay_fps = args.number_or("fps", 0.0, 0.0, 100000.0);
  options.replay_loop = args.has("loop");
  const auto save_dir = args.str("save");
  const bool json = args.has("json");

  std::string error;
  std::unique_ptr<hal::StereoCamera> camera = hal::make_camera(*uri, options, &error);
  if (!camera) throw std::runtime_error(error);
  if (!camera->open(&error)) throw std::runtime_error("cannot open camera " + *uri + ": " + error);
  const hal::CameraInfo info = camera->info();
  hal::ImageBuffer left, right, disparity;
  if (info.kind == hal::FrameKind::kDisparity) {
    disparity.allocate(info.width, info.height, info.format);
  } else {
    left.allocate(info.width, info.height, info.format);
    if (info.kind == hal::FrameKind::kStereoPair) right.allocate(info.width, info.height, info.format);
  }
  hal::StereoFrame frame;
  frame.left = left.view();
  frame.right = right.view();
  frame.disparity = disparity.view();
  if (!camera->start(&error)) throw std::runtime_error("cannot start camera " + *uri + ": " + error);

  hal::SteadyClock clock;
  const std::int64_t started_ns = clock.now_ns();
  std::uint64_t ok = 0, incomplete = 0, timeout = 0, disconnected = 0, allocations = 0;
  std::int64_t first_ok_ns = 0, last_ok_ns = 0;
  for (std::uint64_t i = 0; i < frames; ++i) {
    hal::alloc_guard::Scope guard;
    const hal::FrameStatus s = camera->grab(frame, timeout_ns);
    if (i > 0) allocations += guard.allocations();
    const std::int64_t now = clock.now_ns();
    switch (s) {
      case hal::FrameStatus::kOk:
        if (ok == 0) first_ok_ns = now;
        last_ok_ns = now;
        if (save_dir) save_frame(*save_dir, ok, info, frame);
        ++ok;
        break;
      case hal::FrameStatus::kIncomplete: ++incomplete; break;
      case hal::FrameStatus::kTimeout: ++timeout; break;
      case hal::FrameStatus::kDisconnected: ++disconnected; break;
    }
  }
  camera->stop();
  // Frames per second between the first and the last good frame.
  const double fps = ok > 1 && last_ok_ns > first_ok_ns
                         ? static_cast<double>(ok - 1) * 1e9 / static_cast<double>(last_ok_ns - first_ok_ns)
                         : 0.0;
  const hal::CameraCounters c = camera->counters();
  if (!json) {
    std::printf("%s: %s %dx%d %s\n", uri->c_str(), kind_name(info.kind), info.width, info.height,
                info.description.c_str());
    std::printf("%llu grabs: ok %llu, incomplete %llu, timeout %llu, disconnected %llu; %.1f fps; packets lost %llu, "
                "resent %llu; sequence gaps %llu\n",
                static_cast<unsigned long long>(frames), static_cast<unsigned long long>(ok),
                static_cast<unsigned long long>(incomplete), static_cast<unsigned long long>(timeout),
                static_cast<unsigned long long>(disconnected), fps, static_cast<unsigned long long>(c.packets_lost),
                static_cast<unsigned long long>(c.packets_resent), static_cast<unsigned long long>(c.sequence_gaps));
    return 0;
  }
  JsonWriter w;
  w.begin_object();
  w.value("frames_ok", ok);
  w.value("frames_incomplete", incomplete);
  w.value("frames_timeout", timeout);
  w.value("frames_disconnected", disconnected);
  w.value("fps", fps);
  // From the camera's start to the last good frame: a paced source (--fps) cannot deliver its k-th
  // frame sooner than (k - 1) periods after the start, however loaded the machine is.
  w.value("elapsed_s", ok > 0 ? static_cast<double>(last_ok_ns - started_ns) * 1e-9 : 0.0);
  w.value("disconnects", c.disconnects);
  w.value("reconnects", c.reconnects);
  w.value("sequence_gaps", c.sequence_gaps);
  w.value("packets_lost", c.packets_lost);
  w.value("packets_resent", c.packets_resent);
  w.value("width", static_cast<std::int64_t>(info.width));
  w.value("height", static_cast<std::int64_t>(info.height));
  w.value("kind", kind_name(info.kind));
  w.value("format", format_name(info.format));
  w.value("rectified", info.rectified);
  if (info.kind == hal::FrameKind::kDisparity) w.value("disparity_scale", info.disparity_scale);
  w.value("description", info.description);
  if (!info.wire_format.empty()) w.value("wire_format", info.wire_format);
  if (!info.calibration_file.empty()) w.value("calibration_file", info.calibration_file);
  w.value("grabs", frames);
  w.value("heap_allocations", allocations);
  w.end_object();
  std::printf("%s\n", w.str().c_str());
  return 0;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("grab", "open a camera by URI (replay:, gige:, uvc:), grab frames and count ok/incomplete/timeout",
                  stereonav::app::cmd_grab)
