// hil-odrive-drive: the drive side of the HIL ODrive scenarios. OdriveDrive on a SocketCanBus,
// behind the real SetpointGate and DiffDriveKinematics, drives a fixed body-velocity profile at a
// fixed control rate (camera and map stand in as always fresh). Prints PASS/FAIL lines for what it
// can judge itself and the wheel limits the candump checker must apply ("limits: ...").
//   hil-odrive-drive --can IFACE [--nodes 0,1] [--rate-hz 50] [--duration-s 5] [--expect-loss]
// Policy of this program (not of the driver): a drive in kFault is started again after 1 s.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "stereonav/algo/control/diff_drive_kinematics.h"
#include "stereonav/algo/control/setpoint_gate.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/motor/odrive_drive.h"
#include "stereonav/hal/socketcan/socketcan_bus.h"

namespace {

namespace ctl = stereonav::control;
namespace hal = stereonav::hal;

int failures = 0;
void check(bool ok, const char* name, const char* why = "") {
  std::printf("%s %s%s%s\n", ok ? "PASS" : "FAIL", name, ok ? "" : ": ", ok ? "" : why);
  std::fflush(stdout);
  if (!ok) ++failures;
}

// The fixed profile, by seconds since start: straight, left arc, right arc, stop.
stereonav::Twist2d profile(double t) {
  if (t < 1.5) return {0.3, 0.0};
  if (t < 3.0) return {0.4, 0.6};
  if (t < 4.0) return {0.4, -0.6};
  return {0.0, 0.0};
}

ctl::DriveStatus gate_view(hal::DriveState s) {
  switch (s) {
    case hal::DriveState::kReady: return ctl::DriveStatus::kReady;
    case hal::DriveState::kLost: return ctl::DriveStatus::kLost;
    case hal::DriveState::kFault: return ctl::DriveStatus::kFault;
    default: return ctl::DriveStatus::kNotReady;
  }
}

bool bus_ok(hal::CanBusState s) { return s != hal::CanBusState::kBusOff && s != hal::CanBusState::kDown; }

int usage(const char* why) {
  std::fprintf(stderr,
               "hil-odrive-drive: %s\nusage: hil-odrive-drive --can IFACE [--nodes 0,1] [--rate-hz 50] "
               "[--duration-s 5] [--expect-loss]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const char* iface = nullptr;
  hal::OdriveConfig ocfg;
  double rate_hz = 50.0, duration_s = 5.0;
  bool expect_loss = false;
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--can") == 0 && has_value) {
      iface = argv[++i];
    } else if (std::strcmp(argv[i], "--nodes") == 0 && has_value) {
      unsigned a = 0, b = 0;
      if (std::sscanf(argv[++i], "%u,%u", &a, &b) != 2) return usage("--nodes A,B");
      ocfg.node_id[0] = static_cast<std::uint8_t>(a);
      ocfg.node_id[1] = static_cast<std::uint8_t>(b);
    } else if (std::strcmp(argv[i], "--rate-hz") == 0 && has_value) {
      rate_hz = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--duration-s") == 0 && has_value) {
      duration_s = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--expect-loss") == 0) {
      expect_loss = true;
    } else {
      return usage("unknown or incomplete option");
    }
  }
  if (iface == nullptr) return usage("--can IFACE is required");
  if (!(rate_hz >= 1.0 && rate_hz <= 1000.0)) return usage("--rate-hz: 1..1000");
  if (const char* bad = hal::validate(ocfg)) return usage(bad);

  hal::SteadyClock clock;
  hal::SleepWaiter waiter;  // to absolute deadlines on the clock above
  hal::SocketCanBus bus(clock);
  if (!bus.open(iface)) {
    std::fprintf(stderr, "hil-odrive-drive: %s\n", bus.error());
    return 1;
  }
  hal::OdriveDrive drive(bus, ocfg);
  ctl::GateConfig gcfg;
  ctl::SetpointGate gate(gcfg);
  ctl::DiffDriveConfig kcfg;
  ctl::DiffDriveKinematics kin(kcfg);

  // Axis-side limits implied by the gate's body limits (the candump checker applies these).
  const double per_mps = kcfg.gear_ratio / (2.0 * M_PI * kcfg.wheel_radius_m);
  const double half_track = kcfg.track_width_m / 2.0;
  const double axis_vmax = std::fmin(kcfg.max_axis_turns_s, (gcfg.v_max_mps + gcfg.omega_max_radps * half_track) * per_mps);
  const double axis_accel = (gcfg.a_max_mps2 + gcfg.alpha_max_radps2 * half_track) * per_mps;
  std::printf("limits: axis_vmax=%.6f axis_accel=%.6f rate_hz=%.1f heartbeat_timeout_ms=%lld max_dt_ms=%.0f\n",
              axis_vmax, axis_accel, rate_hz, static_cast<long long>(ocfg.heartbeat_timeout_ms), gcfg.max_dt_ms);

  const std::int64_t period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  const std::int64_t t0 = clock.now_ns();
  drive.start(t0);
  hal::DriveState last_state = drive.state();
  bool was_ready = false, was_lost = false, invariant_ok = true, sent_while_lost = false;
  std::int64_t fault_since = -1;
  std::uint64_t seq = 0;
  stereonav::Twist2d prev{};
  std::int64_t prev_ns = t0;
  std::int64_t next = t0;
  while (true) {
    const std::int64_t now = clock.now_ns();
    const double t = static_cast<double>(now - t0) * 1e-9;
    if (t > duration_s) break;
    drive.poll(now);
    const hal::DriveState s = drive.state();
    if (s != last_state) {
      std::printf("drive: t=%.3f %s -> %s %s\n", t, hal::to_string(last_state), hal::to_string(s), drive.fault_reason());
      std::fflush(stdout);
      last_state = s;
    }
    was_ready = was_ready || s == hal::DriveState::kReady;
    if (s == hal::DriveState::kLost) was_lost = true;
    if (s == hal::DriveState::kFault) {
      if (fault_since < 0) fault_since = now;
      if (now - fault_since > 1'000'000'000) {
        drive.start(now);
        fault_since = -1;
      }
    } else {
      fault_since = -1;
    }

    ctl::GateInputs in;
    in.now_ns = now;
    in.have_frame = true;
    in.frame_stamp_ns = now;
    in.frame_seq = ++seq;
    in.map_ok = true;
    in.drive = gate_view(s);
    in.bus_ok = bus_ok(bus.state());
    in.estop_asserted = false;
    in.request = profile(t);
    const ctl::GateOutput out = gate.update(in);
    if (const char* broken = ctl::check_setpoint_invariant(gcfg, prev, out, static_cast<double>(now - prev_ns) * 1e-9)) {
      if (invariant_ok) std::printf("FAIL setpoint_invariant: t=%.3f %s\n", t, broken);
      invariant_ok = false;
    }
    prev = out.cmd;
    prev_ns = now;
    double axis[2];
    kin.to_axis(out.cmd, axis);
    const std::uint64_t sent_before = drive.counters().setpoints_sent;
    drive.command(axis, now);
    // While lost the driver may (and should) send zero and idle to every axis; never motion. The
    // candump checker judges the frames themselves (--silence-ms).
    if (was_lost && s != hal::DriveState::kReady && drive.counters().setpoints_sent != sent_before &&
        (axis[0] != 0.0 || axis[1] != 0.0))
      sent_while_lost = true;

    next += period_ns;
    if (next < now) next = now + period_ns;  // fell behind (TCG): no catch-up burst
    waiter.wait_until_ns(next);
  }
  drive.stop(clock.now_ns());
  const auto dc = drive.counters();
  const auto bc = bus.counters();
  std::printf("drive: final %s '%s' setpoints %llu refused %llu ignored %llu send_failures %llu hb_timeouts %llu faults %llu\n",
              hal::to_string(drive.state()), drive.fault_reason(), static_cast<unsigned long long>(dc.setpoints_sent),
              static_cast<unsigned long long>(dc.commands_refused), static_cast<unsigned long long>(dc.frames_ignored),
              static_cast<unsigned long long>(dc.send_failures), static_cast<unsigned long long>(dc.heartbeat_timeouts),
              static_cast<unsigned long long>(dc.faults));
  std::printf("bus: sent %llu received %llu dropped %llu tx_errors %llu\n", static_cast<unsigned long long>(bc.sent),
              static_cast<unsigned long long>(bc.received), static_cast<unsigned long long>(bc.dropped),
              static_cast<unsigned long long>(bc.tx_errors));
  check(was_ready, "drive_reached_ready", hal::to_string(last_state));
  check(invariant_ok, "every_gate_output_within_limits");
  if (expect_loss) {
    check(was_lost, "drive_lost_after_heartbeat_silence", hal::to_string(last_state));
    check(!sent_while_lost, "no_motion_sent_while_lost");
  }
  return failures == 0 ? 0 : 1;
}
