// The uvc: StereoCamera over a UvcDevice: frames checked (format, size) on the device's thread and
// copied into a preallocated ring; grab() splits YUYV side by side into the caller's Mono8 views;
// a lost device is reported as kDisconnected and reconnected on later grabs (at most once per
// second on the injected clock).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/hal/camera.h"
#include "stereonav/hal/clock.h"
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
  std::size_t expected_bytes_ = 0;
  std::unique_ptr<FrameRing> ring_;
  bool opened_ = false;
  bool started_ = false;
  bool lost_ = false;
  std::int64_t next_reconnect_ns_ = 0;
  CameraCounters counters_;                            // grab()'s thread
  std::atomic<std::uint64_t> callback_incomplete_{0};  // the device's streaming thread
  std::atomic<std::uint64_t> pending_incomplete_{0};
  bool have_sequence_ = false;
  std::uint64_t last_sequence_ = 0;
};

}  // namespace stereonav::hal::uvc
