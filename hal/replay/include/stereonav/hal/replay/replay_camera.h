// `replay:<dir>`: a camera that plays back a directory of recorded frames, for tests, benchmarks
// and debugging the pipeline on recorded data. Layouts (docs/cameras.md):
//   <dir>/left_<key>.png + <dir>/right_<key>.png      stereo pairs, paired by <key>, sorted by <key>
//   <dir>/left/<name>.png + <dir>/right/<name>.png    the same, paired by file name
//   <dir>/disparity_<key>.png                         16-bit gray disparity, raw = d * scale, 0 = none
//   optional <dir>/calibration.yaml (or .yml)         reported in CameraInfo::calibration_file
// Files are indexed and their headers checked at open(); each grab reads and decodes one frame into
// scratch allocated at open(), so grab() never allocates.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stereonav/hal/camera.h"
#include "stereonav/hal/clock.h"

namespace stereonav::hal::replay {

// What follows `replay:`: `<dir>[?scale=S&rectified=0|1]`.
struct ReplaySpec {
  std::string dir;
  double disparity_scale = 256.0;  // raw disparity PNG value per pixel of disparity (KITTI's 256)
  bool rectified = false;          // the recorded pairs are already rectified
};
bool parse_replay_spec(const std::string& spec, ReplaySpec* out, std::string* error);

class ReplayCamera final : public StereoCamera {
 public:
  // `clock` and `waiter` must outlive the camera.
  ReplayCamera(ReplaySpec spec, const CameraOptions& options, const Clock& clock, Waiter& waiter);
  // On SteadyClock + SleepWaiter.
  ReplayCamera(ReplaySpec spec, const CameraOptions& options);
  ~ReplayCamera() override;

  bool open(std::string* error) override;
  const CameraInfo& info() const override { return info_; }
  bool start(std::string* error) override;
  void stop() override { started_ = false; }
  // Fixed rate (replay_fps > 0): frame i is due at start() + i / fps; a grab waits for it, or
  // returns kTimeout after `timeout_ns` when it is due later. At the end of the files: kTimeout
  // after waiting `timeout_ns`, or back to the first file with replay_loop. A file that fails to
  // read or decode is kIncomplete (counted, skipped; last_error() says why).
  FrameStatus grab(StereoFrame& frame, std::int64_t timeout_ns) override;
  CameraCounters counters() const override { return counters_; }

  std::size_t frame_count() const { return first_.size(); }
  const char* last_error() const { return last_error_; }

 private:
  bool index(std::string* error);
  bool check_headers(std::string* error);
  const char* load(const std::string& path, const ImageView& out);

  struct Impl;
  ReplaySpec spec_;
  CameraOptions options_;
  std::unique_ptr<SteadyClock> own_clock_;
  std::unique_ptr<SleepWaiter> own_waiter_;
  const Clock* clock_;
  Waiter* waiter_;
  CameraInfo info_;
  std::vector<std::string> first_;   // left or disparity file of each frame
  std::vector<std::string> second_;  // right file of each frame (pairs only)
  std::unique_ptr<Impl> impl_;
  bool opened_ = false;
  bool started_ = false;
  std::size_t next_ = 0;       // index of the next file
  std::uint64_t sequence_ = 0; // frames offered since start()
  std::int64_t start_ns_ = 0;
  CameraCounters counters_;
  const char* last_error_ = nullptr;
};

// make_camera's entry for `replay:` (spec = what follows the scheme).
std::unique_ptr<StereoCamera> make_replay_camera(const std::string& spec, const CameraOptions& options,
                                                 std::string* error);

}  // namespace stereonav::hal::replay
