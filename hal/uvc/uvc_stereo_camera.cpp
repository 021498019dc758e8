#include "uvc_stereo_camera.h"

#include <algorithm>

#include "uvc_payload_assembler.h"

namespace stereonav::hal::uvc {

UvcStereoCamera::UvcStereoCamera(const UvcSpec& spec, std::unique_ptr<UvcDevice> device, const Clock& clock)
    : spec_(spec), device_(std::move(device)), clock_(clock) {}

UvcStereoCamera::~UvcStereoCamera() {
  stop();
  if (device_) device_->disconnect();
}

bool UvcStereoCamera::open(std::string* error) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  const bool mjpeg = spec_.format == UvcFormat::kMjpeg;
  const std::size_t pixels = static_cast<std::size_t>(spec_.width) * static_cast<std::size_t>(spec_.height);
  if (mjpeg) {
#if defined(STEREONAV_HAVE_TURBOJPEG)
    if (!decoder_) decoder_ = std::make_unique<MjpegDecoder>(spec_.width, spec_.height);
    if (!decoder_->ok()) {
      *error = "uvc:" + spec_.id() + ": format=mjpeg: the JPEG decoder cannot be initialised";
      return false;
    }
    if (!grey_) grey_ = std::make_unique<std::uint8_t[]>(pixels);
#else
    *error = "uvc:" + spec_.id() +
             ": format=mjpeg is not supported: this build has no JPEG decoder (built without libturbojpeg: "
             "apt-get install libturbojpeg0-dev and rebuild); use format=yuyv";
    return false;
#endif
  }
  if (device_->connect(error) != DeviceResult::kOk) return false;
  info_.kind = FrameKind::kStereoPair;
  info_.width = spec_.width / 2;
  info_.height = spec_.height;
  info_.format = PixelFormat::kMono8;
  info_.rectified = false;
  info_.nominal_fps = spec_.fps;
  info_.description = "UVC " + spec_.id() + (mjpeg ? " MJPEG " : " YUYV ") + std::to_string(spec_.width) + "x" +
                      std::to_string(spec_.height) + " @ " + std::to_string(spec_.fps) + " fps, side by side";
  info_.wire_format = mjpeg ? "mjpeg" : "yuyv";
  expected_bytes_ = mjpeg ? pixels : pixels * 2;
  max_jpeg_bytes_ = pixels * 2;
  opened_ = true;
  return true;
}

bool UvcStereoCamera::start(std::string* error) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  if (!opened_) {
    *error = "uvc:" + spec_.id() + ": start() before a successful open()";
    return false;
  }
  if (!ring_) ring_ = std::make_unique<FrameRing>(kRingSlots, expected_bytes_);
  ring_->clear();
  return start_stream(error);
}

void UvcStereoCamera::stop() {
  if (started_ && device_) device_->stop();  // joins the streaming thread: no callback after this
  started_ = false;
}

bool UvcStereoCamera::start_stream(std::string* error) {
  const DeviceResult r = device_->start(&UvcStereoCamera::on_frame, this, error);
  if (r == DeviceResult::kNoDevice) on_lost();
  if (r != DeviceResult::kOk) return false;
  started_ = true;
  return true;
}

void UvcStereoCamera::on_frame(void* user, const RawFrame& f) { static_cast<UvcStereoCamera*>(user)->handle_frame(f); }

// The device's streaming thread. The device layer assembled `f`; check it like our assembler does.
void UvcStereoCamera::handle_frame(const RawFrame& f) {
  const bool mjpeg = spec_.format == UvcFormat::kMjpeg;
  DropReason why = DropReason::kNone;
  if (f.data == nullptr || (mjpeg ? !f.mjpeg : !f.yuyv) || f.width != spec_.width || f.height != spec_.height) {
    why = DropReason::kShort;
  } else if (mjpeg) {
    why = check_frame_size(f.bytes, 0, max_jpeg_bytes_, true);  // compressed: 1..capacity bytes
  } else {
    why = check_frame_size(f.bytes, expected_bytes_, expected_bytes_, true);
  }
  const std::uint8_t* data = f.data;
  std::size_t bytes = f.bytes;
#if defined(STEREONAV_HAVE_TURBOJPEG)
  if (why == DropReason::kNone && mjpeg) {
    if (decoder_->decode(f.data, f.bytes, grey_.get()) == MjpegResult::kOk) {
      data = grey_.get();
      bytes = expected_bytes_;
    } else {
      why = DropReason::kShort;  // corrupt, truncated or another size: never passed on
      mjpeg_rejected_.fetch_add(1);
    }
  }
#endif
  if (why == DropReason::kNone && ring_->push(data, bytes, clock_.now_ns(), f.sequence)) return;
  callback_incomplete_.fetch_add(1);
  pending_incomplete_.fetch_add(1);
}

void UvcStereoCamera::on_lost() {
  if (lost_) return;
  lost_ = true;
  ++counters_.disconnects;
  // Stops streaming and lets the device go (or keeps its dead handles, uvc_camera.cpp: a device
  // that is gone sends no frame either way).
  if (device_) device_->lost();
  started_ = false;
  if (ring_) ring_->clear();
  next_reconnect_ns_ = clock_.now_ns();
}

// Init-time work (the device layer may allocate), at most once per kReconnectPeriodNs.
bool UvcStereoCamera::try_reconnect() {
  const std::int64_t now = clock_.now_ns();
  if (now < next_reconnect_ns_) return false;
  next_reconnect_ns_ = now + kReconnectPeriodNs;
  std::string error;
  if (!device_->can_reconnect(&error) || device_->connect(&error) != DeviceResult::kOk) return false;
  if (device_->start(&UvcStereoCamera::on_frame, this, &error) != DeviceResult::kOk) {
    device_->disconnect();
    return false;
  }
  started_ = true;
  lost_ = false;
  have_sequence_ = false;
  ++counters_.reconnects;
  return true;
}

FrameStatus UvcStereoCamera::grab(StereoFrame& frame, std::int64_t timeout_ns) {
  const std::int64_t deadline = clock_.now_ns() + timeout_ns;
  if (lost_ && !try_reconnect()) {
    // Until the next reconnect attempt, within this grab's timeout: a grab of a camera that is gone
    // takes its time like one that waits for a frame, instead of returning at once.
    const std::int64_t until = std::min(deadline, next_reconnect_ns_);
    if (ring_ && until > clock_.now_ns()) {
      ring_->clear();  // nothing from before the loss counts
      (void)ring_->wait(clock_, until);
    }
    if (!try_reconnect()) return FrameStatus::kDisconnected;
  }
  if (!started_ || !ring_) return FrameStatus::kTimeout;
  // Damaged frames seen on the streaming thread are reported one per grab.
  std::uint64_t pending = pending_incomplete_.load();
  while (pending > 0) {
    if (pending_incomplete_.compare_exchange_weak(pending, pending - 1)) return FrameStatus::kIncomplete;
  }
  if (!ring_->wait(clock_, deadline)) {
    if (device_->gone()) {
      on_lost();
      return FrameStatus::kDisconnected;
    }
    ++counters_.frames_timeout;
    return FrameStatus::kTimeout;
  }
  bool split = false;
  std::uint64_t sequence = 0;
  std::int64_t stamp = 0;
  ring_->pop([&](const std::uint8_t* data, std::size_t bytes, std::int64_t ts, std::uint64_t seq) {
    split = spec_.format == UvcFormat::kMjpeg
                ? split_grey_side_by_side(data, bytes, spec_.width, spec_.height, frame.left, frame.right)
                : split_yuyv_side_by_side(data, bytes, spec_.width, spec_.height, frame.left, frame.right);
    sequence = seq;
    stamp = ts;
  });
  if (!split) {  // the caller's buffers do not match info(): nothing copied
    ++counters_.frames_incomplete;
    return FrameStatus::kIncomplete;
  }
  if (have_sequence_ && sequence > last_sequence_ + 1) counters_.sequence_gaps += sequence - last_sequence_ - 1;
  have_sequence_ = true;
  last_sequence_ = sequence;
  frame.timestamp_ns = stamp;
  frame.sequence = sequence;
  ++counters_.frames_ok;
  return FrameStatus::kOk;
}

CameraCounters UvcStereoCamera::counters() const {
  CameraCounters c = counters_;
  c.frames_incomplete += callback_incomplete_.load();
  return c;
}

}  // namespace stereonav::hal::uvc
