// The safety gate between the planner's twist and the motor drive. Pure logic on injected time
// (nanoseconds passed in), called once per control cycle. When in doubt, zero.
//
// Rules (each has its own test in tests/unit/algo/test_setpoint_gate.cpp):
// 1. Start stopped: zero until camera (N fresh frames), map and drive are all confirmed.
// 2. Frame age: the newest camera frame's CAPTURE stamp older than max_frame_age_ms -> zero in this
//    cycle (so within one control period); motion resumes only after N fresh frames (distinct
//    sequence numbers, each fresh when seen). A frame that arrives late (old stamp) is not fresh.
//    A frame stamped in the future by more than future_stamp_tolerance_ms is not fresh either (a
//    negative age proves nothing: a clock conversion went wrong); it stops like a stale one.
// 3. Drive not ready / lost / fault -> zero; after it is ready again, the first output is zero and
//    the speed ramps up from zero.
// 4. Bus-off / bus down -> zero; the first setpoint after recovery is zero and the ramp restarts
//    from zero (no earlier setpoint is resumed).
// 5. E-stop asserted (or unreadable) -> zero in the same cycle; latched until the e-stop is
//    released AND rearm() is called after the release. latch_estop() sets the latch without a
//    press (a start after an unclean exit, or a latch persisted across a restart).
// 6. Limits: |v| <= v_max, |w| <= omega_max, |dv| <= a_max * dt, |dw| <= alpha_max * dt, finite.
//    A stop (output exactly zero with a stop reason) is exempt from the rate limit: the stop rules
//    above require zero at once; the controller's own ramp (ODrive vel_ramp_rate / the drive's
//    profile deceleration) brakes the wheels. check_setpoint_invariant() checks exactly this.
#pragma once

#include <cstdint>

#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/control/diff_drive_kinematics.h"
#include "stereonav/algo/fixed/status.h"

namespace stereonav::control {

// Camera and loop clocks are read at slightly different moments (and a conversion between clocks
// rounds): a stamp up to this far ahead of `now` is taken as "now". Beyond it: not fresh.
constexpr double kFutureStampToleranceMsDefault = 5.0;

struct GateConfig {
  double max_frame_age_ms = 200.0;
  double future_stamp_tolerance_ms = kFutureStampToleranceMsDefault;  // >= 0
  int fresh_frames_to_resume = 3;
  double v_max_mps = 0.5;
  double omega_max_radps = 1.0;
  double a_max_mps2 = 0.5;
  double alpha_max_radps2 = 1.0;
  double max_dt_ms = 100.0;  // a longer gap between cycles rate-limits as if it were this long
};
ConfigError validate(const GateConfig& c);

// The drive as the gate sees it (the app maps hal::DriveState onto this; algo never includes hal).
enum class DriveStatus : std::uint8_t { kNotReady, kReady, kLost, kFault };

struct GateInputs {
  std::int64_t now_ns = 0;
  bool have_frame = false;            // a camera frame has ever been processed
  std::int64_t frame_stamp_ns = 0;    // capture time of the newest processed frame
  std::uint64_t frame_seq = 0;        // its sequence number (changes with every new frame)
  // A frame grabbed this cycle was stamped beyond the future tolerance (and not processed): this
  // clock is behind the camera's, so the processed frames' ages are not to be believed either.
  bool future_frame_grabbed = false;
  bool map_ok = false;                // the map / localisation is usable
  DriveStatus drive = DriveStatus::kNotReady;
  bool bus_ok = false;                // CAN bus active (not bus-off / down)
  bool estop_asserted = true;         // e-stop pressed, or its line unreadable
  Twist2d request{};                // the planner's wish for this cycle
};

enum class StopReason : std::uint8_t {
  kNone,              // moving (or asked for zero): the output is the limited request
  kStarting,          // not yet confirmed: camera, map and drive
  kNoFrame,
  kFrameStale,
  kFrameFromFuture,   // the newest frame is stamped ahead of now by more than the tolerance
  kCollectingFrames,  // fresh frames seen, fewer than fresh_frames_to_resume
  kMapNotReady,
  kDriveNotReady,
  kDriveLost,
  kDriveFault,
  kBusOff,
  kRecovering,        // first cycle after the drive or the bus came back: zero
  kEstop,             // asserted now
  kEstopLatched,      // released, waiting for rearm()
  kInvalidRequest,    // non-finite planner output
};
const char* to_string(StopReason r);

struct GateOutput {
  Twist2d cmd{};                       // what to send (zero when stopped)
  StopReason reason = StopReason::kStarting;
  bool limited = false;                  // v/w clipped or rate-limited this cycle
};

class SetpointGate {
 public:
  explicit SetpointGate(const GateConfig& c) : c_(c) {}
  GateOutput update(const GateInputs& in);
  // Explicit re-arm after an e-stop: accepted only when the last update saw the e-stop released.
  // Returns true when the latch was cleared.
  bool rearm();
  // Latches as if the e-stop had been pressed (start after an unclean exit / a persisted latch);
  // rearm() clears it once an update has seen the e-stop released.
  void latch_estop() {
    estop_latched_ = true;
    estop_seen_released_ = false;
  }
  bool estop_latched() const { return estop_latched_; }
  // True once every input was confirmed and a (limited) request passed.
  bool started() const { return started_; }
  const Twist2d& last_output() const { return last_; }
  const GateConfig& config() const { return c_; }

 private:
  GateConfig c_;
  Twist2d last_{};
  std::int64_t last_ns_ = 0;
  bool have_last_ns_ = false;
  bool started_ = false;          // all inputs confirmed once
  bool estop_latched_ = false;
  bool estop_seen_released_ = false;
  bool was_blocked_ = true;       // drive/bus was not OK in the previous cycle
  int fresh_count_ = 0;
  // The newest processed frame at a future_frame_grabbed: never fresh again (its stamp would look
  // young once this clock caught up with it).
  bool distrust_ = false;
  std::uint64_t distrust_seq_ = 0;
  bool have_seq_ = false;
  std::uint64_t last_seq_ = 0;
};

// The invariant every test checks on every output: finite, within v_max / omega_max, and either a
// stop (exactly zero with a stop reason) or within a_max*dt / alpha_max*dt of `prev`.
// dt_s is the time since the previous output. Returns nullptr when it holds, else what broke.
const char* check_setpoint_invariant(const GateConfig& c, const Twist2d& prev, const GateOutput& out,
                                     double dt_s);

}  // namespace stereonav::control
