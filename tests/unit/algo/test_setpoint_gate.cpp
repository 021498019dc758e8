// SetpointGate: every safety rule of issue 5, each its own test on explicit (injected) times, and
// the setpoint invariant (finite, |v| <= v_max, |dv| <= a_max*dt unless a stop) checked on every
// output of every test through GateRig::step().
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stereonav/algo/control/setpoint_gate.h"
#include "stereonav/hal/alloc_guard.h"

namespace stereonav::control {
namespace {

constexpr std::int64_t kMs = 1000000;
constexpr std::int64_t kPeriod = 20 * kMs;  // 50 Hz control

GateConfig cfg() {
  GateConfig c;
  c.max_frame_age_ms = 200.0;
  c.fresh_frames_to_resume = 3;
  c.v_max_mps = 0.5;
  c.omega_max_radps = 1.0;
  c.a_max_mps2 = 1.0;
  c.alpha_max_radps2 = 2.0;
  return c;
}

// Drives a gate cycle by cycle with a camera at 50 Hz (a new frame each cycle, captured `latency`
// before now) unless told otherwise; checks the invariant on every output.
struct GateRig {
  explicit GateRig(const GateConfig& c = cfg()) : gate(c) {}
  GateOutput step(std::int64_t dt_ns = kPeriod) {
    now += dt_ns;
    in.now_ns = now;
    if (camera_running) {
      in.have_frame = true;
      in.frame_stamp_ns = now - latency;
      ++in.frame_seq;
    }
    const GateOutput out = gate.update(in);
    const char* broken = check_setpoint_invariant(gate.config(), prev, out, have_prev ? dt_ns * 1e-9 : 0.0);
    EXPECT_EQ(broken, nullptr) << broken << " at t=" << now / kMs << " ms";
    prev = out.cmd;
    have_prev = true;
    return out;
  }
  // Everything confirmed and a request of v = 0.4, w = 0.2.
  void all_good() {
    in.map_ok = true;
    in.drive = DriveStatus::kReady;
    in.bus_ok = true;
    in.estop_asserted = false;
    in.request = {0.4, 0.2};
    camera_running = true;
  }
  // Runs until moving at the requested speed; returns cycles taken.
  int run_until_moving(int max_cycles = 200) {
    for (int i = 1; i <= max_cycles; ++i) {
      const GateOutput o = step();
      if (o.reason == StopReason::kNone && o.cmd.v_mps == in.request.v_mps) return i;
    }
    return -1;
  }

  SetpointGate gate;
  GateInputs in;
  std::int64_t now = 0;
  std::int64_t latency = 30 * kMs;
  bool camera_running = false;
  Twist2d prev{};
  bool have_prev = false;
};

TEST(SetpointGate, StartsStoppedUntilCameraMapAndDriveAreConfirmed) {
  GateRig r;
  r.in.estop_asserted = false;
  r.in.bus_ok = true;
  r.in.request = {0.4, 0.0};
  // Nothing confirmed.
  EXPECT_EQ(r.step().reason, StopReason::kDriveNotReady);
  // Drive ready, camera and map not.
  r.in.drive = DriveStatus::kReady;
  EXPECT_EQ(r.step().reason, StopReason::kNoFrame);
  // Camera running: N fresh frames needed first.
  r.camera_running = true;
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);
  EXPECT_EQ(r.step().reason, StopReason::kMapNotReady);  // 3rd fresh frame; map still missing
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.step().cmd.v_mps, 0.0);
  EXPECT_FALSE(r.gate.started());
  r.in.map_ok = true;
  const GateOutput o = r.step();
  EXPECT_EQ(o.reason, StopReason::kNone);
  EXPECT_GT(o.cmd.v_mps, 0.0);
  EXPECT_TRUE(r.gate.started());
}

TEST(SetpointGate, FirstCycleWithEverythingConfirmedIsZero) {
  GateRig r;
  r.all_good();
  const GateOutput first = r.step();
  EXPECT_EQ(first.cmd.v_mps, 0.0);
  EXPECT_GT(r.run_until_moving(), 0);
}

TEST(SetpointGate, StaleFrameGivesZeroWithinOneControlPeriod) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  // The camera stops: the last frame was captured at now - 30 ms.
  r.camera_running = false;
  const std::int64_t last_capture = r.in.frame_stamp_ns;
  // Cycles go on every 20 ms; the first cycle at which the frame is older than 200 ms is zero.
  for (;;) {
    const GateOutput o = r.step();
    const std::int64_t age = r.now - last_capture;
    if (age > 200 * kMs) {
      EXPECT_EQ(o.reason, StopReason::kFrameStale);
      EXPECT_EQ(o.cmd.v_mps, 0.0);
      EXPECT_EQ(o.cmd.omega_radps, 0.0);
      EXPECT_LE(age, 200 * kMs + kPeriod);  // within one control period of going stale
      break;
    }
    EXPECT_EQ(o.reason, StopReason::kNone) << "age " << age / kMs << " ms";
  }
}

TEST(SetpointGate, StaleAtExactlyTheLimitPlusOneNanosecond) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.camera_running = false;
  r.in.frame_stamp_ns = r.now;  // a frame captured right now
  ++r.in.frame_seq;
  EXPECT_EQ(r.step(200 * kMs).reason, StopReason::kNone);  // age == 200 ms: still fresh
  EXPECT_EQ(r.step(1).reason, StopReason::kFrameStale);    // 200 ms + 1 ns
}

TEST(SetpointGate, ResumesOnlyAfterNFreshFrames) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.camera_running = false;
  for (int i = 0; i < 20; ++i) r.step();
  ASSERT_EQ(r.step().reason, StopReason::kFrameStale);
  r.camera_running = true;
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);  // 1
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);  // 2
  const GateOutput o = r.step();                              // 3
  EXPECT_EQ(o.reason, StopReason::kNone);
  EXPECT_NEAR(o.cmd.v_mps, 1.0 * 0.020, 1e-12);  // ramps up again from zero
}

// The clock fell behind the camera's (found by `stereonav soak`): a frame grabbed stamped in the
// future (not processed) stops the robot, and the frame processed before it is not trusted again
// even when this clock catches up with its stamp.
TEST(SetpointGate, AFrameFromTheFutureMakesTheOlderFramesUntrusted) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.camera_running = false;
  r.in.future_frame_grabbed = true;
  EXPECT_EQ(r.step().reason, StopReason::kFrameFromFuture);
  r.in.future_frame_grabbed = false;
  r.in.frame_stamp_ns = r.now + 100 * kMs;  // the old frame's stamp looks young for a while now
  for (int i = 0; i < 10; ++i) {
    const GateOutput o = r.step();
    EXPECT_NE(o.reason, StopReason::kNone);
    EXPECT_EQ(o.cmd.v_mps, 0.0);
  }
  r.camera_running = true;
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);
  EXPECT_EQ(r.step().reason, StopReason::kNone);
}

TEST(SetpointGate, LateFramesWithOldStampsAreNotLiveness) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  // Frames keep arriving (new sequence numbers) but were captured 300 ms ago: not fresh.
  r.latency = 300 * kMs;
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.step().reason, StopReason::kFrameStale);
}

TEST(SetpointGate, RepeatedFrameDoesNotCountAsFresh) {
  GateRig r;
  r.all_good();
  r.camera_running = false;
  r.in.have_frame = true;
  r.in.frame_seq = 7;
  for (int i = 0; i < 10; ++i) {
    r.in.frame_stamp_ns = r.now + kPeriod;  // fresh stamp, same frame number
    EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);
  }
}

TEST(SetpointGate, FrameStampedInTheFutureIsNotFresh) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  // New frames keep coming, but stamped 50 ms ahead of the loop's clock (e.g. a realtime clock
  // stepped back under a conversion): a negative age is no evidence of liveness.
  r.latency = -50 * kMs;
  for (int i = 0; i < 10; ++i) {
    const GateOutput o = r.step();
    EXPECT_EQ(o.reason, StopReason::kFrameFromFuture) << "cycle " << i;
    EXPECT_EQ(o.cmd.v_mps, 0.0);
    EXPECT_EQ(o.cmd.omega_radps, 0.0);
  }
  // Honest stamps again: N fresh frames before motion, as after any stale period.
  r.latency = 30 * kMs;
  EXPECT_EQ(r.step().reason, StopReason::kCollectingFrames);
}

TEST(SetpointGate, FutureStampWithinTheToleranceIsFresh) {
  GateRig r;
  r.all_good();
  // Camera and loop clocks read a few microseconds apart: not a fault.
  r.latency = -static_cast<std::int64_t>(kFutureStampToleranceMsDefault * 1e6);
  ASSERT_GT(r.run_until_moving(), 0);
  r.latency -= 1;  // one nanosecond beyond the tolerance
  EXPECT_EQ(r.step().reason, StopReason::kFrameFromFuture);
}

TEST(SetpointGate, LatchedAtStartNeedsAReleaseSeenAndARearm) {
  // A start after an unclean exit (or with a persisted latch) begins latched.
  GateRig r;
  r.gate.latch_estop();
  EXPECT_TRUE(r.gate.estop_latched());
  EXPECT_FALSE(r.gate.rearm());  // no update has seen the e-stop released yet
  r.all_good();
  for (int i = 0; i < 10; ++i) EXPECT_EQ(r.step().reason, StopReason::kEstopLatched);
  EXPECT_TRUE(r.gate.rearm());
  EXPECT_GT(r.run_until_moving(), 0);
}

TEST(SetpointGate, DriveLostOrFaultStopsAndRestartsFromZero) {
  for (DriveStatus bad : {DriveStatus::kLost, DriveStatus::kFault, DriveStatus::kNotReady}) {
    GateRig r;
    r.all_good();
    ASSERT_GT(r.run_until_moving(), 0);
    r.in.drive = bad;
    const GateOutput o = r.step();
    EXPECT_EQ(o.cmd.v_mps, 0.0);
    EXPECT_EQ(o.reason, bad == DriveStatus::kLost    ? StopReason::kDriveLost
                        : bad == DriveStatus::kFault ? StopReason::kDriveFault
                                                     : StopReason::kDriveNotReady);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(r.step().cmd.v_mps, 0.0);
    r.in.drive = DriveStatus::kReady;
    const GateOutput back = r.step();
    EXPECT_EQ(back.reason, StopReason::kRecovering);
    EXPECT_EQ(back.cmd.v_mps, 0.0);
    const GateOutput next = r.step();
    EXPECT_EQ(next.reason, StopReason::kNone);
    EXPECT_NEAR(next.cmd.v_mps, 0.020, 1e-12);  // from zero at a_max
  }
}

TEST(SetpointGate, BusOffStopsAndTheFirstSetpointAfterRecoveryIsZero) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.bus_ok = false;
  const GateOutput o = r.step();
  EXPECT_EQ(o.reason, StopReason::kBusOff);
  EXPECT_EQ(o.cmd.v_mps, 0.0);
  r.step();
  r.in.bus_ok = true;
  const GateOutput first = r.step();
  EXPECT_EQ(first.reason, StopReason::kRecovering);
  EXPECT_EQ(first.cmd.v_mps, 0.0);
  EXPECT_EQ(first.cmd.omega_radps, 0.0);
  // Nothing stale: the ramp starts from zero, not from the speed before the bus-off.
  const GateOutput second = r.step();
  EXPECT_NEAR(second.cmd.v_mps, 0.020, 1e-12);
  EXPECT_NEAR(second.cmd.omega_radps, 0.040, 1e-12);
}

TEST(SetpointGate, EstopGivesZeroInTheSameCycle) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.estop_asserted = true;
  const GateOutput o = r.step(1);  // even 1 ns after the last cycle
  EXPECT_EQ(o.reason, StopReason::kEstop);
  EXPECT_EQ(o.cmd.v_mps, 0.0);
  EXPECT_EQ(o.cmd.omega_radps, 0.0);
}

TEST(SetpointGate, EstopIsLatchedUntilReleasedAndRearmed) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.estop_asserted = true;
  r.step();
  // Re-arm while still pressed: refused.
  EXPECT_FALSE(r.gate.rearm());
  EXPECT_EQ(r.step().reason, StopReason::kEstop);
  // Released: still latched, still zero.
  r.in.estop_asserted = false;
  for (int i = 0; i < 10; ++i) {
    const GateOutput o = r.step();
    EXPECT_EQ(o.reason, StopReason::kEstopLatched);
    EXPECT_EQ(o.cmd.v_mps, 0.0);
  }
  EXPECT_TRUE(r.gate.estop_latched());
  // Released AND re-armed: moves again, from zero.
  EXPECT_TRUE(r.gate.rearm());
  const GateOutput o = r.step();
  EXPECT_EQ(o.reason, StopReason::kNone);
  EXPECT_NEAR(o.cmd.v_mps, 0.020, 1e-12);
}

TEST(SetpointGate, RearmBeforeReleaseDoesNotCountAfterRelease) {
  GateRig r;
  r.all_good();
  r.in.estop_asserted = true;
  r.step();
  EXPECT_FALSE(r.gate.rearm());
  r.in.estop_asserted = false;
  EXPECT_EQ(r.step().reason, StopReason::kEstopLatched);  // the early rearm() did not stick
  // Pressed again after a release: the release must be seen again before rearm() works.
  r.in.estop_asserted = true;
  r.step();
  EXPECT_FALSE(r.gate.rearm());
}

TEST(SetpointGate, SpeedsAreClippedToTheLimits) {
  GateRig r;
  r.all_good();
  r.in.request = {5.0, -7.0};
  for (int i = 0; i < 200; ++i) r.step();
  EXPECT_DOUBLE_EQ(r.prev.v_mps, 0.5);
  EXPECT_DOUBLE_EQ(r.prev.omega_radps, -1.0);
}

TEST(SetpointGate, ChangesAreRateLimitedByElapsedTime) {
  GateRig r;
  r.all_good();
  r.in.request = {0.5, 0.0};
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.request = {-0.5, 0.0};
  const GateOutput o = r.step(10 * kMs);  // a short cycle: half the change
  EXPECT_NEAR(o.cmd.v_mps, 0.5 - 0.010, 1e-12);
  EXPECT_TRUE(o.limited);
}

TEST(SetpointGate, LongGapIsCappedForTheRateLimit) {
  GateConfig c = cfg();
  c.max_frame_age_ms = 10000.0;  // keep frames fresh across the gap
  GateRig r(c);
  r.all_good();
  r.in.request = {0.0, 0.0};
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.request = {0.5, 0.0};
  r.latency = 0;
  const GateOutput o = r.step(2000 * kMs);
  EXPECT_NEAR(o.cmd.v_mps, 1.0 * 0.100, 1e-12);  // a_max * max_dt (100 ms), not * 2 s
}

TEST(SetpointGate, NonFiniteRequestIsZero) {
  GateRig r;
  r.all_good();
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.request = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  const GateOutput o = r.step();
  EXPECT_EQ(o.reason, StopReason::kInvalidRequest);
  EXPECT_EQ(o.cmd.v_mps, 0.0);
  r.in.request = {0.1, std::numeric_limits<double>::infinity()};
  EXPECT_EQ(r.step().reason, StopReason::kInvalidRequest);
}

TEST(SetpointGate, TimeGoingBackwardsDoesNotAllowAJump) {
  GateRig r;
  r.all_good();
  r.in.request = {0.0, 0.0};
  ASSERT_GT(r.run_until_moving(), 0);
  r.in.request = {0.5, 0.0};
  r.in.now_ns = r.now - 50 * kMs;
  r.in.frame_stamp_ns = r.in.now_ns;
  ++r.in.frame_seq;
  const GateOutput o = r.gate.update(r.in);
  EXPECT_EQ(o.cmd.v_mps, 0.0);  // dt treated as 0
}

TEST(SetpointGateInvariant, FlagsEachViolation) {
  const GateConfig c = cfg();
  GateOutput o;
  o.reason = StopReason::kNone;
  o.cmd = {0.6, 0.0};
  EXPECT_STREQ(check_setpoint_invariant(c, {0.6, 0.0}, o, 0.02), "|v| > v_max");
  o.cmd = {0.0, 1.5};
  EXPECT_STREQ(check_setpoint_invariant(c, {0.0, 1.5}, o, 0.02), "|omega| > omega_max");
  o.cmd = {0.1, 0.0};
  EXPECT_STREQ(check_setpoint_invariant(c, {0.0, 0.0}, o, 0.02), "|dv| > a_max*dt");
  o.cmd = {std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_STREQ(check_setpoint_invariant(c, {0.0, 0.0}, o, 0.02), "setpoint not finite");
  o.reason = StopReason::kEstop;
  o.cmd = {0.1, 0.0};
  EXPECT_STREQ(check_setpoint_invariant(c, {0.1, 0.0}, o, 0.02), "stopped (reason set) but setpoint not zero");
  o.cmd = {0.0, 0.0};
  EXPECT_EQ(check_setpoint_invariant(c, {0.5, 1.0}, o, 0.02), nullptr);  // a stop is exempt
}

TEST(SetpointGate, UpdateDoesNotAllocate) {
  GateRig r;
  r.all_good();
  hal::alloc_guard::Scope scope;
  for (int i = 0; i < 1000; ++i) {
    r.in.estop_asserted = (i % 100) == 50;
    r.step();
    if ((i % 100) == 60) r.gate.rearm();
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(SetpointGate, ValidateRejectsNonsense) {
  EXPECT_FALSE(validate(cfg()));
  GateConfig c = cfg();
  c.fresh_frames_to_resume = 0;
  EXPECT_STREQ(validate(c).field, "fresh_frames_to_resume");
  c = cfg();
  c.a_max_mps2 = -1.0;
  EXPECT_STREQ(validate(c).field, "a_max_mps2");
  c = cfg();
  c.future_stamp_tolerance_ms = -1.0;
  EXPECT_STREQ(validate(c).field, "future_stamp_tolerance_ms");
  c.future_stamp_tolerance_ms = 0.0;  // exact clocks: allowed
  EXPECT_FALSE(validate(c));
}

}  // namespace
}  // namespace stereonav::control
