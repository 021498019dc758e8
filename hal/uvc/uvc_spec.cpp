// uvc: URI parsing and the YUYV side-by-side split (no libuvc here).
#include "uvc_spec.h"

#include <cstdio>
#include <cstring>

#include "stereonav/hal/uri_query.h"

namespace stereonav::hal::uvc {
namespace {

bool parse_hex16(const std::string& s, std::uint16_t* out) {
  if (s.empty() || s.size() > 4) return false;
  unsigned v = 0;
  for (const char c : s) {
    v <<= 4;
    if (c >= '0' && c <= '9') v |= static_cast<unsigned>(c - '0');
    else if (c >= 'a' && c <= 'f') v |= static_cast<unsigned>(c - 'a' + 10);
    else if (c >= 'A' && c <= 'F') v |= static_cast<unsigned>(c - 'A' + 10);
    else return false;
  }
  *out = static_cast<std::uint16_t>(v);
  return true;
}

std::string hex4(std::uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", static_cast<unsigned>(v));
  return buf;
}

}  // namespace

std::string UvcSpec::id() const { return hex4(vid) + ":" + hex4(pid) + (serial.empty() ? "" : ":" + serial); }

bool parse_uvc_spec(const std::string& spec, UvcSpec* out, std::string* error) {
  std::string scratch;
  if (error == nullptr) error = &scratch;
  const std::string where = "uvc:" + spec + ": ";
  const UriQuery query = split_uri_query(spec);
  const std::string& device = query.target;
  UvcSpec s;
  const std::size_t c1 = device.find(':');
  if (c1 == std::string::npos) {
    *error = where + "expected <vid>:<pid>[:serial] in hex, e.g. uvc:2b03:f582";
    return false;
  }
  const std::size_t c2 = device.find(':', c1 + 1);
  if (!parse_hex16(device.substr(0, c1), &s.vid)) {
    *error = where + "vendor id '" + device.substr(0, c1) + "' is not 1-4 hex digits";
    return false;
  }
  const std::string pid = device.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1);
  if (!parse_hex16(pid, &s.pid)) {
    *error = where + "product id '" + pid + "' is not 1-4 hex digits";
    return false;
  }
  if (c2 != std::string::npos) {
    s.serial = device.substr(c2 + 1);
    if (s.serial.empty()) {
      *error = where + "empty serial number after '" + device.substr(0, c2 + 1) + "'";
      return false;
    }
  }
  for (const UriParam& p : query.params) {
    const std::string& key = p.key;
    const std::string& value = p.value;
    if (value.empty()) {
      *error = where + "parameter '" + p.item + "' needs a value (key=value)";
      return false;
    }
    bool ok = true;
    if (key == "width") ok = parse_uri_int(value, 2, 16384, &s.width) && s.width % 4 == 0;
    else if (key == "height") ok = parse_uri_int(value, 1, 16384, &s.height);
    else if (key == "fps") ok = parse_uri_int(value, 1, 1000, &s.fps);
    else if (key == "format") {
      if (value == "yuyv") s.format = UvcFormat::kYuyv;
      else if (value == "mjpeg") s.format = UvcFormat::kMjpeg;
      else ok = false;
    } else {
      *error = unknown_uri_parameter(where, key, "width, height, fps, format");
      return false;
    }
    if (!ok) {
      *error = where + "bad " + key + " '" + value + "' (" +
               (key == "width"    ? "a multiple of 4 in 4..16384: the whole side-by-side image"
                : key == "height" ? "1..16384"
                : key == "fps"    ? "1..1000"
                                  : "yuyv or mjpeg") +
               ")";
      return false;
    }
  }
  *out = s;
  return true;
}

namespace {

// Luma of a side-by-side image whose pixels are `step` bytes apart (YUYV 2, grey 1).
bool split_side_by_side(const std::uint8_t* src0, std::size_t bytes, int full_width, int height, std::size_t step,
                        const ImageView& left, const ImageView& right) {
  if (src0 == nullptr || full_width <= 0 || height <= 0 || full_width % 4 != 0) return false;
  const int half = full_width / 2;
  const std::size_t row_bytes = static_cast<std::size_t>(full_width) * step;
  if (bytes != row_bytes * static_cast<std::size_t>(height)) return false;
  for (const ImageView* v : {&left, &right}) {
    if (v->data == nullptr || v->width != half || v->height != height || v->format != PixelFormat::kMono8 ||
        v->stride < static_cast<std::size_t>(half)) {
      return false;
    }
  }
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = src0 + static_cast<std::size_t>(y) * row_bytes;
    std::uint8_t* l = left.data + static_cast<std::size_t>(y) * left.stride;
    std::uint8_t* r = right.data + static_cast<std::size_t>(y) * right.stride;
    for (int x = 0; x < half; ++x) l[x] = src[step * static_cast<std::size_t>(x)];
    src += static_cast<std::size_t>(half) * step;
    for (int x = 0; x < half; ++x) r[x] = src[step * static_cast<std::size_t>(x)];
  }
  return true;
}

}  // namespace

bool split_yuyv_side_by_side(const std::uint8_t* yuyv, std::size_t bytes, int full_width, int height,
                             const ImageView& left, const ImageView& right) {
  return split_side_by_side(yuyv, bytes, full_width, height, 2, left, right);
}

bool split_grey_side_by_side(const std::uint8_t* grey, std::size_t bytes, int full_width, int height,
                             const ImageView& left, const ImageView& right) {
  return split_side_by_side(grey, bytes, full_width, height, 1, left, right);
}

}  // namespace stereonav::hal::uvc
