// The stereo camera interface: every camera backend (GigE/Aravis, USB/UVC, replay, the simulator)
// delivers frames through it, so the pipeline cannot tell which one is attached.
// Frames land in caller-owned buffers sized at init from CameraInfo; grab() never allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace stereonav::hal {

enum class PixelFormat : std::uint8_t {
  kMono8,        // 8-bit grey, one byte per pixel
  kBgr8,         // 8-bit colour, 3 bytes per pixel (B, G, R)
  kDisparity16,  // unsigned 16-bit disparity in 1/disparity_scale pixels; 0 = no match
};

// What a camera sends: a pair to match on the host, a disparity image matched on the camera, or
// one image (a mono camera accepted by `stereonav grab` as a diagnostic source only).
enum class FrameKind : std::uint8_t { kStereoPair, kDisparity, kMono };

enum class FrameStatus : std::uint8_t {
  kOk,            // a complete frame is in the caller's buffers
  kTimeout,       // nothing arrived within the timeout; the buffers are unchanged
  kIncomplete,    // a frame arrived damaged (lost packets, short payload): dropped, counted, not copied
  kDisconnected,  // the device is gone; the backend keeps trying to reconnect on later grabs
};

constexpr const char* to_string(FrameStatus s) {
  switch (s) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kTimeout: return "timeout";
    case FrameStatus::kIncomplete: return "incomplete";
    case FrameStatus::kDisconnected: return "disconnected";
  }
  return "unknown";
}

// A view of caller-owned pixels.
struct ImageView {
  std::uint8_t* data = nullptr;
  int width = 0;              // pixels
  int height = 0;             // pixels
  std::size_t stride = 0;     // bytes between row starts
  PixelFormat format = PixelFormat::kMono8;
};

// An image that owns its pixels: allocated once at init, reused for every frame.
class ImageBuffer {
 public:
  ImageBuffer() = default;
  ImageBuffer(int width, int height, PixelFormat format) { allocate(width, height, format); }
  void allocate(int width, int height, PixelFormat format);  // init-time only
  ImageView view() const { return view_; }
  bool empty() const { return view_.data == nullptr; }

 private:
  std::unique_ptr<std::uint8_t[]> pixels_;
  ImageView view_;
};

constexpr std::size_t bytes_per_pixel(PixelFormat f) {
  return f == PixelFormat::kBgr8 ? 3 : f == PixelFormat::kDisparity16 ? 2 : 1;
}

// What the camera will deliver, known after open(). Sizes the caller's buffers.
struct CameraInfo {
  FrameKind kind = FrameKind::kStereoPair;
  int width = 0;                      // pixels of ONE image (a side-by-side sensor is split)
  int height = 0;                     // pixels
  PixelFormat format = PixelFormat::kMono8;  // of left/right, or of the disparity image
  bool rectified = false;             // true when the camera rectifies on board
  double disparity_scale = 16.0;      // kDisparity16 only: raw value per pixel of disparity
  double nominal_fps = 0.0;           // 0 when the camera does not say
  std::string description;            // model / serial / address, for logs
  std::string wire_format;            // what the camera sends on the wire where it differs from
                                      // `format` (uvc: "yuyv" or "mjpeg"), else empty
  std::string calibration_file;       // a calibration file shipped with the source (replay), else empty
};

// One frame in caller-owned buffers. For kStereoPair, `left` and `right` are filled; for
// kDisparity, `disparity` (and `left` when the camera also sends the rectified left image);
// for kMono, `left`.
struct StereoFrame {
  ImageView left;
  ImageView right;
  ImageView disparity;
  std::int64_t timestamp_ns = 0;  // capture time on the host's monotonic clock (Clock::now_ns)
  std::uint64_t sequence = 0;     // the camera's frame counter; gaps mean frames lost upstream
};

// Frame accounting: every frame a backend saw is in exactly one of ok / incomplete / timeout.
struct CameraCounters {
  std::uint64_t frames_ok = 0;
  std::uint64_t frames_incomplete = 0;  // damaged frames dropped (missing packets, short payloads)
  std::uint64_t frames_timeout = 0;     // grabs that timed out
  std::uint64_t disconnects = 0;        // times the device was lost
  std::uint64_t reconnects = 0;         // times it came back
  std::uint64_t sequence_gaps = 0;      // frames missing between consecutive sequence numbers
  std::uint64_t packets_lost = 0;       // transport packets reported lost (GigE), when known
  std::uint64_t packets_resent = 0;     // transport packets recovered by resend (GigE), when known
};

class StereoCamera {
 public:
  virtual ~StereoCamera() = default;
  // Connects and negotiates the format; fills info(). Init time: may allocate, may block.
  // Returns false with a message naming the problem.
  virtual bool open(std::string* error) = 0;
  virtual const CameraInfo& info() const = 0;
  // Starts/stops streaming. start() preallocates every stream buffer.
  virtual bool start(std::string* error) = 0;
  virtual void stop() = 0;
  // Waits up to `timeout_ns` for the next complete frame and copies it into `frame`'s buffers
  // (which must match info()). Never allocates; never returns a damaged frame as kOk.
  virtual FrameStatus grab(StereoFrame& frame, std::int64_t timeout_ns) = 0;
  virtual CameraCounters counters() const = 0;
};

// Options that are not part of the URI.
struct CameraOptions {
  double replay_fps = 0.0;  // replay: 0 = as fast as possible
  bool replay_loop = false; // replay: start over at the end instead of reporting timeouts
};

// Opens a camera by URI: `gige:<name-or-address>[?...]`, `uvc:<vid:pid[:serial]>[?...]`,
// `replay:<dir>`. nullptr with `error` set for an unknown scheme or a malformed URI (the camera
// is not opened yet: call open()). See docs/cameras.md for each scheme's parameters.
std::unique_ptr<StereoCamera> make_camera(const std::string& uri, const CameraOptions& options,
                                          std::string* error);

}  // namespace stereonav::hal
