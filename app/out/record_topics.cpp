// The recorded topics (record_topics.h): raw layouts in the ring, JSON schemas, JSON encoders.
#include "out/record_topics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace stereonav::app {
namespace {

// ---- Raw layouts (what the loop copies into the ring) -------------------------------------------
struct ImageHead {
  std::uint32_t width, height, step;
  char encoding[8];
  char frame_id[24];
};
struct PointsHead {
  std::uint32_t n;
  char frame_id[24];
};
struct GridHead {
  std::int32_t width, height;
  float resolution, origin_x, origin_y, origin_yaw;
};
struct PosesHead {
  std::uint32_t n;
};
struct TfRaw {
  Pose2 pose;
  float cam_xyz[3], cam_q[4];
};
struct CmdVelRaw {
  double v, omega, wheel[2];
};
struct StateRaw {
  char from[20], to[20], reason[120];
};
struct CanRaw {
  hal::CanFrame frame;
  std::uint8_t sent;
};

void copy_name(char* dst, std::size_t cap, const char* src) {
  std::snprintf(dst, cap, "%s", src != nullptr ? src : "");
}

// ---- JSON into a fixed buffer -------------------------------------------------------------------
struct Buf {
  char* p;
  char* end;
  bool ok = true;
  void raw(const char* s) {
    const std::size_t n = std::strlen(s);
    if (static_cast<std::size_t>(end - p) < n) {
      ok = false;
      return;
    }
    std::memcpy(p, s, n);
    p += n;
  }
  template <typename... A>
  void fmt(const char* f, A... a) {
    if (!ok) return;
    const int n = std::snprintf(p, static_cast<std::size_t>(end - p), f, a...);
    if (n < 0 || n >= end - p) {
      ok = false;
      return;
    }
    p += n;
  }
  // A JSON string value (quotes, escapes for " \ and control characters).
  void str(const char* s) {
    raw("\"");
    for (; ok && *s != 0; ++s) {
      const unsigned char c = static_cast<unsigned char>(*s);
      if (c == '"' || c == '\\') {
        fmt("\\%c", c);
      } else if (c < 0x20) {
        fmt("\\u%04x", c);
      } else if (p < end) {
        *p++ = static_cast<char>(c);
      } else {
        ok = false;
      }
    }
    raw("\"");
  }
  void num(double v) { std::isfinite(v) ? fmt("%.9g", v) : raw("null"); }  // floats: read back exact
  void num17(double v) { std::isfinite(v) ? fmt("%.17g", v) : raw("null"); }  // doubles: read back exact
  void time(std::uint64_t t_ns) {
    fmt("\"timestamp\":{\"sec\":%llu,\"nsec\":%llu}", static_cast<unsigned long long>(t_ns / 1000000000ull),
        static_cast<unsigned long long>(t_ns % 1000000000ull));
  }
  void pose(double x, double y, double z, double qx, double qy, double qz, double qw) {
    raw("{\"position\":{\"x\":");
    num(x);
    raw(",\"y\":");
    num(y);
    raw(",\"z\":");
    num(z);
    raw("},\"orientation\":{\"x\":");
    num(qx);
    raw(",\"y\":");
    num(qy);
    raw(",\"z\":");
    num(qz);
    raw(",\"w\":");
    num(qw);
    raw("}}");
  }
  void pose2(const Pose2& q) {
    const double h = 0.5 * static_cast<double>(q.yaw_rad);
    pose(q.x_m, q.y_m, 0.0, 0.0, 0.0, std::sin(h), std::cos(h));
  }
  void base64(const std::uint8_t* d, std::size_t n) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const std::size_t out = (n + 2) / 3 * 4;
    if (static_cast<std::size_t>(end - p) < out + 2) {
      ok = false;
      return;
    }
    *p++ = '"';
    std::size_t i = 0;
    for (; i + 3 <= n; i += 3) {
      const std::uint32_t v = (std::uint32_t{d[i]} << 16) | (std::uint32_t{d[i + 1]} << 8) | d[i + 2];
      *p++ = k[v >> 18];
      *p++ = k[(v >> 12) & 63];
      *p++ = k[(v >> 6) & 63];
      *p++ = k[v & 63];
    }
    if (i < n) {
      const std::uint32_t v = (std::uint32_t{d[i]} << 16) | (i + 1 < n ? std::uint32_t{d[i + 1]} << 8 : 0u);
      *p++ = k[v >> 18];
      *p++ = k[(v >> 12) & 63];
      *p++ = i + 1 < n ? k[(v >> 6) & 63] : '=';
      *p++ = '=';
    }
    *p++ = '"';
  }
  std::size_t done(char* start) const { return ok ? static_cast<std::size_t>(p - start) : 0; }
};

// ---- Encoders (writer thread) -------------------------------------------------------------------
std::size_t encode_image(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  ImageHead h;
  if (size < sizeof h) return 0;
  std::memcpy(&h, raw, sizeof h);
  if (size - sizeof h < static_cast<std::size_t>(h.step) * h.height) return 0;
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"frame_id\":");
  b.str(h.frame_id);
  b.fmt(",\"width\":%u,\"height\":%u,\"encoding\":", h.width, h.height);
  b.str(h.encoding);
  b.fmt(",\"step\":%u,\"data\":", h.step);
  b.base64(raw + sizeof h, static_cast<std::size_t>(h.step) * h.height);
  b.raw("}");
  return b.done(out);
}

void packed_fields(Buf& b, const char* const* names, int n, int type, int size) {
  b.raw("\"fields\":[");
  for (int i = 0; i < n; ++i) {
    b.fmt("%s{\"name\":\"%s\",\"offset\":%d,\"type\":%d}", i == 0 ? "" : ",", names[i], i * size, type);
  }
  b.raw("]");
}

std::size_t encode_points(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  PointsHead h;
  if (size < sizeof h) return 0;
  std::memcpy(&h, raw, sizeof h);
  if (size - sizeof h < std::size_t{h.n} * 12) return 0;
  static const char* const xyz[3] = {"x", "y", "z"};
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"frame_id\":");
  b.str(h.frame_id);
  b.raw(",\"pose\":");
  b.pose(0, 0, 0, 0, 0, 0, 1);
  b.raw(",\"point_stride\":12,");
  packed_fields(b, xyz, 3, 7, 4);  // FLOAT32
  b.raw(",\"data\":");
  b.base64(raw + sizeof h, std::size_t{h.n} * 12);
  b.raw("}");
  return b.done(out);
}

std::size_t encode_grid(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  GridHead h;
  if (size < sizeof h) return 0;
  std::memcpy(&h, raw, sizeof h);
  const std::size_t cells = static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.height);
  if (h.width <= 0 || h.height <= 0 || size - sizeof h < cells) return 0;
  static const char* const occupancy[1] = {"occupancy"};
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"frame_id\":\"map\",\"pose\":");
  const double y2 = 0.5 * static_cast<double>(h.origin_yaw);
  b.pose(h.origin_x, h.origin_y, 0.0, 0.0, 0.0, std::sin(y2), std::cos(y2));
  b.fmt(",\"column_count\":%d,\"cell_size\":{\"x\":", h.width);
  b.num(h.resolution);
  b.raw(",\"y\":");
  b.num(h.resolution);
  b.fmt("},\"row_stride\":%d,\"cell_stride\":1,", h.width);
  packed_fields(b, occupancy, 1, 2, 1);  // INT8: 0 free, 100 occupied, -1 unknown (the ROS map's)
  b.raw(",\"data\":");
  b.base64(raw + sizeof h, cells);
  b.raw("}");
  return b.done(out);
}

std::size_t encode_poses(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  PosesHead h;
  if (size < sizeof h) return 0;
  std::memcpy(&h, raw, sizeof h);
  if (size - sizeof h < std::size_t{h.n} * sizeof(Pose2)) return 0;
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"frame_id\":\"map\",\"poses\":[");
  for (std::uint32_t i = 0; i < h.n && b.ok; ++i) {
    Pose2 q;
    std::memcpy(&q, raw + sizeof h + i * sizeof(Pose2), sizeof q);
    if (i != 0) b.raw(",");
    b.pose2(q);
  }
  b.raw("]}");
  return b.done(out);
}

void transform(Buf& b, std::uint64_t t, const char* parent, const char* child, double x, double y, double z,
               double qx, double qy, double qz, double qw) {
  b.raw("{");
  b.time(t);
  b.fmt(",\"parent_frame_id\":\"%s\",\"child_frame_id\":\"%s\",\"translation\":{\"x\":", parent, child);
  b.num(x);
  b.raw(",\"y\":");
  b.num(y);
  b.raw(",\"z\":");
  b.num(z);
  b.raw("},\"rotation\":{\"x\":");
  b.num(qx);
  b.raw(",\"y\":");
  b.num(qy);
  b.raw(",\"z\":");
  b.num(qz);
  b.raw(",\"w\":");
  b.num(qw);
  b.raw("}}");
}

std::size_t encode_tf(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  TfRaw r;
  if (size != sizeof r) return 0;
  std::memcpy(&r, raw, sizeof r);
  Buf b{out, out + cap};
  b.raw("{\"transforms\":[");
  transform(b, t, "map", "odom", 0, 0, 0, 0, 0, 0, 1);
  b.raw(",");
  const double h = 0.5 * static_cast<double>(r.pose.yaw_rad);
  transform(b, t, "odom", "base_link", r.pose.x_m, r.pose.y_m, 0, 0, 0, std::sin(h), std::cos(h));
  b.raw(",");
  transform(b, t, "base_link", "camera", r.cam_xyz[0], r.cam_xyz[1], r.cam_xyz[2], r.cam_q[0], r.cam_q[1], r.cam_q[2],
            r.cam_q[3]);
  b.raw("]}");
  return b.done(out);
}

std::size_t encode_odom(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  Pose2 q;
  if (size != sizeof q) return 0;
  std::memcpy(&q, raw, sizeof q);
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"frame_id\":\"map\",\"pose\":");
  b.pose2(q);
  b.raw("}");
  return b.done(out);
}

std::size_t encode_cmd_vel(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  CmdVelRaw c;
  if (size != sizeof c) return 0;
  std::memcpy(&c, raw, sizeof c);
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"linear_mps\":");
  b.num17(c.v);
  b.raw(",\"angular_radps\":");
  b.num17(c.omega);
  b.raw(",\"wheel_turns_s\":[");
  b.num17(c.wheel[0]);
  b.raw(",");
  b.num17(c.wheel[1]);
  b.raw("]}");
  return b.done(out);
}

std::size_t encode_state(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  StateRaw s;
  if (size != sizeof s) return 0;
  std::memcpy(&s, raw, sizeof s);
  s.from[sizeof s.from - 1] = s.to[sizeof s.to - 1] = s.reason[sizeof s.reason - 1] = 0;
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"from\":");
  b.str(s.from);
  b.raw(",\"to\":");
  b.str(s.to);
  b.raw(",\"reason\":");
  b.str(s.reason);
  b.raw("}");
  return b.done(out);
}

std::size_t encode_can(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  CanRaw c;
  if (size != sizeof c) return 0;
  std::memcpy(&c, raw, sizeof c);
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.fmt(",\"direction\":\"%s\",\"id\":%u,\"extended\":%s,\"rtr\":%s,\"data\":[", c.sent != 0 ? "tx" : "rx",
        c.frame.id, c.frame.extended ? "true" : "false", c.frame.rtr ? "true" : "false");
  for (int i = 0; i < c.frame.len && i < 8; ++i) b.fmt("%s%u", i == 0 ? "" : ",", c.frame.data[i]);
  b.raw("]}");
  return b.done(out);
}

const char* bus_name(std::uint8_t s) {
  switch (static_cast<hal::CanBusState>(s)) {
    case hal::CanBusState::kActive: return "active";
    case hal::CanBusState::kErrorWarning: return "warning";
    case hal::CanBusState::kErrorPassive: return "passive";
    case hal::CanBusState::kBusOff: return "bus_off";
    case hal::CanBusState::kDown: return "down";
  }
  return "down";
}

std::size_t encode_replay(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  ReplayCycleRaw c;
  if (size != sizeof c) return 0;
  std::memcpy(&c, raw, sizeof c);
  static const char* const kFrame[] = {"ok", "timeout", "incomplete", "disconnected"};
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.fmt(",\"cycle\":%llu,\"now_ns\":%lld,\"frame\":\"%s\"", static_cast<unsigned long long>(c.cycle),
        static_cast<long long>(c.now_ns), kFrame[c.frame_status < 4 ? c.frame_status : 3]);
  if (c.frame_status == 0) {
    b.fmt(",\"frame_stamp_ns\":%lld,\"frame_sequence\":%llu", static_cast<long long>(c.frame_stamp_ns),
          static_cast<unsigned long long>(c.frame_sequence));
  }
  if (c.worker_result != 0) b.raw(",\"worker_result\":true");
  if (c.has_pose != 0) {
    b.raw(",\"pose\":{\"x\":");
    b.num(c.pose.x_m);
    b.raw(",\"y\":");
    b.num(c.pose.y_m);
    b.raw(",\"yaw\":");
    b.num(c.pose.yaw_rad);
    b.raw(",\"v\":");
    b.num(c.v_mps);
    b.raw(",\"omega\":");
    b.num(c.omega_radps);
    b.raw("}");
  }
  if (c.has_estop != 0) {
    b.fmt(",\"estop\":{\"read\":%s,\"asserted\":%s}", c.estop_read != 0 ? "true" : "false",
          c.estop_asserted != 0 ? "true" : "false");
  }
  if (c.has_bus != 0) b.fmt(",\"bus\":\"%s\"", bus_name(c.bus_state));
  if (c.events_lost != 0) b.raw(",\"events_lost\":true");
  b.raw(",\"events\":[");
  for (int i = 0; i < c.events && i < 4; ++i) {
    const ReplayEvent& e = c.event[i];
    b.raw(i == 0 ? "{" : ",{");
    if (e.kind == 1) {
      b.raw("\"kind\":\"goal\",\"x\":");
      b.num(e.x_m);
      b.raw(",\"y\":");
      b.num(e.y_m);
    } else {
      b.raw(e.kind == 2 ? "\"kind\":\"rearm\"" : "\"kind\":\"cancel\"");
    }
    b.raw("}");
  }
  b.raw("]}");
  return b.done(out);
}

std::size_t encode_log(const std::uint8_t* raw, std::size_t size, std::uint64_t t, char* out, std::size_t cap) {
  char line[512];
  const std::size_t n = std::min(size, sizeof line - 1);
  std::memcpy(line, raw, n);
  line[n] = 0;
  Buf b{out, out + cap};
  b.raw("{");
  b.time(t);
  b.raw(",\"level\":2,\"message\":");  // INFO
  b.str(line);
  b.raw(",\"name\":\"stereonav\",\"file\":\"\",\"line\":0}");
  return b.done(out);
}

// ---- Schemas (JSON Schema; Foxglove's fields, without their descriptions) ------------------------
const std::string kTime = R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";
const std::string kVec3 = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}})";
const std::string kQuat = R"({"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}})";
const std::string kPose = R"({"type":"object","properties":{"position":)" + kVec3 + R"(,"orientation":)" + kQuat + "}}";
const std::string kFields = R"({"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer","minimum":0},"type":{"type":"integer"}}}})";
const std::string kBytes = R"({"type":"string","contentEncoding":"base64"})";

std::string object(const std::string& title, const std::string& props) {
  return R"({"title":")" + title + R"(","type":"object","properties":{)" + props + "}}";
}
const std::string kRawImage = object("foxglove.RawImage", R"("timestamp":)" + kTime + R"(,"frame_id":{"type":"string"},"width":{"type":"integer","minimum":0},"height":{"type":"integer","minimum":0},"encoding":{"type":"string"},"step":{"type":"integer","minimum":0},"data":)" + kBytes);
const std::string kPointCloud = object("foxglove.PointCloud", R"("timestamp":)" + kTime + R"(,"frame_id":{"type":"string"},"pose":)" + kPose + R"(,"point_stride":{"type":"integer","minimum":0},"fields":)" + kFields + R"(,"data":)" + kBytes);
const std::string kGrid = object("foxglove.Grid", R"("timestamp":)" + kTime + R"(,"frame_id":{"type":"string"},"pose":)" + kPose + R"(,"column_count":{"type":"integer","minimum":0},"cell_size":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"}}},"row_stride":{"type":"integer","minimum":0},"cell_stride":{"type":"integer","minimum":0},"fields":)" + kFields + R"(,"data":)" + kBytes);
const std::string kPosesInFrame = object("foxglove.PosesInFrame", R"("timestamp":)" + kTime + R"(,"frame_id":{"type":"string"},"poses":{"type":"array","items":)" + kPose + "}");
const std::string kPoseInFrame = object("foxglove.PoseInFrame", R"("timestamp":)" + kTime + R"(,"frame_id":{"type":"string"},"pose":)" + kPose);
const std::string kFrameTransforms = object("foxglove.FrameTransforms", R"("transforms":{"type":"array","items":{"type":"object","properties":{"timestamp":)" + kTime + R"(,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":)" + kVec3 + R"(,"rotation":)" + kQuat + "}}}");
const std::string kCmdVel = object("stereonav.CmdVel", R"("timestamp":)" + kTime + R"(,"linear_mps":{"type":"number"},"angular_radps":{"type":"number"},"wheel_turns_s":{"type":"array","items":{"type":"number"},"minItems":2,"maxItems":2})");
const std::string kCanFrame = object("stereonav.CanFrame", R"("timestamp":)" + kTime + R"(,"direction":{"type":"string","enum":["tx","rx"]},"id":{"type":"integer","minimum":0},"extended":{"type":"boolean"},"rtr":{"type":"boolean"},"data":{"type":"array","items":{"type":"integer","minimum":0,"maximum":255},"maxItems":8})");
const std::string kLog = object("foxglove.Log", R"("timestamp":)" + kTime + R"(,"level":{"type":"integer","minimum":0,"maximum":5},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer","minimum":0})");
const std::string kReplayCycle = object("stereonav.ReplayCycle", R"("timestamp":)" + kTime + R"(,"cycle":{"type":"integer","minimum":1},"now_ns":{"type":"integer"},"frame":{"type":"string","enum":["ok","timeout","incomplete","disconnected"]},"frame_stamp_ns":{"type":"integer"},"frame_sequence":{"type":"integer","minimum":0},"worker_result":{"type":"boolean"},"pose":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"yaw":{"type":"number"},"v":{"type":"number"},"omega":{"type":"number"}}},"estop":{"type":"object","properties":{"read":{"type":"boolean"},"asserted":{"type":"boolean"}}},"bus":{"type":"string","enum":["active","warning","passive","bus_off","down"]},"events_lost":{"type":"boolean"},"events":{"type":"array","items":{"type":"object","properties":{"kind":{"type":"string","enum":["goal","rearm","cancel"]},"x":{"type":"number"},"y":{"type":"number"}}}})");
const std::string kStateChange = object("stereonav.StateChange", R"("timestamp":)" + kTime + R"(,"from":{"type":"string"},"to":{"type":"string"},"reason":{"type":"string"})");

}  // namespace

bool add_run_topics(Recorder& r, RecordTopics* t) {
  struct Entry {
    int* slot;
    const char* topic;
    const char* schema;
    const std::string* json;
    RecordEncoder enc;
  };
  const Entry entries[] = {
      {&t->left, "/camera/left", "foxglove.RawImage", &kRawImage, encode_image},
      {&t->right, "/camera/right", "foxglove.RawImage", &kRawImage, encode_image},
      {&t->disparity, "/stereo/disparity", "foxglove.RawImage", &kRawImage, encode_image},
      {&t->disparity_raw, "/camera/disparity_raw", "foxglove.RawImage", &kRawImage, encode_image},
      {&t->obstacles, "/cloud/obstacles", "foxglove.PointCloud", &kPointCloud, encode_points},
      {&t->floor, "/cloud/floor", "foxglove.PointCloud", &kPointCloud, encode_points},
      {&t->map, "/map", "foxglove.Grid", &kGrid, encode_grid},
      {&t->plan_global, "/plan/global", "foxglove.PosesInFrame", &kPosesInFrame, encode_poses},
      {&t->plan_local, "/plan/local", "foxglove.PosesInFrame", &kPosesInFrame, encode_poses},
      {&t->tf, "/tf", "foxglove.FrameTransforms", &kFrameTransforms, encode_tf},
      {&t->odom, "/odom", "foxglove.PoseInFrame", &kPoseInFrame, encode_odom},
      {&t->cmd_vel, "/cmd_vel", "stereonav.CmdVel", &kCmdVel, encode_cmd_vel},
      {&t->state, "/state", "stereonav.StateChange", &kStateChange, encode_state},
      {&t->can, "/can", "stereonav.CanFrame", &kCanFrame, encode_can},
      {&t->log, "/log", "foxglove.Log", &kLog, encode_log},
      {&t->replay, "/replay/cycle", "stereonav.ReplayCycle", &kReplayCycle, encode_replay},
  };
  for (const Entry& e : entries) {
    *e.slot = r.add_topic(e.topic, e.schema, *e.json, e.enc);
    if (*e.slot < 0) return false;
  }
  return true;
}

void post_mono8(Recorder& r, int topic, std::uint64_t t_ns, const std::uint8_t* pixels, int width, int height,
                std::size_t stride, const char* frame_id) {
  if (topic < 0 || pixels == nullptr || width <= 0 || height <= 0) return;
  const std::size_t row = static_cast<std::size_t>(width);
  std::uint8_t* p = r.reserve(topic, sizeof(ImageHead) + row * static_cast<std::size_t>(height), t_ns);
  if (p == nullptr) return;
  ImageHead h{static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height), static_cast<std::uint32_t>(row), {}, {}};
  copy_name(h.encoding, sizeof h.encoding, "mono8");
  copy_name(h.frame_id, sizeof h.frame_id, frame_id);
  std::memcpy(p, &h, sizeof h);
  for (int y = 0; y < height; ++y) std::memcpy(p + sizeof h + static_cast<std::size_t>(y) * row, pixels + static_cast<std::size_t>(y) * stride, row);
  r.commit();
}

void post_disparity16(Recorder& r, int topic, std::uint64_t t_ns, const void* pixels, bool is_signed, float scale,
                      int width, int height, std::size_t stride_bytes, const char* frame_id) {
  if (topic < 0 || pixels == nullptr || width <= 0 || height <= 0 || !(scale > 0.f)) return;
  const std::size_t row = static_cast<std::size_t>(width) * 2;
  std::uint8_t* p = r.reserve(topic, sizeof(ImageHead) + row * static_cast<std::size_t>(height), t_ns);
  if (p == nullptr) return;
  ImageHead h{static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height), static_cast<std::uint32_t>(row), {}, {}};
  copy_name(h.encoding, sizeof h.encoding, "16UC1");
  copy_name(h.frame_id, sizeof h.frame_id, frame_id);
  std::memcpy(p, &h, sizeof h);
  const float k = 16.f / scale;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = static_cast<const std::uint8_t*>(pixels) + static_cast<std::size_t>(y) * stride_bytes;
    std::uint8_t* dst = p + sizeof h + static_cast<std::size_t>(y) * row;
    for (int x = 0; x < width; ++x) {
      std::int32_t v;
      if (is_signed) {
        std::int16_t s;
        std::memcpy(&s, src + 2 * x, 2);
        v = s;
      } else {
        std::uint16_t u;
        std::memcpy(&u, src + 2 * x, 2);
        v = u;
      }
      const std::uint16_t out = v <= 0 ? 0 : static_cast<std::uint16_t>(std::min(65535.f, std::round(static_cast<float>(v) * k)));
      std::memcpy(dst + 2 * x, &out, 2);
    }
  }
  r.commit();
}

void post_points(Recorder& r, int topic, std::uint64_t t_ns, const float* x, const float* y, const float* z,
                 std::size_t n, const char* frame_id) {
  if (topic < 0) return;
  std::uint8_t* p = r.reserve(topic, sizeof(PointsHead) + n * 12, t_ns);
  if (p == nullptr) return;
  PointsHead h{static_cast<std::uint32_t>(n), {}};
  copy_name(h.frame_id, sizeof h.frame_id, frame_id);
  std::memcpy(p, &h, sizeof h);
  float* d = reinterpret_cast<float*>(p + sizeof h);  // the ring's entries are 16-byte aligned
  for (std::size_t i = 0; i < n; ++i) {
    d[3 * i] = x[i];
    d[3 * i + 1] = y[i];
    d[3 * i + 2] = z[i];
  }
  r.commit();
}

void post_grid(Recorder& r, int topic, std::uint64_t t_ns, const map::StateGrid& states) {
  const map::GridGeometry& g = states.geometry();
  if (topic < 0 || !g.valid()) return;
  const std::size_t cells = g.cell_count();
  std::uint8_t* p = r.reserve(topic, sizeof(GridHead) + cells, t_ns);
  if (p == nullptr) return;
  const GridHead h{g.width, g.height, g.resolution_m, g.origin_x_m, g.origin_y_m, g.origin_yaw_rad};
  std::memcpy(p, &h, sizeof h);
  const map::CellState* c = states.data();
  std::int8_t* d = reinterpret_cast<std::int8_t*>(p + sizeof h);
  for (std::size_t i = 0; i < cells; ++i) {
    d[i] = c[i] == map::CellState::kFree ? 0 : c[i] == map::CellState::kOccupied ? 100 : -1;
  }
  r.commit();
}

std::uint8_t* reserve_poses(Recorder& r, int topic, std::uint64_t t_ns, std::size_t n) {
  if (topic < 0) return nullptr;
  std::uint8_t* p = r.reserve(topic, sizeof(PosesHead) + n * sizeof(Pose2), t_ns);
  if (p == nullptr) return nullptr;
  const PosesHead h{static_cast<std::uint32_t>(n)};
  std::memcpy(p, &h, sizeof h);
  return p + sizeof h;
}

void post_poses(Recorder& r, int topic, std::uint64_t t_ns, const Pose2* poses, std::size_t n) {
  std::uint8_t* p = reserve_poses(r, topic, t_ns, n);
  if (p == nullptr) return;
  if (n != 0) std::memcpy(p, poses, n * sizeof(Pose2));
  r.commit();
}

void post_tf(Recorder& r, int topic, std::uint64_t t_ns, const Pose2& pose, const float camera_xyz[3],
             const float camera_xyzw[4]) {
  TfRaw t{pose, {camera_xyz[0], camera_xyz[1], camera_xyz[2]}, {camera_xyzw[0], camera_xyzw[1], camera_xyzw[2], camera_xyzw[3]}};
  r.post(topic, t_ns, &t, sizeof t);
}

void post_odom(Recorder& r, int topic, std::uint64_t t_ns, const Pose2& pose) { r.post(topic, t_ns, &pose, sizeof pose); }

void post_cmd_vel(Recorder& r, int topic, std::uint64_t t_ns, double v_mps, double omega_radps,
                  const double wheel_turns_s[2]) {
  const CmdVelRaw c{v_mps, omega_radps, {wheel_turns_s[0], wheel_turns_s[1]}};
  r.post(topic, t_ns, &c, sizeof c);
}

void post_can(Recorder& r, int topic, std::uint64_t t_ns, const hal::CanFrame& frame, bool sent) {
  CanRaw c{frame, static_cast<std::uint8_t>(sent ? 1 : 0)};
  r.post(topic, t_ns, &c, sizeof c);
}

void post_log(Recorder& r, int topic, std::uint64_t t_ns, const char* line) {
  r.post(topic, t_ns, line, std::min<std::size_t>(std::strlen(line), 511));
}

void post_replay_cycle(Recorder& r, int topic, std::uint64_t t_ns, const ReplayCycleRaw& c) {
  r.post(topic, t_ns, &c, sizeof c);
}

void post_state(Recorder& r, int topic, std::uint64_t t_ns, const char* from, const char* to, const char* reason) {
  StateRaw s{};
  copy_name(s.from, sizeof s.from, from);
  copy_name(s.to, sizeof s.to, to);
  copy_name(s.reason, sizeof s.reason, reason);
  r.post(topic, t_ns, &s, sizeof s);
}

}  // namespace stereonav::app
