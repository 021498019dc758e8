// The uvc: URI (after the scheme) and the YUYV side-by-side split: the parts of the USB camera
// backend that need no device, kept apart so tests reach them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "stereonav/hal/camera.h"

namespace stereonav::hal::uvc {

enum class UvcFormat : std::uint8_t { kYuyv, kMjpeg };

struct UvcSpec {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  std::string serial;   // empty: the first device with vid:pid
  int width = 1280;     // of the whole side-by-side USB image (two 640x480 images by default)
  int height = 480;
  int fps = 30;
  UvcFormat format = UvcFormat::kYuyv;
  std::string id() const;  // "2b03:f582" or "2b03:f582:SERIAL", for messages
};

// `vid:pid[:serial][?width=..&height=..&fps=..&format=yuyv|mjpeg]`, vid and pid 1-4 hex digits.
// false with `error` naming the problem.
bool parse_uvc_spec(const std::string& spec, UvcSpec* out, std::string* error);

// Copies the luma (Y) of a packed YUYV image (Y0 U Y1 V per pixel pair) of `full_width` x
// `height` into `left` (columns [0, full_width/2)) and `right` (the other half) as Mono8. Both
// views must be (full_width/2) x height Mono8. Never allocates; false when sizes do not match.
bool split_yuyv_side_by_side(const std::uint8_t* yuyv, std::size_t bytes, int full_width, int height,
                             const ImageView& left, const ImageView& right);
// The same from an 8-bit grey side-by-side image (a decoded MJPEG frame's luma).
bool split_grey_side_by_side(const std::uint8_t* grey, std::size_t bytes, int full_width, int height,
                             const ImageView& left, const ImageView& right);

}  // namespace stereonav::hal::uvc
