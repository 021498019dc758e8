// `gige:<name-or-address>[?params]`: GigE Vision cameras through Aravis (aravis-0.8). One camera
// (mono diagnostic source, side-by-side pair, or on-board disparity) or two synchronised cameras
// (left = the name, right = `right=`). Parameters in docs/cameras.md. Aravis types stay in the .cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/hal/camera.h"

namespace stereonav::hal::aravis {

enum class Layout : std::uint8_t {
  kMono,        // one camera, one image (FrameKind::kMono)
  kPair,        // two cameras: left (the name) and right (`right=`)
  kSideBySide,  // one camera, left half | right half of each image
  kDisparity,   // one camera sending 16-bit disparity (Coord3D_C16, Mono16)
};

enum class PairBy : std::uint8_t { kFrameId, kTime };

struct GigeSpec {
  std::string left;            // Aravis device id, IP address or name
  std::string right;           // kPair only
  Layout layout = Layout::kMono;
  std::string pixel;           // GenICam PixelFormat to set (e.g. Mono8); empty = leave as is
  int packet_size = 0;         // GevSCPSPacketSize bytes; 0 = negotiate the largest that passes
  int frame_retention_ms = 0;  // how long Aravis waits for a frame's missing packets; 0 = default
  int width = 0, height = 0;   // region of interest (whole sensor, before a side-by-side split); 0 = as is
  double fps = 0.0;            // AcquisitionFrameRate; 0 = as is
  int buffers = 8;             // stream buffers pushed at start()
  bool resend = true;          // ask the camera to resend lost packets
  bool udp_socket = false;     // socket=udp: a plain UDP socket, not Aravis's packet socket (see cameras.md)
  long socket_buffer = 0;      // receive buffer: 0 Aravis's default, -1 the frame's payload size, else bytes
  double disparity_scale = 16.0;
  PairBy pair_by = PairBy::kFrameId;
  int sync_us = 1000;          // kTime: largest host arrival difference of a pair
};

// Parses what follows `gige:`. False with `error` naming the bad parameter.
bool parse_gige_spec(const std::string& spec, GigeSpec* out, std::string* error);

// A frame's capture stamp on the monotonic clock (the StereoCamera interface's) from Aravis's
// arrival stamp on the realtime clock: now_mono - (now_realtime - arrival). The age is clamped to
// >= 0: after the realtime clock stepped back (NTP, an operator) between arrival and grab, the raw
// difference is negative and the frame would be stamped in the future, i.e. look fresher than any
// real frame. A stepped-forward clock only makes the frame look old (it stops, never drives).
std::int64_t arrival_to_monotonic_ns(std::int64_t arrival_realtime_ns, std::int64_t now_realtime_ns,
                                     std::int64_t now_monotonic_ns);

class AravisCamera final : public StereoCamera {
 public:
  explicit AravisCamera(GigeSpec spec);
  ~AravisCamera() override;
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  bool open(std::string* error) override;
  const CameraInfo& info() const override { return info_; }
  bool start(std::string* error) override;
  void stop() override;
  // Pops the next stream buffer(s). A buffer whose status is not success (missing packets, timeout,
  // size mismatch, aborted) or whose geometry is wrong is counted incomplete and pushed back, never
  // copied. After control loss: kDisconnected, and each later grab tries to reconnect.
  FrameStatus grab(StereoFrame& frame, std::int64_t timeout_ns) override;
  CameraCounters counters() const override;

  // Raises the devices' "control-lost" signal as the heartbeat thread would (tests).
  void simulate_control_lost();
  const std::string& last_error() const { return last_error_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GigeSpec spec_;
  CameraInfo info_;
  std::string last_error_;
};

std::unique_ptr<StereoCamera> make_gige_camera(const std::string& spec, const CameraOptions& options,
                                               std::string* error);

}  // namespace stereonav::hal::aravis
