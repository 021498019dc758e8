// The run's recorded topics (issue 19; docs/recording.md): their Foxglove schemas (JSON Schema, the
// fields of Foxglove's own message schemas, foxglove.dev/docs/visualization/message-schemas),
// the raw form the loop posts to the Recorder (no allocation: copies into the ring) and the JSON
// encoders the writer thread runs. Message encoding `json`; byte arrays in base64, as Foxglove's
// JSON encoding of its schemas has them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "out/recorder.h"
#include "stereonav/algo/common/pose2.h"
#include "stereonav/algo/map/grid.h"
#include "stereonav/hal/can_bus.h"

namespace stereonav::app {

struct RecordTopics {
  int left = -1, right = -1, disparity = -1;  // foxglove.RawImage
  int disparity_raw = -1;  // foxglove.RawImage: a disparity camera's own values when its scale is not 16 (replay)
  int obstacles = -1, floor = -1;             // foxglove.PointCloud (robot frame: base_link)
  int map = -1;                               // foxglove.Grid (the occupancy as in the ROS map)
  int plan_global = -1, plan_local = -1;      // foxglove.PosesInFrame (map frame)
  int tf = -1;                                // foxglove.FrameTransforms: map -> odom -> base_link -> camera
  int odom = -1;                              // foxglove.PoseInFrame (map frame)
  int cmd_vel = -1;                           // stereonav.CmdVel: one per setpoint sent
  int state = -1;                             // stereonav.StateChange
  int can = -1;                               // stereonav.CanFrame: every frame sent and received
  int log = -1;                               // foxglove.Log: the run's log lines
  int replay = -1;                            // stereonav.ReplayCycle: one per cycle, what replay feeds back
};

// What one cycle took from outside the loop (the inputs `stereonav replay` gives back; camera
// pixels and CAN frames are on their own topics). Floats are recorded so that they read back exact.
struct ReplayEvent {
  std::uint8_t kind = 0;  // 1 goal (x, y), 2 re-arm, 3 cancel: in the order the loop took them
  float x_m = 0.f, y_m = 0.f;
};
struct ReplayCycleRaw {
  std::uint64_t cycle = 0;            // from 1; a gap in the recording means dropped inputs
  std::int64_t now_ns = 0;            // the cycle's time on the loop clock
  std::uint8_t frame_status = 0;      // hal::FrameStatus of the cycle's grab
  std::int64_t frame_stamp_ns = 0;    // ok: the frame's capture time and sequence
  std::uint64_t frame_sequence = 0;
  std::uint8_t has_pose = 0;          // the board's pose source (sim: the simulator's), when it has one
  Pose2 pose;
  float v_mps = 0.f, omega_radps = 0.f;
  std::uint8_t has_estop = 0, estop_read = 0, estop_asserted = 0;
  std::uint8_t has_bus = 0, bus_state = 0;  // hal::CanBusState
  std::uint8_t events = 0;
  std::uint8_t events_lost = 0;  // more than 4 in the cycle: the recording cannot be replayed
  ReplayEvent event[4];
  std::uint8_t worker_result = 0;  // perception worker: the frame it finished was taken in this cycle (integrated or failed)
};


// Init: every topic above on `r`. False when one could not be added (r.error()).
bool add_run_topics(Recorder& r, RecordTopics* t);

// The loop's side: each copies what it is given into the ring (or counts a drop).
// Mono8 pixels (`stride` bytes between rows).
void post_mono8(Recorder& r, int topic, std::uint64_t t_ns, const std::uint8_t* pixels, int width, int height,
                std::size_t stride, const char* frame_id);
// A disparity image as 16UC1 in 1/16 px (values <= 0: no match, recorded as 0); `scale` = units
// per pixel of the source (16 for the matchers' CV_16S, the camera's for Disparity16 frames).
void post_disparity16(Recorder& r, int topic, std::uint64_t t_ns, const void* pixels, bool is_signed, float scale,
                      int width, int height, std::size_t stride_bytes, const char* frame_id);
void post_points(Recorder& r, int topic, std::uint64_t t_ns, const float* x, const float* y, const float* z,
                 std::size_t n, const char* frame_id);
void post_grid(Recorder& r, int topic, std::uint64_t t_ns, const map::StateGrid& states);
// Poses in the map frame: x, y, yaw for each; pose(i) gives the i-th of n (written straight into
// the ring: a planner's path or band needs no copy of its own).
void post_poses(Recorder& r, int topic, std::uint64_t t_ns, const Pose2* poses, std::size_t n);
std::uint8_t* reserve_poses(Recorder& r, int topic, std::uint64_t t_ns, std::size_t n);  // null: dropped
template <typename PoseAt>
void post_poses_by(Recorder& r, int topic, std::uint64_t t_ns, std::size_t n, PoseAt pose) {
  std::uint8_t* p = reserve_poses(r, topic, t_ns, n);
  if (p == nullptr) return;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose2 q = pose(i);
    __builtin_memcpy(p + i * sizeof(Pose2), &q, sizeof q);
  }
  r.commit();
}
// The transforms of one instant: map -> odom (identity: the pose is the map-frame one), odom ->
// base_link (`pose`), base_link -> camera (translation, rotation quaternion x y z w).
void post_tf(Recorder& r, int topic, std::uint64_t t_ns, const Pose2& pose, const float camera_xyz[3],
             const float camera_xyzw[4]);
void post_odom(Recorder& r, int topic, std::uint64_t t_ns, const Pose2& pose);
void post_cmd_vel(Recorder& r, int topic, std::uint64_t t_ns, double v_mps, double omega_radps,
                  const double wheel_turns_s[2]);
void post_state(Recorder& r, int topic, std::uint64_t t_ns, const char* from, const char* to, const char* reason);
void post_can(Recorder& r, int topic, std::uint64_t t_ns, const hal::CanFrame& frame, bool sent);
void post_log(Recorder& r, int topic, std::uint64_t t_ns, const char* line);
void post_replay_cycle(Recorder& r, int topic, std::uint64_t t_ns, const ReplayCycleRaw& c);  // level INFO, name "stereonav"

}  // namespace stereonav::app
