// GigE Vision through Aravis (see aravis_camera.h). Aravis's stream thread receives GVSP packets
// into the buffers pushed at start(); grab() pops one, checks it, copies it into the caller's
// buffers and pushes it back, so the same N buffers circulate for the whole run.
#include "stereonav/hal/aravis/aravis_camera.h"

#include <arv.h>
#include <time.h>

#include <atomic>
#include <cstring>

#include "stereonav/hal/uri_query.h"

namespace stereonav::hal::aravis {
namespace {

// GenICam PFNC value of Coord3D_C16 (16-bit depth/disparity plane); this Aravis has no name for it.
constexpr ArvPixelFormat kPfncCoord3dC16 = 0x011000B8u;

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// Frames between two camera frame ids; GigE Vision 1.x block ids are 16 bits and skip 0 on wrap.
std::int64_t id_delta(std::uint64_t from, std::uint64_t to) {
  if (from <= 0xffff && to <= 0xffff) {
    std::int64_t d = static_cast<std::int64_t>(to) - static_cast<std::int64_t>(from);
    if (d < -32768) d += 65535;
    if (d > 32767) d -= 65535;
    return d;
  }
  return static_cast<std::int64_t>(to - from);
}

std::string take_error(GError** err, const std::string& what) {
  std::string m = what;
  if (err && *err) {
    m += ": ";
    m += (*err)->message;
    g_clear_error(err);
  }
  return m;
}

}  // namespace

bool parse_gige_spec(const std::string& spec, GigeSpec* out, std::string* error) {
  GigeSpec g;
  const UriQuery query = split_uri_query(spec);
  g.left = query.target;
  if (g.left.empty()) {
    *error = "gige: needs a camera name or address: gige:<name-or-address>[?right=..&layout=..]";
    return false;
  }
  bool layout_given = false;
  for (const UriParam& p : query.params) {
    const std::string& k = p.key;
    const std::string& v = p.value;
    long n = 0;
    auto bad = [&](const char* rule) {
      *error = "gige: " + k + " " + rule + ", not '" + v + "'";
      return false;
    };
    if (k == "right") {
      if (v.empty()) return bad("must name the right camera");
      g.right = v;
    } else if (k == "layout") {
      layout_given = true;
      if (v == "pair") g.layout = Layout::kPair;
      else if (v == "sbs") g.layout = Layout::kSideBySide;
      else if (v == "disparity") g.layout = Layout::kDisparity;
      else if (v == "mono") g.layout = Layout::kMono;
      else return bad("must be pair, sbs, disparity or mono");
    } else if (k == "pixel") {
      if (v.empty()) return bad("must name a PixelFormat");
      g.pixel = v;
    } else if (k == "packet_size") {
      if (!parse_uri_int(v, 576, 16384, &n)) return bad("must be 576..16384 bytes");
      g.packet_size = static_cast<int>(n);
    } else if (k == "timeout_ms") {
      if (!parse_uri_int(v, 1, 60000, &n)) return bad("must be 1..60000 ms");
      g.frame_retention_ms = static_cast<int>(n);
    } else if (k == "width" || k == "height") {
      if (!parse_uri_int(v, 1, 65535, &n)) return bad("must be 1..65535 pixels");
      (k == "width" ? g.width : g.height) = static_cast<int>(n);
    } else if (k == "fps") {
      if (!parse_uri_number(v, &g.fps) || !(g.fps > 0.0 && g.fps <= 10000.0)) return bad("must be in (0, 10000]");
    } else if (k == "buffers") {
      if (!parse_uri_int(v, 2, 256, &n)) return bad("must be 2..256");
      g.buffers = static_cast<int>(n);
    } else if (k == "resend") {
      if (v != "0" && v != "1") return bad("must be 0 or 1");
      g.resend = v == "1";
    } else if (k == "socket") {
      if (v != "auto" && v != "udp") return bad("must be auto or udp");
      g.udp_socket = v == "udp";
    } else if (k == "socket_buffer") {
      if (v == "auto") g.socket_buffer = -1;
      else if (!parse_uri_int(v, 65536, 1L << 30, &n)) return bad("must be auto or 65536..1073741824 bytes");
      else g.socket_buffer = n;
    } else if (k == "scale") {
      if (!parse_uri_number(v, &g.disparity_scale) || !(g.disparity_scale > 0.0)) return bad("must be a positive number");
    } else if (k == "sync") {
      if (v == "frame_id") g.pair_by = PairBy::kFrameId;
      else if (v == "time") g.pair_by = PairBy::kTime;
      else return bad("must be frame_id or time");
    } else if (k == "sync_us") {
      if (!parse_uri_int(v, 1, 1000000, &n)) return bad("must be 1..1000000 us");
      g.sync_us = static_cast<int>(n);
    } else {
      *error = unknown_uri_parameter("gige: ", k,
                                     "right, layout, pixel, packet_size, timeout_ms, width, height, fps, buffers, "
                                     "resend, socket, socket_buffer, scale, sync, sync_us");
      return false;
    }
  }
  if (!layout_given && !g.right.empty()) g.layout = Layout::kPair;
  if (g.layout == Layout::kPair && g.right.empty()) {
    *error = "gige: layout=pair needs right=<name-or-address>";
    return false;
  }
  if (g.layout != Layout::kPair && !g.right.empty()) {
    *error = "gige: right= only goes with layout=pair";
    return false;
  }
  *out = g;
  return true;
}

// One GigE Vision device and its stream.
struct Side {
  std::string id;
  ArvCamera* camera = nullptr;
  ArvDevice* device = nullptr;  // owned by camera
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  guint missing_info = 0, resent_info = 0;
  bool have_info = false;
  std::uint64_t missing_before = 0, resent_before = 0;  // from the streams of earlier connections
  std::uint64_t last_id = 0;
  bool have_last = false;

  std::uint64_t missing() const { return missing_before + (have_info ? arv_stream_get_info_uint64(stream, missing_info) : 0); }
  std::uint64_t resent() const { return resent_before + (have_info ? arv_stream_get_info_uint64(stream, resent_info) : 0); }
};

struct AravisCamera::Impl {
  Side side[2];
  int sides = 1;
  std::atomic<bool> control_lost{false};
  bool connected = false;        // devices open and configured
  bool streaming = false;        // stream(s) created and acquisition started
  bool want_streaming = false;   // start() was called (reconnects restart the stream)
  std::size_t payload = 0;
  ArvPixelFormat pixel = 0;
  int sensor_width = 0, sensor_height = 0;
  CameraCounters counters;

  static void on_control_lost(ArvDevice*, gpointer self) {
    static_cast<Impl*>(self)->control_lost.store(true);  // runs on Aravis's heartbeat thread
  }

  bool connect(const GigeSpec& g, std::string* error);
  bool start_streams(const GigeSpec& g, std::string* error);
  void stop_streams();
  void disconnect();
};

// A GigE Vision device named by id (not an address): its IP address from Aravis's discovery, or
// the id itself. Aravis ties a device found by name to the interface whose discovery broadcast
// it answered, and streams to that interface's address. On a host with several interfaces that
// can be the wrong one: a camera on 127.0.0.1 found through eth0's broadcast had its stream sent
// to eth0's address, where the packet socket on eth0 never sees it, so every grab timed out.
// Opened by address, Aravis picks the interface the kernel routes to the device, as `gige:IP` does.
std::string open_address(const std::string& id) {
  GInetAddress* literal = g_inet_address_new_from_string(id.c_str());
  if (literal != nullptr) {
    g_object_unref(literal);
    return id;
  }
  arv_update_device_list();
  for (unsigned i = 0; i < arv_get_n_devices(); ++i) {
    const char* dev = arv_get_device_id(i);
    const char* protocol = arv_get_device_protocol(i);
    const char* address = arv_get_device_address(i);
    if (dev != nullptr && id == dev && protocol != nullptr && std::string(protocol) == "GigEVision" &&
        address != nullptr && address[0] != '\0') {
      return address;
    }
  }
  return id;  // not found (or not GigE Vision): Aravis reports what it can
}

bool AravisCamera::Impl::connect(const GigeSpec& g, std::string* error) {
  control_lost.store(false);
  for (int i = 0; i < sides; ++i) {
    Side& s = side[i];
    GError* err = nullptr;
    s.camera = arv_camera_new(open_address(s.id).c_str(), &err);
    if (!s.camera) {
      *error = take_error(&err, "gige: cannot open camera '" + s.id + "'");
      disconnect();
      return false;
    }
    s.device = arv_camera_get_device(s.camera);
    s.lost_handler = g_signal_connect(s.device, "control-lost", G_CALLBACK(&Impl::on_control_lost), this);
    auto fail = [&](const std::string& what) {
      *error = take_error(&err, "gige: camera '" + s.id + "': " + what);
      disconnect();
      return false;
    };
    if (!g.pixel.empty()) {
      arv_camera_set_pixel_format_from_string(s.camera, g.pixel.c_str(), &err);
      if (err) return fail("cannot set PixelFormat " + g.pixel);
    }
    if (g.width > 0 || g.height > 0) {
      gint x = 0, y = 0, w = 0, h = 0;
      arv_camera_get_region(s.camera, &x, &y, &w, &h, &err);
      if (!err) arv_camera_set_region(s.camera, 0, 0, g.width > 0 ? g.width : w, g.height > 0 ? g.height : h, &err);
      if (err) return fail("cannot set the region of interest");
    }
    if (g.fps > 0.0) {
      arv_camera_set_frame_rate(s.camera, g.fps, &err);
      if (err) return fail("cannot set AcquisitionFrameRate");
    }
    if (arv_camera_is_gv_device(s.camera)) {
      // Before the stream exists: Aravis picks its receive method when it creates it.
      if (g.udp_socket) arv_camera_gv_set_stream_options(s.camera, ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
      if (g.packet_size > 0) {
        arv_camera_gv_set_packet_size(s.camera, g.packet_size, &err);
        if (err) return fail("cannot set GevSCPSPacketSize " + std::to_string(g.packet_size));
      } else {
        arv_camera_gv_auto_packet_size(s.camera, &err);
        g_clear_error(&err);  // keeps the camera's packet size when the probe fails
      }
    }
    gint x = 0, y = 0, w = 0, h = 0;
    arv_camera_get_region(s.camera, &x, &y, &w, &h, &err);
    const ArvPixelFormat pf = arv_camera_get_pixel_format(s.camera, err ? nullptr : &err);
    const std::size_t pl = arv_camera_get_payload(s.camera, err ? nullptr : &err);
    if (err) return fail("cannot read the image geometry");
    if (i == 0) {
      sensor_width = w;
      sensor_height = h;
      pixel = pf;
      payload = pl;
    } else if (w != sensor_width || h != sensor_height || pf != pixel) {
      *error = "gige: the right camera '" + s.id + "' sends " + std::to_string(w) + "x" + std::to_string(h) +
               " " + arv_camera_get_pixel_format_as_string(s.camera, nullptr) + ", the left " +
               std::to_string(sensor_width) + "x" + std::to_string(sensor_height) + " " +
               arv_camera_get_pixel_format_as_string(side[0].camera, nullptr);
      disconnect();
      return false;
    }
  }
  connected = true;
  return true;
}

bool AravisCamera::Impl::start_streams(const GigeSpec& g, std::string* error) {
  for (int i = 0; i < sides; ++i) {
    Side& s = side[i];
    GError* err = nullptr;
    s.stream = arv_camera_create_stream(s.camera, nullptr, nullptr, &err);
    if (!s.stream) {
      *error = take_error(&err, "gige: camera '" + s.id + "': cannot create the stream");
      stop_streams();
      return false;
    }
    if (ARV_IS_GV_STREAM(s.stream)) {
      g_object_set(s.stream, "packet-resend",
                   g.resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
      if (g.frame_retention_ms > 0) g_object_set(s.stream, "frame-retention", static_cast<guint>(g.frame_retention_ms) * 1000u, nullptr);
      // The kernel caps the size at net.core.rmem_max (docs/cameras.md).
      if (g.socket_buffer == -1) g_object_set(s.stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
      if (g.socket_buffer > 0)
        g_object_set(s.stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                     static_cast<gint>(g.socket_buffer), nullptr);
    }
    s.have_info = false;
    const guint n = arv_stream_get_n_infos(s.stream);
    bool m = false, r = false;
    for (guint k = 0; k < n; ++k) {
      const char* name = arv_stream_get_info_name(s.stream, k);
      if (std::strcmp(name, "n_missing_packets") == 0) s.missing_info = k, m = true;
      if (std::strcmp(name, "n_resent_packets") == 0) s.resent_info = k, r = true;
    }
    s.have_info = m && r;
    // Every buffer the stream will ever use, allocated here.
    for (int b = 0; b < g.buffers; ++b) arv_stream_push_buffer(s.stream, arv_buffer_new(payload, nullptr));
    s.have_last = false;
  }
  for (int i = 0; i < sides; ++i) {
    GError* err = nullptr;
    arv_camera_start_acquisition(side[i].camera, &err);
    if (err) {
      *error = take_error(&err, "gige: camera '" + side[i].id + "': AcquisitionStart failed");
      stop_streams();
      return false;
    }
  }
  streaming = true;
  return true;
}

void AravisCamera::Impl::stop_streams() {
  for (int i = 0; i < sides; ++i) {
    Side& s = side[i];
    if (s.camera && streaming) arv_camera_stop_acquisition(s.camera, nullptr);
    if (s.stream) {
      s.missing_before = s.missing();
      s.resent_before = s.resent();
      s.have_info = false;
      g_object_unref(s.stream);  // stops its thread and frees its buffers
      s.stream = nullptr;
    }
  }
  streaming = false;
}

void AravisCamera::Impl::disconnect() {
  stop_streams();
  for (int i = 0; i < sides; ++i) {
    Side& s = side[i];
    if (s.lost_handler) g_signal_handler_disconnect(s.device, s.lost_handler);
    s.lost_handler = 0;
    if (s.camera) g_object_unref(s.camera);
    s.camera = nullptr;
    s.device = nullptr;
  }
  connected = false;
}

AravisCamera::AravisCamera(GigeSpec spec) : impl_(new Impl), spec_(std::move(spec)) {
  impl_->side[0].id = spec_.left;
  impl_->side[1].id = spec_.right;
  impl_->sides = spec_.layout == Layout::kPair ? 2 : 1;
}

AravisCamera::~AravisCamera() { impl_->disconnect(); }

bool AravisCamera::open(std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  impl_->disconnect();
  if (!impl_->connect(spec_, error)) return false;
  Impl& m = *impl_;
  CameraInfo info;
  const ArvPixelFormat pf = m.pixel;
  const char* pf_name = arv_camera_get_pixel_format_as_string(m.side[0].camera, nullptr);
  const std::string pf_str = pf_name ? pf_name : "?";
  if (spec_.layout == Layout::kDisparity) {
    if (pf != ARV_PIXEL_FORMAT_MONO_16 && pf != kPfncCoord3dC16) {
      *error = "gige: layout=disparity needs PixelFormat Coord3D_C16 or Mono16, the camera sends " + pf_str;
      m.disconnect();
      return false;
    }
    info.kind = FrameKind::kDisparity;
    info.format = PixelFormat::kDisparity16;
    info.rectified = true;
    info.disparity_scale = spec_.disparity_scale;
  } else if (pf == ARV_PIXEL_FORMAT_MONO_8) {
    info.format = PixelFormat::kMono8;
  } else if (pf == ARV_PIXEL_FORMAT_RGB_8_PACKED || pf == ARV_PIXEL_FORMAT_BGR_8_PACKED) {
    info.format = PixelFormat::kBgr8;
  } else {
    *error = "gige: PixelFormat " + pf_str + " is not supported (Mono8, RGB8, BGR8; set one with pixel=)";
    m.disconnect();
    return false;
  }
  info.width = m.sensor_width;
  info.height = m.sensor_height;
  if (spec_.layout == Layout::kSideBySide) {
    if (m.sensor_width % 2 != 0) {
      *error = "gige: layout=sbs needs an even image width, the camera sends " + std::to_string(m.sensor_width);
      m.disconnect();
      return false;
    }
    info.width = m.sensor_width / 2;
  }
  if (spec_.layout == Layout::kMono) info.kind = FrameKind::kMono;
  if (spec_.layout == Layout::kPair || spec_.layout == Layout::kSideBySide) info.kind = FrameKind::kStereoPair;
  const std::size_t needed = static_cast<std::size_t>(m.sensor_width) * static_cast<std::size_t>(m.sensor_height) *
                             (info.format == PixelFormat::kMono8 ? 1 : info.format == PixelFormat::kBgr8 ? 3 : 2);
  if (m.payload < needed) {
    *error = "gige: payload " + std::to_string(m.payload) + " bytes is smaller than the image (" +
             std::to_string(needed) + ")";
    m.disconnect();
    return false;
  }
  info.nominal_fps = arv_camera_get_frame_rate(m.side[0].camera, nullptr);
  for (int i = 0; i < m.sides; ++i) {
    const char* model = arv_camera_get_model_name(m.side[i].camera, nullptr);
    const char* serial = arv_camera_get_device_serial_number(m.side[i].camera, nullptr);
    if (i) info.description += " + ";
    info.description += std::string("GigE ") + (model ? model : "?") + " " + (serial ? serial : "?") + " at " + m.side[i].id;
  }
  info.description += " (" + pf_str + ")";
  info_ = info;
  return true;
}

bool AravisCamera::start(std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  if (!impl_->connected) {
    *error = "gige: start() before a successful open()";
    return false;
  }
  if (impl_->streaming) return true;
  impl_->want_streaming = impl_->start_streams(spec_, error);
  return impl_->want_streaming;
}

void AravisCamera::stop() {
  impl_->want_streaming = false;
  impl_->stop_streams();
}

void AravisCamera::simulate_control_lost() {
  if (impl_->side[0].device) g_signal_emit_by_name(impl_->side[0].device, "control-lost");
}

namespace {

// Copies a checked buffer into the caller's images.
void copy_out(const std::uint8_t* src, Layout layout, const CameraInfo& info, int sensor_width, bool rgb_source,
              StereoFrame& frame, bool right_side) {
  const std::size_t bpp = bytes_per_pixel(info.format);
  const std::size_t src_stride = static_cast<std::size_t>(sensor_width) * bpp;
  const std::size_t row = static_cast<std::size_t>(info.width) * bpp;
  const ImageView& dst0 = layout == Layout::kDisparity ? frame.disparity : right_side ? frame.right : frame.left;
  for (int y = 0; y < info.height; ++y) {
    const std::uint8_t* s = src + static_cast<std::size_t>(y) * src_stride;
    std::uint8_t* d = dst0.data + static_cast<std::size_t>(y) * dst0.stride;
    if (rgb_source) {
      for (int x = 0; x < info.width; ++x) {
        d[3 * x] = s[3 * x + 2];
        d[3 * x + 1] = s[3 * x + 1];
        d[3 * x + 2] = s[3 * x];
      }
    } else {
      std::memcpy(d, s, row);  // GigE Vision 16-bit pixels are little-endian, as the Jetson and x86
    }
    if (layout == Layout::kSideBySide) {
      std::uint8_t* r = frame.right.data + static_cast<std::size_t>(y) * frame.right.stride;
      std::memcpy(r, s + row, row);
    }
  }
}

bool views_match(const ImageView& v, const CameraInfo& info) {
  return v.data != nullptr && v.width == info.width && v.height == info.height && v.format == info.format &&
         v.stride >= static_cast<std::size_t>(info.width) * bytes_per_pixel(info.format);
}

}  // namespace

FrameStatus AravisCamera::grab(StereoFrame& frame, std::int64_t timeout_ns) {
  Impl& m = *impl_;
  if (m.connected && m.control_lost.load()) {
    m.disconnect();
    ++m.counters.disconnects;
    last_error_ = "gige: control of the camera was lost";
    return FrameStatus::kDisconnected;
  }
  if (!m.connected) {
    // Init-time work (allocates, may block for the GVCP timeout): only while disconnected.
    std::string error;
    if (!m.want_streaming || !m.connect(spec_, &error)) {
      if (!error.empty()) last_error_ = error;
      return FrameStatus::kDisconnected;
    }
    if (m.sensor_width != (spec_.layout == Layout::kSideBySide ? 2 * info_.width : info_.width) ||
        m.sensor_height != info_.height || !m.start_streams(spec_, &error)) {
      last_error_ = error.empty() ? "gige: the camera came back with a different image size" : error;
      m.disconnect();
      return FrameStatus::kDisconnected;
    }
    ++m.counters.reconnects;
  }
  if (!m.streaming) {
    ++m.counters.frames_timeout;
    return FrameStatus::kTimeout;
  }
  const bool left_ok = views_match(spec_.layout == Layout::kDisparity ? frame.disparity : frame.left, info_);
  const bool right_ok = info_.kind != FrameKind::kStereoPair || views_match(frame.right, info_);
  const std::int64_t deadline = clock_ns(CLOCK_MONOTONIC) + (timeout_ns > 0 ? timeout_ns : 0);
  const std::size_t needed = static_cast<std::size_t>(m.sensor_width) * static_cast<std::size_t>(m.sensor_height) *
                             bytes_per_pixel(info_.format);

  // Pops the next buffer of side i, waiting until the deadline. nullptr on timeout.
  auto pop = [&](int i) -> ArvBuffer* {
    const std::int64_t left_ns = deadline - clock_ns(CLOCK_MONOTONIC);
    const guint64 us = left_ns > 0 ? static_cast<guint64>(left_ns / 1000) : 0;
    return us > 0 ? arv_stream_timeout_pop_buffer(m.side[i].stream, us) : arv_stream_try_pop_buffer(m.side[i].stream);
  };
  // A buffer may be passed on only when complete and of the negotiated geometry.
  auto complete = [&](ArvBuffer* b) {
    std::size_t size = 0;
    const void* data = arv_buffer_get_data(b, &size);
    return arv_buffer_get_status(b) == ARV_BUFFER_STATUS_SUCCESS && data != nullptr && size >= needed &&
           arv_buffer_get_payload_type(b) == ARV_BUFFER_PAYLOAD_TYPE_IMAGE &&
           arv_buffer_get_image_width(b) == m.sensor_width && arv_buffer_get_image_height(b) == m.sensor_height;
  };
  auto note_id = [&](Side& s, std::uint64_t id) {
    if (s.have_last) {
      const std::int64_t d = id_delta(s.last_id, id);
      if (d > 1) m.counters.sequence_gaps += static_cast<std::uint64_t>(d - 1);
    }
    s.last_id = id;
    s.have_last = true;
  };

  ArvBuffer* b0 = pop(0);
  if (!b0) {
    ++m.counters.frames_timeout;
    return FrameStatus::kTimeout;
  }
  ArvBuffer* b1 = nullptr;
  if (m.sides == 2) {
    // Pair the two streams: drop the older side's buffer until both name the same frame.
    b1 = pop(1);
    while (b1) {
      std::int64_t d = 0;  // > 0: the right buffer is newer
      if (spec_.pair_by == PairBy::kFrameId) {
        d = id_delta(arv_buffer_get_frame_id(b0), arv_buffer_get_frame_id(b1));
      } else {
        const std::int64_t dt = static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b1)) -
                                static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b0));
        d = dt > spec_.sync_us * 1000LL ? 1 : dt < -spec_.sync_us * 1000LL ? -1 : 0;
      }
      if (d == 0) break;
      if (d > 0) {
        arv_stream_push_buffer(m.side[0].stream, b0);
        b0 = pop(0);
        if (!b0) break;
      } else {
        arv_stream_push_buffer(m.side[1].stream, b1);
        b1 = pop(1);
      }
    }
    if (!b0 || !b1) {
      if (b0) arv_stream_push_buffer(m.side[0].stream, b0);
      if (b1) arv_stream_push_buffer(m.side[1].stream, b1);
      ++m.counters.frames_timeout;
      return FrameStatus::kTimeout;
    }
  }
  note_id(m.side[0], arv_buffer_get_frame_id(b0));
  FrameStatus status = FrameStatus::kOk;
  if (!complete(b0) || (b1 && !complete(b1)) || !left_ok || !right_ok) {
    status = FrameStatus::kIncomplete;
    ++m.counters.frames_incomplete;
  } else {
    const bool rgb = m.pixel == ARV_PIXEL_FORMAT_RGB_8_PACKED;
    std::size_t size = 0;
    copy_out(static_cast<const std::uint8_t*>(arv_buffer_get_data(b0, &size)), spec_.layout, info_, m.sensor_width,
             rgb, frame, false);
    if (b1) {
      copy_out(static_cast<const std::uint8_t*>(arv_buffer_get_data(b1, &size)), spec_.layout, info_,
               m.sensor_width, rgb, frame, true);
    }
    // Aravis stamps arrival on the real-time clock; the interface wants the monotonic one.
    const std::int64_t arrival = static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b0));
    frame.timestamp_ns = arrival_to_monotonic_ns(arrival, clock_ns(CLOCK_REALTIME), clock_ns(CLOCK_MONOTONIC));
    frame.sequence = arv_buffer_get_frame_id(b0);
    ++m.counters.frames_ok;
  }
  arv_stream_push_buffer(m.side[0].stream, b0);
  if (b1) arv_stream_push_buffer(m.side[1].stream, b1);
  return status;
}

CameraCounters AravisCamera::counters() const {
  CameraCounters c = impl_->counters;
  for (int i = 0; i < impl_->sides; ++i) {
    c.packets_lost += impl_->side[i].missing();
    c.packets_resent += impl_->side[i].resent();
  }
  return c;
}

std::int64_t arrival_to_monotonic_ns(std::int64_t arrival_realtime_ns, std::int64_t now_realtime_ns,
                                     std::int64_t now_monotonic_ns) {
  const std::int64_t age_ns = now_realtime_ns - arrival_realtime_ns;
  return now_monotonic_ns - (age_ns > 0 ? age_ns : 0);
}

std::unique_ptr<StereoCamera> make_gige_camera(const std::string& spec, const CameraOptions&, std::string* error) {
  GigeSpec g;
  if (!parse_gige_spec(spec, &g, error)) return nullptr;
  return std::make_unique<AravisCamera>(std::move(g));
}

}  // namespace stereonav::hal::aravis
