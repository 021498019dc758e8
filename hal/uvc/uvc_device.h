// The USB side of the uvc: backend behind an interface: libuvc on a real camera
// (uvc_camera.cpp), a scripted fake in the tests. UvcStereoCamera holds the grab / timeout /
// disconnect / reconnect logic over it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace stereonav::hal::uvc {

// A frame as the device layer assembled it (libuvc's uvc_frame_t, reduced to what we check).
struct RawFrame {
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;
  int width = 0;
  int height = 0;
  bool yuyv = false;
  bool mjpeg = false;
  std::uint64_t sequence = 0;
};
// Called on the device's streaming thread for each frame.
using RawFrameSink = void (*)(void* user, const RawFrame& frame);

enum class DeviceResult : std::uint8_t { kOk, kNoDevice, kError };

class UvcDevice {
 public:
  virtual ~UvcDevice() = default;
  // Finds, opens and negotiates the stream (init time: may allocate, may block).
  virtual DeviceResult connect(std::string* error) = 0;
  virtual DeviceResult start(RawFrameSink sink, void* user, std::string* error) = 0;
  // Stops streaming; the sink is not called after stop() returns.
  virtual void stop() = 0;
  // Closes the device (after stop()).
  virtual void disconnect() = 0;
  // The device was found unplugged: stop and let go of it, so that connect() can open it again.
  virtual void lost() {
    stop();
    disconnect();
  }
  // True when the device is known to be unplugged (asked after a timeout).
  virtual bool gone() const = 0;
  // Whether a reconnect may be tried after lost() (false with the reason: no more).
  virtual bool can_reconnect(std::string* /*error*/) const { return true; }
};

}  // namespace stereonav::hal::uvc
