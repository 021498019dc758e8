// A UVC stereo camera for the HIL VM, in user space: a USB/IP server (the protocol of the kernel's
// Documentation/usb/usbip_protocol.rst) that vhci-hcd imports over loopback (`usbip attach -r
// 127.0.0.1 -b 1-1`). It answers the control transfers (descriptors, configuration, UVC 1.0
// probe/commit) and fills the bulk streaming endpoint's URBs with UVC payloads of side-by-side YUYV
// frames whose luma is a known pattern, so libusb and libuvc in the VM talk to a real USB device.
// (No virtual UDC of Debian's kernel carries isochronous data, docs/hil.md.)
//
//   stereonav-uvc-usbip [--port P] [--width W --height H] [--fps F] [--format yuyv|mjpeg]
//                       [--unplug-after N --unplug-ms M]
//       serves until killed; mjpeg: each frame a 4:2:2 JPEG (quality 95) of the same luma;
//       --unplug-after: drops the connection (an unplug) after N frames, once, and accepts the
//       re-attach M ms later.
//   stereonav-uvc-usbip --check DIR --width W --height H [--tolerance T]
//       checks every DIR/left_*.png / right_*.png (grab --save) against the pattern (exactly, or
//       99 % of the pixels within T levels: JPEG rings at the pattern's wraps); prints
//       "PASS uvc-pattern N pairs" or FAIL lines.
//
// Frame k's luma at column x, row y of the whole side-by-side image: (x + 2 y + 3 k) mod 256.
#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "stereonav/io/png.h"

#if defined(STEREONAV_HIL_MJPEG)
#include <turbojpeg.h>
#endif

namespace {

constexpr std::uint16_t kVid = 0x1d6b, kPid = 0x0104;
constexpr std::uint32_t kMaxPayload = 16384;  // dwMaxPayloadTransferSize: one bulk URB, one payload
constexpr std::uint8_t kStreamEp = 0x81;

struct Options {
  int port = 3240, width = 320, height = 120, fps = 10, tolerance = 0;
  bool mjpeg = false;
  long unplug_after = -1, unplug_ms = 1500;
};

std::uint8_t luma(int x, int y, std::uint32_t k) { return static_cast<std::uint8_t>(x + 2 * y + 3 * static_cast<int>(k)); }

// ---- byte helpers (USB descriptors little-endian, USB/IP big-endian) ----
void le16(std::vector<std::uint8_t>& b, unsigned v) { b.push_back(v & 0xff); b.push_back((v >> 8) & 0xff); }
void le32(std::vector<std::uint8_t>& b, std::uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back((v >> (8 * i)) & 0xff); }
void be16(std::vector<std::uint8_t>& b, unsigned v) { b.push_back((v >> 8) & 0xff); b.push_back(v & 0xff); }
void be32(std::vector<std::uint8_t>& b, std::uint32_t v) { for (int i = 3; i >= 0; --i) b.push_back((v >> (8 * i)) & 0xff); }
std::uint32_t get_be32(const std::uint8_t* p) { return (std::uint32_t{p[0]} << 24) | (p[1] << 16) | (p[2] << 8) | p[3]; }

std::vector<std::uint8_t> device_descriptor() {
  std::vector<std::uint8_t> d = {18, 1};
  le16(d, 0x0200);
  d.insert(d.end(), {0xef, 0x02, 0x01, 64});  // IAD class triple, ep0 64 bytes
  le16(d, kVid);
  le16(d, kPid);
  le16(d, 0x0100);
  d.insert(d.end(), {1, 2, 3, 1});
  return d;
}

// Configuration: IAD, VideoControl (header, camera input terminal, streaming output terminal),
// VideoStreaming alt 0 with a bulk IN endpoint (input header, one uncompressed YUY2 format, one frame).
std::vector<std::uint8_t> config_descriptor(const Options& o) {
  const std::uint32_t frame_bytes = static_cast<std::uint32_t>(o.width * o.height * 2);
  const std::uint32_t interval = 10000000u / static_cast<std::uint32_t>(o.fps);  // 100 ns units
  std::vector<std::uint8_t> vc;  // class-specific VC: header + IT + OT
  std::vector<std::uint8_t> it = {18, 0x24, 0x02, 1};
  le16(it, 0x0201);  // ITT_CAMERA
  it.insert(it.end(), {0, 0});
  le16(it, 0); le16(it, 0); le16(it, 0);  // focal lengths
  it.insert(it.end(), {3, 0, 0, 0});      // bControlSize 3, no controls
  std::vector<std::uint8_t> ot = {9, 0x24, 0x03, 2};
  le16(ot, 0x0101);  // TT_STREAMING
  ot.insert(ot.end(), {0, 1, 0});
  std::vector<std::uint8_t> hdr = {13, 0x24, 0x01};
  le16(hdr, 0x0100);  // UVC 1.0: 26-byte probe/commit
  le16(hdr, static_cast<unsigned>(13 + it.size() + ot.size()));
  le32(hdr, 48000000);
  hdr.insert(hdr.end(), {1, 1});  // one streaming interface: 1
  vc = hdr;
  vc.insert(vc.end(), it.begin(), it.end());
  vc.insert(vc.end(), ot.begin(), ot.end());

  std::vector<std::uint8_t> fmt;
  if (o.mjpeg) {
    fmt = {11, 0x24, 0x06, 1, 1, 0, 1, 0, 0, 0, 0};  // VS_FORMAT_MJPEG, index 1, 1 frame
  } else {
    fmt = {27, 0x24, 0x04, 1, 1};  // VS_FORMAT_UNCOMPRESSED, index 1, 1 frame
    const std::uint8_t yuy2[16] = {'Y', 'U', 'Y', '2', 0x00, 0x00, 0x10, 0x00, 0x80, 0x00, 0x00, 0xaa, 0x00, 0x38, 0x9b, 0x71};
    fmt.insert(fmt.end(), yuy2, yuy2 + 16);
    fmt.insert(fmt.end(), {16, 1, 0, 0, 0, 0});
  }
  // VS_FRAME_UNCOMPRESSED / VS_FRAME_MJPEG, index 1
  std::vector<std::uint8_t> frm = {30, 0x24, static_cast<std::uint8_t>(o.mjpeg ? 0x07 : 0x05), 1, 0};
  le16(frm, static_cast<unsigned>(o.width));
  le16(frm, static_cast<unsigned>(o.height));
  le32(frm, frame_bytes * 8 * static_cast<std::uint32_t>(o.fps));
  le32(frm, frame_bytes * 8 * static_cast<std::uint32_t>(o.fps));
  le32(frm, frame_bytes);
  le32(frm, interval);
  frm.push_back(1);  // one discrete interval
  le32(frm, interval);
  std::vector<std::uint8_t> vs = {14, 0x24, 0x01, 1};  // VS_INPUT_HEADER, 1 format
  le16(vs, static_cast<unsigned>(14 + fmt.size() + frm.size()));
  vs.insert(vs.end(), {kStreamEp, 0, 2, 0, 0, 0, 1, 0});  // ep, bmInfo, terminal link 2, no still/trigger, 1 control byte

  std::vector<std::uint8_t> body;
  body.insert(body.end(), {8, 0x0b, 0, 2, 0x0e, 0x03, 0, 2});  // IAD: interfaces 0-1, video, string 2
  body.insert(body.end(), {9, 0x04, 0, 0, 0, 0x0e, 0x01, 0, 2});  // VC interface, no endpoint
  body.insert(body.end(), vc.begin(), vc.end());
  body.insert(body.end(), {9, 0x04, 1, 0, 1, 0x0e, 0x02, 0, 0});  // VS interface, one endpoint
  body.insert(body.end(), vs.begin(), vs.end());
  body.insert(body.end(), fmt.begin(), fmt.end());
  body.insert(body.end(), frm.begin(), frm.end());
  body.insert(body.end(), {7, 0x05, kStreamEp, 0x02});  // bulk IN
  le16(body, 512);
  body.push_back(0);
  std::vector<std::uint8_t> c = {9, 2};
  le16(c, static_cast<unsigned>(9 + body.size()));
  c.insert(c.end(), {2, 1, 0, 0x80, 250});
  c.insert(c.end(), body.begin(), body.end());
  return c;
}

std::vector<std::uint8_t> string_descriptor(int index) {
  if (index == 0) return {4, 3, 0x09, 0x04};
  const char* s = index == 1 ? "stereonav" : index == 2 ? "HIL stereo camera" : "HIL0001";
  std::vector<std::uint8_t> d = {static_cast<std::uint8_t>(2 + 2 * std::strlen(s)), 3};
  for (const char* p = s; *p; ++p) le16(d, static_cast<unsigned char>(*p));
  return d;
}

// UVC 1.0 probe/commit (26 bytes): format 1, frame 1, our interval, frame and payload sizes.
std::vector<std::uint8_t> streaming_control(const Options& o) {
  std::vector<std::uint8_t> c;
  le16(c, 1);
  c.insert(c.end(), {1, 1});
  le32(c, 10000000u / static_cast<std::uint32_t>(o.fps));
  for (int i = 0; i < 5; ++i) le16(c, 0);
  le32(c, static_cast<std::uint32_t>(o.width * o.height * 2));
  le32(c, kMaxPayload);
  return c;
}

bool read_all(int fd, void* buf, std::size_t n) {
  auto* p = static_cast<std::uint8_t*>(buf);
  while (n > 0) {
    const ssize_t r = read(fd, p, n);
    if (r <= 0) return false;
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}
bool write_all(int fd, const std::vector<std::uint8_t>& b) {
  std::size_t off = 0;
  while (off < b.size()) {
    const ssize_t w = write(fd, b.data() + off, b.size() - off);
    if (w <= 0) return false;
    off += static_cast<std::size_t>(w);
  }
  return true;
}

// struct usbip_usb_device (busid 1-1) for OP_REP_DEVLIST / OP_REP_IMPORT.
void usb_device(std::vector<std::uint8_t>& b) {
  char path[256] = {0}, busid[32] = {0};
  std::snprintf(path, sizeof path, "/sys/devices/platform/stereonav-uvc/usb1/1-1");
  std::snprintf(busid, sizeof busid, "1-1");
  b.insert(b.end(), path, path + 256);
  b.insert(b.end(), busid, busid + 32);
  be32(b, 1);  // busnum
  be32(b, 2);  // devnum
  be32(b, 3);  // USB_SPEED_HIGH
  be16(b, kVid);
  be16(b, kPid);
  be16(b, 0x0100);
  b.insert(b.end(), {0xef, 0x02, 0x01, 1, 1, 2});  // class, subclass, protocol, config value, configs, interfaces
}

class Camera {
 public:
  explicit Camera(const Options& o)
      : o_(o), device_(device_descriptor()), config_(config_descriptor(o)), probe_(streaming_control(o)),
        frame_(static_cast<std::size_t>(o.width * o.height * 2)) {}

  // Serves one imported connection until it closes (or the unplug is due). True: unplugged by us.
  bool serve(int fd) {
    for (;;) {
      std::uint8_t h[48];
      if (!read_all(fd, h, sizeof h)) return false;
      const std::uint32_t cmd = get_be32(h), seq = get_be32(h + 4), dir = get_be32(h + 12), ep = get_be32(h + 16);
      if (cmd == 2) {  // CMD_UNLINK: every URB is answered as it arrives, so it already completed
        std::vector<std::uint8_t> r;
        be32(r, 4); be32(r, seq); be32(r, 0); be32(r, 0); be32(r, 0);
        be32(r, 0);
        r.resize(48, 0);
        if (!write_all(fd, r)) return false;
        continue;
      }
      if (cmd != 1) {
        std::printf("uvc-usbip: unknown command %u\n", cmd);
        return false;
      }
      const std::int32_t length = static_cast<std::int32_t>(get_be32(h + 24));
      const std::uint8_t* setup = h + 40;
      std::vector<std::uint8_t> out_data;
      if (dir == 0 && length > 0) {
        out_data.resize(static_cast<std::size_t>(length));
        if (!read_all(fd, out_data.data(), out_data.size())) return false;
      }
      std::vector<std::uint8_t> data;
      std::int32_t status = 0;
      if (ep == 0) {
        status = control(setup, out_data, &data);
      } else if (ep == (kStreamEp & 0x0f) && dir == 1) {
        if (unplug_due()) return true;
        payload(static_cast<std::size_t>(length), &data);
      } else {
        status = -32;  // EPIPE: stall
      }
      if (dir == 1 && data.size() > static_cast<std::size_t>(length)) data.resize(static_cast<std::size_t>(length));
      std::vector<std::uint8_t> r;
      be32(r, 3); be32(r, seq); be32(r, 0); be32(r, 0); be32(r, 0);
      be32(r, static_cast<std::uint32_t>(status));
      be32(r, static_cast<std::uint32_t>(dir == 1 ? data.size() : out_data.size()));
      be32(r, 0); be32(r, 0); be32(r, 0);
      r.resize(48, 0);
      if (dir == 1) r.insert(r.end(), data.begin(), data.end());
      if (!write_all(fd, r)) return false;
    }
  }
  std::uint32_t frames() const { return frames_sent_; }

 private:
  bool unplug_due() {
    if (o_.unplug_after < 0 || unplugged_ || offset_ != 0 || frames_sent_ < static_cast<std::uint32_t>(o_.unplug_after)) {
      return false;
    }
    unplugged_ = true;
    return true;
  }

  std::int32_t control(const std::uint8_t* s, const std::vector<std::uint8_t>& out, std::vector<std::uint8_t>* in) {
    const std::uint8_t type = s[0], req = s[1];
    const unsigned value = s[2] | (s[3] << 8), index = s[4] | (s[5] << 8);
    if (type == 0x80 && req == 6) {  // GET_DESCRIPTOR
      const unsigned kind = value >> 8;
      if (kind == 1) *in = device_;
      else if (kind == 2) *in = config_;
      else if (kind == 3 && (value & 0xff) <= 3) *in = string_descriptor(static_cast<int>(value & 0xff));
      else return -32;
      return 0;
    }
    if (type == 0x80 && req == 0) { *in = {0, 0}; return 0; }                       // GET_STATUS
    if (type == 0x80 && req == 8) { *in = {1}; return 0; }                          // GET_CONFIGURATION
    if ((type == 0x00 && req == 9) || (type == 0x01 && req == 11) || (type == 0x02 && req == 1)) {
      if (type == 0x01 && req == 11) offset_ = 0;  // SET_INTERFACE: the stream restarts at a frame
      return 0;                                     // SET_CONFIGURATION, SET_INTERFACE, CLEAR_FEATURE
    }
    const unsigned selector = value >> 8;
    if ((index & 0xff) == 1 && (selector == 1 || selector == 2)) {  // VS probe / commit
      if (type == 0x21 && req == 0x01) {  // SET_CUR: we offer one mode, whatever was asked
        if (selector == 2) {
          offset_ = 0;
          std::printf("uvc-usbip: commit (%zu bytes)\n", out.size());
        }
        return 0;
      }
      if (type == 0xa1 && (req == 0x81 || req == 0x82 || req == 0x83 || req == 0x87)) { *in = probe_; return 0; }
      if (type == 0xa1 && req == 0x84) { *in = std::vector<std::uint8_t>(probe_.size(), 0); return 0; }
      if (type == 0xa1 && req == 0x85) { *in = {static_cast<std::uint8_t>(probe_.size()), 0}; return 0; }
      if (type == 0xa1 && req == 0x86) { *in = {3}; return 0; }
    }
    std::printf("uvc-usbip: stall type %02x req %02x value %04x index %04x\n", type, req, value, index);
    return -32;
  }

  // The next payload: a 2-byte header (FID toggling per frame, EOF on a frame's last) and data.
  void payload(std::size_t room, std::vector<std::uint8_t>* out) {
    if (room < 3) return;  // no room for a header and data
    if (offset_ == 0) {
      // A new frame: at its time (the camera's rate), then rendered.
      const auto now = std::chrono::steady_clock::now();
      if (now < next_) std::this_thread::sleep_for(next_ - now);
      next_ = std::max(next_, now) + std::chrono::microseconds(1000000 / o_.fps);
      render();
    }
    const std::size_t data = std::min(room - 2, frame_.size() - offset_);
    const bool eof = offset_ + data == frame_.size();
    out->push_back(2);
    out->push_back(static_cast<std::uint8_t>(0x80 | (fid_ ? 1 : 0) | (eof ? 2 : 0)));
    out->insert(out->end(), frame_.begin() + static_cast<std::ptrdiff_t>(offset_),
                frame_.begin() + static_cast<std::ptrdiff_t>(offset_ + data));
    offset_ += data;
    if (eof) {
      offset_ = 0;
      fid_ = !fid_;
      ++frame_index_;
      ++frames_sent_;
    }
  }

  // Frame frame_index_ into frame_: YUYV, or a JPEG of the same luma (frame_ then holds its bytes).
  void render() {
    if (!o_.mjpeg) {
      frame_.resize(static_cast<std::size_t>(o_.width * o_.height * 2));
      for (int y = 0; y < o_.height; ++y) {
        for (int x = 0; x < o_.width; ++x) {
          std::uint8_t* p = &frame_[(static_cast<std::size_t>(y) * o_.width + x) * 2];
          p[0] = luma(x, y, frame_index_);
          p[1] = 128;
        }
      }
      return;
    }
#if defined(STEREONAV_HIL_MJPEG)
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(o_.width * o_.height * 3));
    for (int y = 0; y < o_.height; ++y) {
      for (int x = 0; x < o_.width; ++x) {
        std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * o_.width + x) * 3];
        p[0] = p[1] = p[2] = luma(x, y, frame_index_);  // grey: Y is the value itself
      }
    }
    tjhandle h = tjInitCompress();
    unsigned char* jpeg = nullptr;
    unsigned long size = 0;
    if (tjCompress2(h, rgb.data(), o_.width, 0, o_.height, TJPF_RGB, &jpeg, &size, TJSAMP_422, 95, 0) == 0) {
      frame_.assign(jpeg, jpeg + size);
    }
    tjFree(jpeg);
    tjDestroy(h);
#endif
  }

  Options o_;
  std::vector<std::uint8_t> device_, config_, probe_, frame_;
  std::size_t offset_ = 0;
  bool fid_ = false, unplugged_ = false;
  std::uint32_t frame_index_ = 0, frames_sent_ = 0;
  std::chrono::steady_clock::time_point next_{};
};

int serve(const Options& o) {
  const int ls = socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  setsockopt(ls, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(o.port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (bind(ls, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(ls, 4) != 0) {
    std::perror("uvc-usbip: listen");
    return 1;
  }
  std::printf("uvc-usbip: listening on 127.0.0.1:%d, %dx%d %s at %d fps\n", o.port, o.width, o.height,
              o.mjpeg ? "MJPEG" : "YUYV", o.fps);
  std::fflush(stdout);
  Camera cam(o);
  for (;;) {
    const int fd = accept(ls, nullptr, nullptr);
    if (fd < 0) continue;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    std::uint8_t op[8];
    if (!read_all(fd, op, sizeof op)) { close(fd); continue; }
    const unsigned code = (op[2] << 8) | op[3];
    std::vector<std::uint8_t> r;
    be16(r, 0x0111);
    if (code == 0x8005) {  // OP_REQ_DEVLIST: one device, its two interfaces
      be16(r, 0x0005); be32(r, 0); be32(r, 1);
      usb_device(r);
      r.insert(r.end(), {0x0e, 0x01, 0x00, 0});
      r.insert(r.end(), {0x0e, 0x02, 0x00, 0});
      write_all(fd, r);
      close(fd);
      continue;
    }
    if (code != 0x8003) { close(fd); continue; }
    char busid[32];
    if (!read_all(fd, busid, sizeof busid)) { close(fd); continue; }
    be16(r, 0x0003); be32(r, 0);
    usb_device(r);
    if (!write_all(fd, r)) { close(fd); continue; }
    std::printf("uvc-usbip: imported (%.31s)\n", busid);
    std::fflush(stdout);
    const bool unplugged = cam.serve(fd);
    close(fd);
    std::printf("uvc-usbip: %s after %u frames\n", unplugged ? "unplugged" : "connection closed", cam.frames());
    std::fflush(stdout);
    if (unplugged) std::this_thread::sleep_for(std::chrono::milliseconds(o.unplug_ms));
  }
}

// Every saved pair must be one frame of the pattern (some k, the same in both eyes).
int check(const std::string& dir, const Options& o) {
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) { std::printf("FAIL uvc-pattern: no directory %s\n", dir.c_str()); return 1; }
  std::vector<std::string> lefts;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.rfind("left_", 0) == 0) lefts.push_back(n);
  }
  closedir(d);
  int bad = 0;
  const int half = o.width / 2;
  for (const std::string& l : lefts) {
    const std::string r = "right_" + l.substr(5);
    try {
      const stereonav::io::GrayImage16 li = stereonav::io::read_png_gray16(dir + "/" + l);
      const stereonav::io::GrayImage16 ri = stereonav::io::read_png_gray16(dir + "/" + r);
      if (li.width != half || li.height != o.height || ri.width != half || ri.height != o.height) {
        std::printf("FAIL uvc-pattern: %s is %dx%d\n", l.c_str(), li.width, li.height);
        ++bad;
        continue;
      }
      // 3k mod 256 at (0, 0); with a tolerance, the value that fits the first row best.
      std::uint32_t k3 = li.pixels[0];
      if (o.tolerance > 0) {
        long best = -1;
        for (std::uint32_t c = 0; c < 256; ++c) {
          long fit = 0;
          for (int x = 0; x < half; ++x) fit += std::abs(li.pixels[static_cast<std::size_t>(x)] - static_cast<int>(static_cast<std::uint8_t>(x + static_cast<int>(c)))) <= o.tolerance;
          if (fit > best) { best = fit; k3 = c; }
        }
      }
      int wrong = 0;
      for (int y = 0; y < o.height; ++y) {
        for (int x = 0; x < half; ++x) {
          const int want_l = static_cast<std::uint8_t>(x + 2 * y + static_cast<int>(k3));
          const int want_r = static_cast<std::uint8_t>(x + half + 2 * y + static_cast<int>(k3));
          wrong += std::abs(li.pixels[static_cast<std::size_t>(y * half + x)] - want_l) > o.tolerance;
          wrong += std::abs(ri.pixels[static_cast<std::size_t>(y * half + x)] - want_r) > o.tolerance;
        }
      }
      const int pixels = 2 * half * o.height;
      if (o.tolerance == 0 ? wrong != 0 : wrong > pixels / 100) {
        std::printf("FAIL uvc-pattern: %s: %d of %d pixels off the pattern (tolerance %d)\n", l.c_str(), wrong,
                    pixels, o.tolerance);
        ++bad;
      }
    } catch (const std::exception& e) {
      std::printf("FAIL uvc-pattern: %s\n", e.what());
      ++bad;
    }
  }
  if (lefts.empty()) { std::printf("FAIL uvc-pattern: no frames in %s\n", dir.c_str()); return 1; }
  if (bad == 0) std::printf("PASS uvc-pattern %zu pairs\n", lefts.size());
  return bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string check_dir;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--port") o.port = std::atoi(v);
    else if (k == "--width") o.width = std::atoi(v);
    else if (k == "--height") o.height = std::atoi(v);
    else if (k == "--fps") o.fps = std::atoi(v);
    else if (k == "--unplug-after") o.unplug_after = std::atol(v);
    else if (k == "--unplug-ms") o.unplug_ms = std::atol(v);
    else if (k == "--check") check_dir = v;
    else if (k == "--tolerance") o.tolerance = std::atoi(v);
    else if (k == "--format") o.mjpeg = std::string(v) == "mjpeg";
    else { std::fprintf(stderr, "stereonav-uvc-usbip: unknown option %s\n", k.c_str()); return 2; }
  }
  if (o.width <= 0 || o.width % 4 != 0 || o.height <= 0 || o.fps <= 0 || o.fps > 1000) {
    std::fprintf(stderr, "stereonav-uvc-usbip: bad size or rate\n");
    return 2;
  }
#if !defined(STEREONAV_HIL_MJPEG)
  if (o.mjpeg && check_dir.empty()) {
    std::fprintf(stderr, "stereonav-uvc-usbip: built without libturbojpeg: no --format mjpeg\n");
    return 2;
  }
#endif
  return check_dir.empty() ? serve(o) : check(check_dir, o);
}
