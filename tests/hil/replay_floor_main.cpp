// hil-replay-floor: writes a `replay:` recording for the hardware-composition HIL scenario: N
// disparity images (16-bit grey PNG, disparity_NNNNNN.png, raw value = disparity * scale) of an
// endless flat, empty floor as a camera at --height-m pitched down by --pitch-deg sees it, and the
// calibration.yaml of that camera (docs/calibration.md, form 1: K1 = K2, no distortion, R = I,
// T = (-baseline, 0, 0)), so the board's calibration and the images agree.
//   hil-replay-floor --out DIR [--frames 100] [--width 64] [--height 48] [--f-px 40] [--baseline-m 0.12]
//                    [--height-m 0.5] [--pitch-deg 15] [--scale 256]
// Floor row v (optical frame: y down, z forward; pitch turns z down): depth z = h / ((v - cy) / f
// cos(pitch) + sin(pitch)); disparity = f * B / z; rows at or above the horizon read 0 (no match).
// The PNG is written here (signature, IHDR, one IDAT, IEND; zlib for deflate and CRC) because
// app/io's encoder writes 8-bit samples only.
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "hil-replay-floor: %s\nusage: hil-replay-floor --out DIR [--frames 100] [--width 64] [--height 48] "
               "[--f-px 40] [--baseline-m 0.12] [--height-m 0.5] [--pitch-deg 15] [--scale 256]\n",
               why);
  return 2;
}

void put_be32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFF));
}

void chunk(std::string& png, const char* type, const std::string& data) {
  put_be32(png, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  png += body;
  put_be32(png, static_cast<std::uint32_t>(
                    crc32(0L, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()))));
}

// One 16-bit grey PNG of `px` (width * height samples, row 0 at the top); empty on a zlib failure.
std::string png16(int width, int height, const std::vector<std::uint16_t>& px) {
  std::string raw;
  for (int y = 0; y < height; ++y) {
    raw.push_back('\0');  // filter: none
    for (int x = 0; x < width; ++x) {
      const std::uint16_t v = px[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)];
      raw.push_back(static_cast<char>(v >> 8));
      raw.push_back(static_cast<char>(v & 0xFF));
    }
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<Bytef> packed(packed_size);
  if (compress2(packed.data(), &packed_size, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                Z_BEST_COMPRESSION) != Z_OK) {
    return "";
  }
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr, static_cast<std::uint32_t>(height));
  ihdr += std::string("\x10\x00\x00\x00\x00", 5);  // depth 16, grey, deflate, filter 0, no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", std::string(reinterpret_cast<const char*>(packed.data()), packed_size));
  chunk(png, "IEND", "");
  return png;
}

bool write_file(const std::string& path, const std::string& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  long frames = 100, width = 64, height = 48;
  double f = 40.0, baseline = 0.12, cam_h = 0.5, pitch_deg = 15.0, scale = 256.0;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) return usage("every option takes a value");
    const std::string o = argv[i];
    const char* v = argv[i + 1];
    if (o == "--out") {
      out = v;
    } else if (o == "--frames") {
      frames = std::atol(v);
    } else if (o == "--width") {
      width = std::atol(v);
    } else if (o == "--height") {
      height = std::atol(v);
    } else if (o == "--f-px") {
      f = std::atof(v);
    } else if (o == "--baseline-m") {
      baseline = std::atof(v);
    } else if (o == "--height-m") {
      cam_h = std::atof(v);
    } else if (o == "--pitch-deg") {
      pitch_deg = std::atof(v);
    } else if (o == "--scale") {
      scale = std::atof(v);
    } else {
      return usage(("unknown option " + o).c_str());
    }
  }
  if (out.empty()) return usage("--out DIR is required");
  if (frames < 1 || frames > 100000 || width < 8 || width > 4096 || height < 8 || height > 4096)
    return usage("--frames 1..100000, --width and --height 8..4096");
  if (!(f > 0 && baseline > 0 && cam_h > 0 && scale > 0 && std::fabs(pitch_deg) < 80))
    return usage("--f-px, --baseline-m, --height-m, --scale must be positive, |--pitch-deg| < 80");

  const double cx = (static_cast<double>(width) - 1.0) / 2.0, cy = (static_cast<double>(height) - 1.0) / 2.0;
  const double pitch = pitch_deg * 3.14159265358979323846 / 180.0;
  std::vector<std::uint16_t> px(static_cast<std::size_t>(width * height), 0);
  for (long y = 0; y < height; ++y) {
    const double down = (static_cast<double>(y) - cy) / f * std::cos(pitch) + std::sin(pitch);  // per unit depth
    const double d = down > 0 ? f * baseline * down / cam_h : 0.0;
    const double raw = std::round(d * scale);
    const std::uint16_t v = raw > 0 && raw < 65535 ? static_cast<std::uint16_t>(raw) : 0;
    for (long x = 0; x < width; ++x) px[static_cast<std::size_t>(y * width + x)] = v;
  }
  const std::string png = png16(static_cast<int>(width), static_cast<int>(height), px);
  if (png.empty()) return usage("zlib failed");
  for (long k = 0; k < frames; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "/disparity_%06ld.png", k);
    if (!write_file(out + name, png)) {
      std::fprintf(stderr, "hil-replay-floor: cannot write %s%s\n", out.c_str(), name);
      return 1;
    }
  }
  char cal[2048];
  std::snprintf(cal, sizeof cal,
                "%%YAML:1.0\n---\nimage_width: %ld\nimage_height: %ld\n"
                "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ %.6f, 0., %.6f, 0., %.6f, %.6f, 0., 0., 1. ]\n"
                "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
                "K2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ %.6f, 0., %.6f, 0., %.6f, %.6f, 0., 0., 1. ]\n"
                "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
                "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
                "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ %.6f, 0., 0. ]\n",
                width, height, f, cx, f, cy, f, cx, f, cy, -baseline);
  if (!write_file(out + "/calibration.yaml", cal)) {
    std::fprintf(stderr, "hil-replay-floor: cannot write %s/calibration.yaml\n", out.c_str());
    return 1;
  }
  std::printf("hil-replay-floor: %ld disparity images %ldx%ld (floor from row %.1f) and calibration.yaml in %s\n", frames,
              width, height, cy - f * std::tan(pitch), out.c_str());
  return 0;
}
