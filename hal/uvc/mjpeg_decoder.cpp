#include "mjpeg_decoder.h"

#include <turbojpeg.h>

namespace stereonav::hal::uvc {

const char* to_string(MjpegResult r) {
  switch (r) {
    case MjpegResult::kOk: return "ok";
    case MjpegResult::kCorrupt: return "corrupt";
    case MjpegResult::kWrongSize: return "wrong_size";
  }
  return "unknown";
}

MjpegDecoder::MjpegDecoder(int width, int height) : handle_(tjInitDecompress()), width_(width), height_(height) {}

MjpegDecoder::~MjpegDecoder() {
  if (handle_ != nullptr) tjDestroy(static_cast<tjhandle>(handle_));
}

MjpegResult MjpegDecoder::decode(const std::uint8_t* jpeg, std::size_t bytes, std::uint8_t* grey) {
  if (handle_ == nullptr || jpeg == nullptr || grey == nullptr || bytes == 0 || bytes > 0x7fffffffu) {
    return MjpegResult::kCorrupt;
  }
  tjhandle h = static_cast<tjhandle>(handle_);
  int w = 0, ht = 0, subsamp = 0, colorspace = 0;
  const unsigned long size = static_cast<unsigned long>(bytes);
  // (A header cut short may "succeed" with no size: that is corrupt too.)
  if (tjDecompressHeader3(h, jpeg, size, &w, &ht, &subsamp, &colorspace) != 0 || w <= 0 || ht <= 0) {
    return MjpegResult::kCorrupt;
  }
  if (w != width_ || ht != height_) return MjpegResult::kWrongSize;
  // STOPONWARNING: libjpeg only warns about truncated or corrupt entropy data and pads the rest of
  // the image with grey; such a frame is damaged, not a picture of the scene.
  if (tjDecompress2(h, jpeg, size, grey, width_, width_, height_, TJPF_GRAY, TJFLAG_STOPONWARNING) != 0) {
    return MjpegResult::kCorrupt;
  }
  return MjpegResult::kOk;
}

}  // namespace stereonav::hal::uvc
