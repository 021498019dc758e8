// The uvc: StereoCamera over a UvcDevice: frames checked (format, size) on the device's thread,
// MJPEG decoded there too (never on the grab()/control thread), and copied into a preallocated
// ring; grab() splits the luma side by side into the caller's Mono8 views;
// a lost device is reported as kDisconnected and reconnected on later grabs (at most once per
// second on the injected clock).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/hal/camera.h"
#include "stereonav/hal/clock.h"
#include "mjpeg_decoder.h"
#include "uvc_device.h"
#include "uvc_frame_ring.h"
#include "uvc_spec.h"

namespace stereonav::hal::uvc {

class UvcStereoCamera final : public StereoCamera {
 public:
  static constexpr std::size_t kRingSlots = 4;
  static constexpr std::int64_t kReconnectPeriodNs = 1'000'000'000;

  // `clock` must outlive the camera.
  UvcStereoCamera(const UvcSpec& spec, std::unique_ptr<UvcDevice> device, const Clock& clock);
  ~UvcStereoCamera() override;

  bool open(std::string* error) override;
  const CameraInfo& info() const override { return info_; }
  bool start(std::string* error) override;
  void stop() override;
  FrameStatus grab(StereoFrame& frame, std::int64_t timeout_ns) override;
  CameraCounters counters() const override;
  // MJPEG frames the decoder refused (corrupt, truncated, another size): counted as incomplete too.
  std::uint64_t mjpeg_rejected() const { return mjpeg_rejected_.load(); }

 private:
  static void on_frame(void* user, const RawFrame& f);
  void handle_frame(const RawFrame& f);
  bool start_stream(std::string* error);
  void on_lost();
  bool try_reconnect();

  UvcSpec spec_;
  std::unique_ptr<UvcDevice> device_;
  const Clock& clock_;
  CameraInfo info_;
  std::size_t expected_bytes_ = 0;  // of a ring slot: the YUYV frame, or the decoded grey one
  std::size_t max_jpeg_bytes_ = 0;  // MJPEG: a frame larger than raw YUYV is not a JPEG of it
  std::unique_ptr<MjpegDecoder> decoder_;  // MJPEG only; used on the device's streaming thread
  std::unique_ptr<std::uint8_t[]> grey_;   // its output, before the ring copy
  std::unique_ptr<FrameRing> ring_;
  bool opened_ = false;
  bool started_ = false;
  bool lost_ = false;
  std::int64_t next_reconnect_ns_ = 0;
  CameraCounters counters_;                            // grab()'s thread
  std::atomic<std::uint64_t> callback_incomplete_{0};  // the device's streaming thread
  std::atomic<std::uint64_t> pending_incomplete_{0};
  std::atomic<std::uint64_t> mjpeg_rejected_{0};  // of those: JPEGs the decoder refused
  bool have_sequence_ = false;
  std::uint64_t last_sequence_ = 0;
};

}  // namespace stereonav::hal::uvc
