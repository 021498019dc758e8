// MJPEG frames -> 8-bit grey, for the uvc: backend: libjpeg-turbo's TurboJPEG API (Debian:
// libturbojpeg0-dev) decodes the luma only (TJPF_GRAY from a YCbCr JPEG skips the colour
// conversion), into the caller's buffer sized at open. Corrupt or truncated data (libjpeg's
// warnings included) and frames of another size are refused, never passed on.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stereonav::hal::uvc {

enum class MjpegResult : std::uint8_t {
  kOk,
  kCorrupt,    // not a JPEG, or damaged / truncated data (a libjpeg error or warning)
  kWrongSize,  // a valid JPEG of other dimensions than the stream's
};
const char* to_string(MjpegResult r);

class MjpegDecoder {
 public:
  // Frames of width x height; the decoder's handle is made here (init time).
  MjpegDecoder(int width, int height);
  ~MjpegDecoder();
  MjpegDecoder(const MjpegDecoder&) = delete;
  MjpegDecoder& operator=(const MjpegDecoder&) = delete;

  bool ok() const { return handle_ != nullptr; }
  // Decodes `bytes` of JPEG into `grey` (width * height bytes, row-major, no padding). libjpeg
  // allocates its per-image working memory on each call (docs/camera-uvc.md gives the count).
  MjpegResult decode(const std::uint8_t* jpeg, std::size_t bytes, std::uint8_t* grey);

 private:
  void* handle_ = nullptr;  // tjhandle
  int width_, height_;
};

}  // namespace stereonav::hal::uvc
