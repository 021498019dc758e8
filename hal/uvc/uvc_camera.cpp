// The libuvc device under the uvc: camera: libuvc (on libusb) negotiates the stream and assembles
// frames from the USB payloads on its own thread; we get them through its frame callback and
// UvcStereoCamera checks them with the same size rule as our payload assembler.
#include <libusb.h>
#include <libuvc/libuvc.h>
#include <libuvc/libuvc_config.h>

#include <memory>
#include <string>
#include <vector>

#include "stereonav/hal/clock.h"
#include "stereonav/hal/uvc/uvc_camera.h"
#include "uvc_device.h"
#include "uvc_spec.h"
#include "uvc_stereo_camera.h"

namespace stereonav::hal::uvc {
namespace {

std::string uvc_message(uvc_error_t rc) { return std::string(uvc_strerror(rc)) + " (" + std::to_string(rc) + ")"; }

class LibuvcDevice final : public UvcDevice {
 public:
  explicit LibuvcDevice(const UvcSpec& spec) : spec_(spec) {}
  ~LibuvcDevice() override {
    stop();
    disconnect();
    // uvc_exit closes every handle still open, the abandoned ones too (see lost()): left to the
    // process's exit instead.
    if (ctx_ != nullptr && abandoned_.empty()) uvc_exit(ctx_);
  }

  DeviceResult connect(std::string* error) override {
    if (ctx_ == nullptr) {
      const uvc_error_t rc = uvc_init(&ctx_, nullptr);
      if (rc != UVC_SUCCESS) {
        ctx_ = nullptr;
        *error = "no UVC device " + spec_.id() + " found: libusb cannot be initialised: " + uvc_message(rc);
        return DeviceResult::kError;
      }
    }
    const uvc_error_t found =
        uvc_find_device(ctx_, &dev_, spec_.vid, spec_.pid, spec_.serial.empty() ? nullptr : spec_.serial.c_str());
    if (found != UVC_SUCCESS) {
      dev_ = nullptr;
      *error = "no UVC device " + spec_.id() + " found (libuvc: " + uvc_message(found) + ")";
      return DeviceResult::kNoDevice;
    }
    const uvc_error_t opened = uvc_open(dev_, &devh_);
    if (opened != UVC_SUCCESS) {
      devh_ = nullptr;
      disconnect();
      *error = "UVC device " + spec_.id() + " found but cannot be opened: " + uvc_message(opened) +
               (opened == UVC_ERROR_ACCESS ? "; give this user access to it (a udev rule, see docs/camera-uvc.md)" : "");
      return opened == UVC_ERROR_NO_DEVICE ? DeviceResult::kNoDevice : DeviceResult::kError;
    }
    const bool mjpeg = spec_.format == UvcFormat::kMjpeg;
    const uvc_error_t fmt = uvc_get_stream_ctrl_format_size(
        devh_, &ctrl_, mjpeg ? UVC_FRAME_FORMAT_MJPEG : UVC_FRAME_FORMAT_YUYV, spec_.width, spec_.height, spec_.fps);
    if (fmt != UVC_SUCCESS) {
      *error = "UVC device " + spec_.id() + " does not offer " + (mjpeg ? "MJPEG " : "YUYV ") +
               std::to_string(spec_.width) + "x" +
               std::to_string(spec_.height) + " at " + std::to_string(spec_.fps) +
               " fps (set width=, height=, fps= in the URI to one of its modes): " + uvc_message(fmt);
      disconnect();
      return fmt == UVC_ERROR_NO_DEVICE ? DeviceResult::kNoDevice : DeviceResult::kError;
    }
    return DeviceResult::kOk;
  }

  DeviceResult start(RawFrameSink sink, void* user, std::string* error) override {
    if (devh_ == nullptr) {
      *error = "UVC device " + spec_.id() + " is not open";
      return DeviceResult::kNoDevice;
    }
    sink_ = sink;
    user_ = user;
    uvc_error_t rc = uvc_stream_open_ctrl(devh_, &strmh_, &ctrl_);
    if (rc == UVC_SUCCESS) {
      rc = uvc_stream_start(strmh_, &LibuvcDevice::on_frame, this, 0);
      if (rc != UVC_SUCCESS) uvc_stream_close(strmh_);
    }
    if (rc != UVC_SUCCESS) {
      strmh_ = nullptr;
      *error = "UVC device " + spec_.id() + ": cannot start streaming: " + uvc_message(rc);
      return rc == UVC_ERROR_NO_DEVICE ? DeviceResult::kNoDevice : DeviceResult::kError;
    }
    return DeviceResult::kOk;
  }

  void stop() override {
    if (strmh_ != nullptr) uvc_stream_close(strmh_);  // stops streaming, joins libuvc's callback thread
    strmh_ = nullptr;
  }

  void disconnect() override {
    if (devh_ != nullptr) uvc_close(devh_);
    devh_ = nullptr;
    if (dev_ != nullptr) uvc_unref_device(dev_);
    dev_ = nullptr;
  }

  // An unplugged camera. Closing it cleanly needs libusb >= 1.0.27 and libuvc >= 0.0.7 (Debian 12
  // has 1.0.26 and 0.0.6, seen in the HIL VM's USB/IP camera, docs/hil.md): libusb 1.0.26 aborts
  // the process in libusb_close of a handle whose device is gone once
  // libusb_set_interface_alt_setting ran on it (it unlocks the handle's mutex without locking it,
  // libusb issue 1199; uvc_stream_close and uvc_close make that call), and libuvc 0.0.6's
  // uvc_stream_stop waits for ever for transfers whose resubmission failed at the unplug. Below
  // those versions the handles are left as they are, never stopped or closed (no transfer is alive
  // on a device that is gone, so nothing calls back). That keeps libuvc's stream buffers, at least two
  // frames (7.4 MB at 2560x720 YUYV) per unplug, hence at most kMaxAbandoned unplugs per process.
  void lost() override {
    if (!close_is_safe()) {
      if (devh_ != nullptr) abandoned_.push_back(Abandoned{dev_, devh_, strmh_});
      strmh_ = nullptr;
      devh_ = nullptr;
      dev_ = nullptr;
      return;
    }
    stop();
    disconnect();
  }
  bool can_reconnect(std::string* error) const override {
    if (abandoned_.size() < kMaxAbandoned) return true;
    *error = "UVC device " + spec_.id() + " was unplugged " + std::to_string(abandoned_.size()) +
             " times: this libusb (< 1.0.27) or libuvc (< 0.0.7) cannot close an unplugged device, so no more reconnects; "
             "restart the process";
    return false;
  }

  // libuvc's callback API does not report a lost device; libusb does when asked.
  bool gone() const override {
    if (devh_ == nullptr) return true;
    libusb_device_handle* usb = uvc_get_libusb_handle(devh_);
    int config = 0;
    return usb != nullptr && libusb_get_configuration(usb, &config) == LIBUSB_ERROR_NO_DEVICE;
  }

 private:
  static void on_frame(uvc_frame_t* f, void* user) {
    auto* self = static_cast<LibuvcDevice*>(user);
    RawFrame raw;
    if (f != nullptr) {
      raw.data = static_cast<const std::uint8_t*>(f->data);
      raw.bytes = f->data_bytes;
      raw.width = static_cast<int>(f->width);
      raw.height = static_cast<int>(f->height);
      raw.yuyv = f->frame_format == UVC_FRAME_FORMAT_YUYV;
      raw.mjpeg = f->frame_format == UVC_FRAME_FORMAT_MJPEG;
      raw.sequence = f->sequence;
    }
    self->sink_(self->user_, raw);
  }

  static constexpr std::size_t kMaxAbandoned = 8;
  static bool close_is_safe() {
    const libusb_version* v = libusb_get_version();
    const bool usb_ok = v->major > 1 || (v->major == 1 && (v->minor > 0 || v->micro >= 27));
    return usb_ok && LIBUVC_VERSION_GTE(0, 0, 7);
  }
  struct Abandoned {
    uvc_device_t* dev;
    uvc_device_handle_t* devh;
    uvc_stream_handle_t* strmh;
  };

  UvcSpec spec_;
  std::vector<Abandoned> abandoned_;
  uvc_context_t* ctx_ = nullptr;
  uvc_device_t* dev_ = nullptr;
  uvc_device_handle_t* devh_ = nullptr;
  uvc_stream_ctrl_t ctrl_{};
  uvc_stream_handle_t* strmh_ = nullptr;
  RawFrameSink sink_ = nullptr;
  void* user_ = nullptr;
};

}  // namespace

std::unique_ptr<StereoCamera> make_uvc_camera(const std::string& spec, const CameraOptions& options,
                                              std::string* error) {
  (void)options;  // nothing in CameraOptions applies to a live camera
  static const SteadyClock clock;  // stateless: shared by every uvc: camera
  UvcSpec parsed;
  if (!parse_uvc_spec(spec, &parsed, error)) return nullptr;
  return std::make_unique<UvcStereoCamera>(parsed, std::make_unique<LibuvcDevice>(parsed), clock);
}

}  // namespace stereonav::hal::uvc
