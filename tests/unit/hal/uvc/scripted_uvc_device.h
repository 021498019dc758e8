// A UvcDevice for the uvc: camera's tests: connect/start results and unplugging scripted, frames fed
// by deliver() (standing in for the device's streaming thread).
#pragma once

#include <string>

#include "uvc_device.h"

namespace stereonav::hal::uvc {

// A device whose connect/start results and unplugging the test decides; frames are fed by calling
// deliver() (standing in for the streaming thread).
class ScriptedDevice final : public UvcDevice {
 public:
  DeviceResult connect(std::string* error) override {
    ++connects;
    if (connect_result != DeviceResult::kOk) *error = "scripted connect failure";
    return connect_result;
  }
  DeviceResult start(RawFrameSink s, void* u, std::string* error) override {
    ++starts;
    if (start_result != DeviceResult::kOk) {
      *error = "scripted start failure";
      return start_result;
    }
    sink = s;
    user = u;
    streaming = true;
    return DeviceResult::kOk;
  }
  void stop() override { streaming = false; }
  void disconnect() override { ++disconnects; }
  bool gone() const override { return unplugged; }
  void lost() override {
    ++losts;
    UvcDevice::lost();
  }
  bool can_reconnect(std::string* error) const override {
    if (!reconnect_allowed) *error = "scripted: no more reconnects";
    return reconnect_allowed;
  }

  void deliver(const RawFrame& f) const {
    if (streaming) sink(user, f);
  }

  DeviceResult connect_result = DeviceResult::kOk;
  DeviceResult start_result = DeviceResult::kOk;
  bool unplugged = false;
  bool reconnect_allowed = true;
  int losts = 0;
  bool streaming = false;
  int connects = 0;
  int starts = 0;
  int disconnects = 0;
  RawFrameSink sink = nullptr;
  void* user = nullptr;
};

}  // namespace stereonav::hal::uvc
