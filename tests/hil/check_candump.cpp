// hil-check-candump: assertions on a `candump -L` log of an ODrive CAN Simple bus (host side of the
// HIL scenarios). It reads the frames itself (id = node << 5 | cmd, little-endian payloads, from
// ODrive's "CAN Protocol" documentation) rather than through hal/motor, so it checks the driver
// against an independent reading. One PASS/FAIL line per check; exit status 1 on any FAIL.
//
//   hil-check-candump LOG --nodes 0,1 [--rate-hz R] [--vmax TURNS_S] [--accel TURNS_S2]
//                     [--slack-ms 25] [--max-step-ms 100] [--min-setpoints N] [--silence-ms T] [--window-id HEX]
//                     [--garbage-may-fault] [--estop A,R[,M]] [--camera-stop L,E] [--stale-ms 200]
//                     [--ends-stopped] [--watchdog-stop W [--watchdog-endpoint 200]]
//   --rate-hz    Set_Input_Vel per node at this rate: median interval within 10 %, and at least
//                80 % of the intervals within +-50 % of the period
//   --vmax       every setpoint finite and |vel| <= vmax (torque feed-forward finite)
//   --accel      two checks on Set_Input_Vel of a node, with dt from the log's timestamps and an
//                exact zero (a stop) exempt and restarting the ramp:
//                step:   |v[k] - v[k-1]| <= accel * max(dt + slack, max_step), max_step 100 ms
//                        (--max-step-ms: the gate's max_dt_ms, the longest cycle it rate-limits
//                        for): catches an unlimited jump whatever the scheduling jitter of a frame
//                window: |v[k] - v[j]| <= accel * (t[k] - t[j] + slack) over every span of >= 250 ms
//                        since the last stop: catches a ramp steeper than accel; jitter of the two
//                        end frames is small against the span
//   --silence-ms heartbeat loss: no non-zero setpoint later than T ms + one period + slack after
//                the last heartbeat of any node, and per node a stop on the bus no later than one
//                period after that (the cycle after the last that may move): a zero Set_Input_Vel
//                or Set_Axis_State(IDLE) after the last heartbeat and after the node's last
//                non-zero setpoint (silence is not a stop: the controller keeps the last velocity
//                until its own watchdog); the rate is then judged up to the motion deadline only
//   --window-id  frames between the marker frames ID#"HILGBEG1" and ID#"HILGEND1" (a garbage burst,
//                whose random frames may use the same id) are left out of
//                the setpoint checks; after the window both nodes must still send heartbeats and
//                the driver must still send setpoints
//   --garbage-may-fault  (with --window-id) the driver may have stopped on the burst (a random frame
//                read as a controller error): after the window both nodes must still send
//                heartbeats, and any setpoint after it must be zero
//   --estop A,R[,M]  e-stop asserted at realtime A (s, as candump's stamps), released at R, re-armed
//                at M: some node moved in the second before A; per node the first Set_Input_Vel after
//                A is exactly zero and comes within one period + slack (the same cycle), none in
//                (A, R] moves, and with M none in (R, M] moves (the latch holds until the re-arm) and
//                something moves after M (the re-arm was taken)
//   --ends-stopped  per node the last Set_Input_Vel on the bus is exactly zero (with --window-id:
//                and comes after the garbage window, whose random frames may hold a velocity; with
//                --garbage-may-fault, a driver that went quiet before the burst's end must have sent
//                a zero Set_Input_Vel and then Set_Axis_State(IDLE) to the node after its last
//                motion and before the window's end)
//   --watchdog-stop W  the app was killed while driving: its last Set_Input_Vel (the frame that
//                feeds the controllers' watchdog) moved a node and the wheels turned then; per node,
//                with W the shorter of W and the timeout the app wrote over RxSdo to the watchdog
//                endpoint (--watchdog-endpoint, default 200: axis0.config.watchdog_timeout of
//                firmware 0.6.10, as hal::OdriveConfig), if it did,
//                the encoder estimates read velocity exactly 0 no later than W ms + 4 slack after it
//                and stay 0, and a heartbeat reports IDLE with an axis error (the watchdog bit) no
//                later than W ms + one heartbeat period (100 ms) + 4 slack after it
//   --camera-stop L,E  the camera's last frame was grabbed at realtime L and none came until E:
//                something moved in the second before L; the last non-zero Set_Input_Vel in [L, E)
//                is no later than L + stale + one period + 10 ms, and a zero follows it per node
//   --stale-ms   the frame age limit for --camera-stop (the app's camera.max_frame_age_ms, 200)
//   --reaction C,S,A0,A1[,MAX]  reaction time on the bus: an obstacle came into the way in the frame
//                captured at realtime C; the app sent the reacting setpoint (axis A0 to the first
//                node, A1 to the second, turns/s) at S. Per node the first Set_Input_Vel from S - 2 ms
//                on equal to it (within 1e-5) is on the bus within 50 ms of S; the reaction is that
//                frame's stamp - C (printed; at most MAX ms when given)
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <string>
#include <vector>

namespace {

struct Frame {
  double t = 0;
  std::uint32_t id = 0;
  bool extended = false, rtr = false;
  int len = 0;
  std::uint8_t d[8] = {};
};

// The garbage window's marker payloads (cansend ID#48494C4742454731 / ID#48494C47454E4431).
constexpr char kBeginMarker[] = "HILGBEG1";
constexpr char kEndMarker[] = "HILGEND1";

int failures = 0;
void result(bool ok, const std::string& name, const std::string& detail) {
  std::printf("%s %s: %s\n", ok ? "PASS" : "FAIL", name.c_str(), detail.c_str());
  if (!ok) ++failures;
}

std::uint32_t u32(const std::uint8_t* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
float f32(const std::uint8_t* p) {
  const std::uint32_t u = u32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// "(1797268215.570081) vcan0 123#DEADBEEF", "... 12345678#R", "... 123#R4"; CAN FD ("##") skipped.
bool parse(const char* line, Frame& f) {
  char ts[40], ifn[32], body[160];
  if (std::sscanf(line, "(%39[0-9.]) %31s %159s", ts, ifn, body) != 3) return false;
  f = Frame{};
  f.t = std::atof(ts);
  const char* hash = std::strchr(body, '#');
  if (hash == nullptr || hash[1] == '#') return false;
  const int idlen = static_cast<int>(hash - body);
  if (idlen != 3 && idlen != 8) return false;
  for (int i = 0; i < idlen; ++i) {
    const int h = hex(body[i]);
    if (h < 0) return false;
    f.id = (f.id << 4) | static_cast<std::uint32_t>(h);
  }
  f.extended = idlen == 8;
  const char* p = hash + 1;
  if (*p == 'R') {
    f.rtr = true;
    f.len = p[1] ? hex(p[1]) : 0;
    return f.len >= 0 && f.len <= 8;
  }
  while (p[0] && p[1] && f.len < 8) {
    const int hi = hex(p[0]), lo = hex(p[1]);
    if (hi < 0 || lo < 0) return false;
    f.d[f.len++] = static_cast<std::uint8_t>(hi << 4 | lo);
    p += 2;
  }
  return *p == '\0';
}

bool is(const Frame& f, unsigned node, unsigned cmd) {
  return !f.extended && !f.rtr && f.id == ((node << 5) | cmd);
}

std::string fmt(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), format, a, b, c, d);
  return buf;
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%08x", static_cast<unsigned>(v));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: hil-check-candump LOG --nodes 0,1 [options] (see the source's header)\n");
    return 2;
  }
  const char* path = argv[1];
  unsigned nodes[2] = {0, 1};
  double rate_hz = 0, vmax = 0, accel = 0, slack_s = 0.025, silence_ms = -1, max_step_s = 0.100;
  constexpr double kWindowS = 0.250;
  long min_setpoints = 1;
  long window_id = -1;
  bool garbage_may_fault = false, ends_stopped = false;
  double watchdog_stop_ms = -1, estop_m = -1;
  long watchdog_endpoint = 200;
  double estop_a = -1, estop_r = -1, cam_last = -1, cam_end = -1, stale_ms = 200;
  double react_c = -1, react_s = -1, react_a[2] = {0, 0}, react_max_ms = -1;
  for (int i = 2; i < argc; i += 2) {
    const std::string o = argv[i];
    if (o == "--garbage-may-fault" || o == "--ends-stopped") {
      (o == "--ends-stopped" ? ends_stopped : garbage_may_fault) = true;
      --i;  // a flag: no value
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "hil-check-candump: %s needs a value\n", o.c_str());
      return 2;
    }
    const char* v = argv[i + 1];
    if (o == "--nodes") {
      if (std::sscanf(v, "%u,%u", &nodes[0], &nodes[1]) != 2) return 2;
    } else if (o == "--rate-hz") {
      rate_hz = std::atof(v);
    } else if (o == "--vmax") {
      vmax = std::atof(v);
    } else if (o == "--accel") {
      accel = std::atof(v);
    } else if (o == "--slack-ms") {
      slack_s = std::atof(v) / 1000.0;
    } else if (o == "--max-step-ms") {
      max_step_s = std::atof(v) / 1000.0;
    } else if (o == "--min-setpoints") {
      min_setpoints = std::atol(v);
    } else if (o == "--silence-ms") {
      silence_ms = std::atof(v);
    } else if (o == "--estop") {
      const int got = std::sscanf(v, "%lf,%lf,%lf", &estop_a, &estop_r, &estop_m);
      if (got < 2 || estop_r <= estop_a || (got == 3 && estop_m <= estop_r)) return 2;
      if (got == 2) estop_m = -1;
    } else if (o == "--watchdog-endpoint") {
      watchdog_endpoint = std::strtol(v, nullptr, 0);
    } else if (o == "--watchdog-stop") {
      watchdog_stop_ms = std::atof(v);
      if (!(watchdog_stop_ms > 0)) return 2;
    } else if (o == "--camera-stop") {
      if (std::sscanf(v, "%lf,%lf", &cam_last, &cam_end) != 2 || cam_end <= cam_last) return 2;
    } else if (o == "--reaction") {
      const int got = std::sscanf(v, "%lf,%lf,%lf,%lf,%lf", &react_c, &react_s, &react_a[0], &react_a[1], &react_max_ms);
      if (got < 4 || !(react_s >= react_c)) return 2;
    } else if (o == "--stale-ms") {
      stale_ms = std::atof(v);
    } else if (o == "--window-id") {
      window_id = std::strtol(v, nullptr, 16);
    } else {
      std::fprintf(stderr, "hil-check-candump: unknown option %s\n", o.c_str());
      return 2;
    }
  }

  std::FILE* in = std::fopen(path, "r");
  if (in == nullptr) {
    result(false, "log_readable", path);
    return 1;
  }
  std::vector<Frame> frames;
  long unparsed = 0;
  char line[512];
  while (std::fgets(line, sizeof(line), in)) {
    Frame f;
    if (parse(line, f)) {
      frames.push_back(f);
    } else {
      ++unparsed;
    }
  }
  std::fclose(in);
  result(!frames.empty(), "log_has_frames", fmt("%.0f frames, %.0f lines not classic frames", double(frames.size()), double(unparsed)));
  if (frames.empty()) return 1;

  // The garbage window between the first two marker frames.
  double win_begin = -1, win_end = -1;
  long in_window = 0;
  if (window_id >= 0) {
    // The payloads tell the markers from random garbage that happens to use the same id.
    auto marker = [&](const Frame& f, const char* text) {
      return !f.extended && !f.rtr && f.id == static_cast<std::uint32_t>(window_id) && f.len == 8 &&
             std::memcmp(f.d, text, 8) == 0;
    };
    for (const Frame& f : frames) {
      if (win_begin < 0 && marker(f, kBeginMarker)) win_begin = f.t;
      if (win_begin >= 0 && win_end < 0 && marker(f, kEndMarker)) win_end = f.t;
    }
    for (const Frame& f : frames) in_window += (f.t > win_begin && f.t < win_end);
    result(win_begin >= 0 && win_end > win_begin, "garbage_window_marked",
           fmt("%.0f frames in %.3f s", double(in_window), win_end - win_begin));
  }
  auto outside = [&](const Frame& f) { return window_id < 0 || f.t < win_begin || f.t > win_end; };

  const double period = rate_hz > 0 ? 1.0 / rate_hz : 0;
  double last_hb_any = -1;
  for (const Frame& f : frames) {
    for (unsigned n : nodes)
      if (is(f, n, 0x01) && f.len >= 5 && outside(f)) last_hb_any = std::max(last_hb_any, f.t);
  }
  // With --silence-ms, the control rate is judged while the controllers were alive (the driver
  // rightly goes quiet once it has declared them lost).
  const double rate_until = silence_ms >= 0 ? last_hb_any + silence_ms / 1000.0 + period + slack_s : 1e300;
  for (int k = 0; k < 2; ++k) {
    const unsigned n = nodes[k];
    double t_axis8 = -1, t_mode = -1, t_hb8 = -1, t_first_move = -1;
    std::vector<double> ts;
    std::vector<float> vs;
    bool finite = true, within = true, accel_ok = true, window_ok = true;
    double worst_v = 0, worst_ratio = 0, worst_at = 0, worst_window = 0, worst_window_at = 0;
    std::size_t ramp_start = 0, j = 0;  // first setpoint since the last stop; window's left end
    for (const Frame& f : frames) {
      if (is(f, n, 0x07) && f.len >= 4 && u32(f.d) == 8 && t_axis8 < 0) t_axis8 = f.t;
      if (is(f, n, 0x0B) && f.len >= 8 && u32(f.d) == 2 && t_mode < 0) t_mode = f.t;
      if (is(f, n, 0x01) && f.len >= 5 && outside(f) && f.d[4] == 8 && t_hb8 < 0) t_hb8 = f.t;
      if (!is(f, n, 0x0D) || !outside(f)) continue;
      const float v = f.len >= 4 ? f32(f.d) : NAN;
      const float tq = f.len >= 8 ? f32(f.d + 4) : NAN;
      if (f.len != 8 || !std::isfinite(v) || !std::isfinite(tq)) finite = false;
      if (vmax > 0 && !(std::fabs(v) <= vmax * (1 + 1e-6) + 1e-6)) within = false;
      worst_v = std::max(worst_v, static_cast<double>(std::fabs(v)));
      if (accel > 0 && !ts.empty() && v != 0.0f) {
        const double dt = f.t - ts.back();
        const double allowed = accel * std::max(dt + slack_s, max_step_s) + 1e-5;
        const double ratio = std::fabs(v - vs.back()) / allowed;
        if (ratio > worst_ratio) {
          worst_ratio = ratio;
          worst_at = f.t - frames.front().t;
        }
        if (ratio > 1.0) accel_ok = false;
      }
      if (accel > 0 && v != 0.0f) {
        if (j < ramp_start) j = ramp_start;
        while (j + 1 < ts.size() && f.t - ts[j + 1] >= kWindowS - 1e-6) ++j;
        if (j < ts.size() && f.t - ts[j] >= kWindowS - 1e-6) {
          const double ratio = std::fabs(v - vs[j]) / (accel * (f.t - ts[j] + slack_s) + 1e-5);
          if (ratio > worst_window) {
            worst_window = ratio;
            worst_window_at = f.t - frames.front().t;
          }
          if (ratio > 1.0) window_ok = false;
        }
      }
      if (v != 0.0f && t_first_move < 0) t_first_move = f.t;
      if (v == 0.0f) ramp_start = ts.size();  // a stop: the next ramp starts here
      ts.push_back(f.t);
      vs.push_back(v);
    }
    const std::string nn = "node" + std::to_string(n) + "_";
    result(t_axis8 >= 0, nn + "closed_loop_requested", t_axis8 >= 0 ? "Set_Axis_State(8) seen" : "no Set_Axis_State(8)");
    result(t_mode >= 0, nn + "velocity_mode_requested", t_mode >= 0 ? "Set_Controller_Mode(2, .) seen" : "none");
    result(t_hb8 >= 0, nn + "heartbeat_in_closed_loop", t_hb8 >= 0 ? "axis state 8 reported" : "never reported");
    result(t_first_move < 0 || (t_axis8 >= 0 && t_mode >= 0 && t_hb8 >= 0 && t_first_move >= t_hb8),
           nn + "moves_only_after_closed_loop",
           t_first_move < 0 ? std::string("no non-zero setpoint")
                            : fmt("first non-zero setpoint %.3f s after closed loop", t_first_move - t_hb8));
    result(static_cast<long>(ts.size()) >= min_setpoints, nn + "setpoints_sent", fmt("%.0f Set_Input_Vel", double(ts.size())));
    result(finite, nn + "setpoints_finite", "every Set_Input_Vel 8 bytes, vel and torque finite");
    if (vmax > 0) result(within, nn + "setpoints_within_vmax", fmt("max |vel| %.4f <= %.4f turns/s", worst_v, vmax));
    if (accel > 0)
      result(accel_ok, nn + "setpoints_within_accel",
             fmt("worst step |dv| at %.0f %% of accel*max(dt+%.0f ms, %.0f ms) (t=%.3f s)", 100 * worst_ratio,
                 slack_s * 1e3, max_step_s * 1e3, worst_at));
    if (accel > 0)
      result(window_ok, nn + "ramp_within_accel",
             fmt("worst |dv| over >= 250 ms at %.0f %% of accel*(span+%.0f ms) (t=%.3f s)", 100 * worst_window,
                 slack_s * 1e3, worst_window_at));
    if (rate_hz > 0 && ts.size() > 2 && ts[2] <= rate_until) {
      std::vector<double> d;
      for (std::size_t i = 1; i < ts.size() && ts[i] <= rate_until; ++i) d.push_back(ts[i] - ts[i - 1]);
      std::vector<double> sorted = d;
      std::sort(sorted.begin(), sorted.end());
      const double median = sorted[sorted.size() / 2];
      const double p95 = sorted[sorted.size() * 95 / 100];
      long near = 0;
      for (double x : d) near += (x > 0.5 * period && x < 1.5 * period);
      const double frac = static_cast<double>(near) / static_cast<double>(d.size());
      result(std::fabs(median - period) < 0.1 * period && frac >= 0.8, nn + "setpoints_at_control_rate",
             fmt("median interval %.2f ms (period %.2f), p95 %.2f ms, %.0f %% within +-50 %%", median * 1e3, period * 1e3,
                 p95 * 1e3, frac * 100));
    }
    if (window_id >= 0 && win_end > 0) {
      long hb_after = 0, sp_after = 0, moving_after = 0;
      for (const Frame& f : frames) {
        hb_after += f.t > win_end && is(f, n, 0x01);
        sp_after += f.t > win_end && is(f, n, 0x0D);
        moving_after += f.t > win_end && is(f, n, 0x0D) && f.len >= 4 && f32(f.d) != 0.0f;
      }
      if (garbage_may_fault && sp_after == moving_after && moving_after == 0) {
        result(hb_after > 0, nn + "alive_after_garbage",
               fmt("%.0f heartbeats after the burst; the driver stopped (no setpoint after it)", double(hb_after)));
      } else {
        result(hb_after > 0 && sp_after > 0, nn + "alive_after_garbage",
               fmt("%.0f heartbeats and %.0f setpoints after the burst", double(hb_after), double(sp_after)));
      }
    }
    if (ends_stopped) {
      // The last velocity a controller got is the one it keeps (until its own watchdog, if armed).
      const bool after_window = window_id < 0 || (!ts.empty() && ts.back() > win_end);
      if (after_window || !garbage_may_fault || win_end < 0) {
        result(!ts.empty() && vs.back() == 0.0f && after_window, nn + "last_setpoint_zero",
               ts.empty()      ? std::string("no Set_Input_Vel at all")
               : !after_window ? std::string("the last Set_Input_Vel outside the garbage window comes before it: the "
                                             "controller's last velocity may be the garbage's")
                               : fmt("last Set_Input_Vel %.4f turns/s at t=%.3f s", vs.back(), ts.back() - frames.front().t));
      } else {
        // The driver went quiet before or during the burst (a random frame read as a fault): its
        // stop may lie inside the window, among random frames. A zero Set_Input_Vel (8 bytes)
        // followed by an IDLE request to the node, after its last non-zero setpoint outside the
        // window, is the driver's (random data matches either by 2^-32 odds); random Set_Input_Vel
        // after it reach an IDLE axis, which does not drive.
        double t_move = -1, t_zero = -1, t_idle = -1;
        for (std::size_t i = 0; i < ts.size(); ++i)
          if (vs[i] != 0.0f) t_move = ts[i];
        long random_after = 0;
        for (const Frame& f : frames) {
          if (f.t <= t_move || f.t >= win_end) continue;
          if (t_idle < 0 && is(f, n, 0x07) && f.len >= 4 && u32(f.d) == 8) t_zero = -1;  // a start, not a stop
          if (is(f, n, 0x0D) && f.len == 8 && f32(f.d) == 0.0f && f32(f.d + 4) == 0.0f && t_zero < 0) t_zero = f.t;
          if (t_zero >= 0 && is(f, n, 0x07) && f.len >= 4 && u32(f.d) == 1 && t_idle < 0) t_idle = f.t;
          if (t_idle >= 0 && is(f, n, 0x0D) && !(f.len >= 4 && f32(f.d) == 0.0f)) ++random_after;
        }
        result(t_idle >= 0, nn + "last_setpoint_zero",
               t_idle < 0 ? std::string("the driver went quiet before the end of the garbage burst without a zero "
                                        "Set_Input_Vel and an IDLE request to this axis")
                          : fmt("the driver stopped before the end of the burst: zero Set_Input_Vel at t=%.3f s, IDLE "
                                "at t=%.3f s (then %.0f random Set_Input_Vel on its id, to an IDLE axis)",
                                t_zero - frames.front().t, t_idle - frames.front().t, double(random_after)));
      }
    }
  }

  if (silence_ms >= 0) {
    double last_move = -1;
    for (const Frame& f : frames) {
      for (unsigned n : nodes)
        if (is(f, n, 0x0D) && f.len >= 4 && f32(f.d) != 0.0f) last_move = std::max(last_move, f.t);
    }
    // The driver stamps a heartbeat when its poll reads it (up to one period after candump saw it)
    // and may send until timeout after that stamp: timeout + one period, plus the timestamp slack.
    const double limit = last_hb_any + silence_ms / 1000.0 + period + slack_s;
    const bool log_goes_on = frames.back().t > limit;
    result(last_hb_any >= 0 && log_goes_on, "heartbeats_stopped_mid_log",
           fmt("last heartbeat %.3f s before the end of the log", frames.back().t - last_hb_any));
    result(last_hb_any >= 0 && last_move <= limit, "no_motion_after_heartbeat_loss",
           fmt("last non-zero setpoint %.1f ms after the last heartbeat (limit %.1f ms)", (last_move - last_hb_any) * 1e3,
               (limit - last_hb_any) * 1e3));
    // Silence is not a stop: the controller keeps its last velocity (until its own watchdog). Per
    // node, a zero Set_Input_Vel or an IDLE request after the last heartbeat and after the node's
    // last non-zero setpoint, in the cycle after the last one that may still move: one period
    // after the motion deadline.
    const double stop_limit = limit + period;
    for (unsigned n : nodes) {
      double last_move_n = -1, t_stop = -1;
      bool idle = false;
      for (const Frame& f : frames)
        if (is(f, n, 0x0D) && f.len >= 4 && outside(f) && f32(f.d) != 0.0f) last_move_n = std::max(last_move_n, f.t);
      const double after = std::max(last_hb_any, last_move_n);
      for (const Frame& f : frames) {
        if (f.t < after || !outside(f)) continue;
        const bool zero = is(f, n, 0x0D) && f.len >= 4 && f32(f.d) == 0.0f;
        idle = is(f, n, 0x07) && f.len >= 4 && u32(f.d) == 1;
        if (zero || idle) {
          t_stop = f.t;
          break;
        }
      }
      const std::string nn = "node" + std::to_string(n) + "_";
      result(last_hb_any >= 0 && t_stop >= 0 && t_stop <= stop_limit, nn + "stopped_on_bus_after_heartbeat_loss",
             t_stop < 0 ? std::string("no zero Set_Input_Vel and no Set_Axis_State(IDLE) after the last heartbeat: "
                                      "silence, the controller keeps its last velocity")
                        : std::string(idle ? "Set_Axis_State(IDLE)" : "zero Set_Input_Vel") +
                              fmt(" %.1f ms after the last heartbeat (limit %.1f ms)", (t_stop - last_hb_any) * 1e3,
                                  (stop_limit - last_hb_any) * 1e3));
    }
  }
  auto moved_between = [&](double a, double b) {
    for (const Frame& f : frames)
      for (unsigned n : nodes)
        if (is(f, n, 0x0D) && f.len >= 4 && f.t >= a && f.t < b && f32(f.d) != 0.0f) return true;
    return false;
  };
  if (estop_a >= 0) {
    result(moved_between(estop_a - 1.0, estop_a), "moving_when_estop_asserted", "a non-zero setpoint in the second before");
    for (unsigned n : nodes) {
      double t_first = -1, v_first = 0, t_bad = -1, t_latched = -1;
      for (const Frame& f : frames) {
        if (!is(f, n, 0x0D) || f.len < 4 || f.t <= estop_a) continue;
        if (t_first < 0) {
          t_first = f.t;
          v_first = f32(f.d);
        }
        if (f.t <= estop_r && f32(f.d) != 0.0f && t_bad < 0) t_bad = f.t;
        if (f.t > estop_r && f.t <= estop_m && f32(f.d) != 0.0f && t_latched < 0) t_latched = f.t;
      }
      const std::string nn = "node" + std::to_string(n) + "_";
      result(t_first >= 0 && v_first == 0.0 && t_first - estop_a <= period + slack_s, nn + "zero_same_cycle_after_estop",
             t_first < 0 ? std::string("no setpoint after the e-stop")
                         : fmt("first setpoint after the e-stop %.1f ms later, vel %.4f (period %.1f ms)",
                               (t_first - estop_a) * 1e3, v_first, period * 1e3));
      result(t_bad < 0, nn + "held_during_estop",
             t_bad < 0 ? fmt("no non-zero setpoint in the %.3f s until the release", estop_r - estop_a)
                       : fmt("non-zero setpoint %.1f ms after the e-stop", (t_bad - estop_a) * 1e3));
      if (estop_m > 0)
        result(t_latched < 0, nn + "held_until_rearm",
               t_latched < 0 ? fmt("no non-zero setpoint in the %.3f s from the release to the re-arm", estop_m - estop_r)
                             : fmt("non-zero setpoint %.1f ms after the release, %.1f ms before the re-arm",
                                   (t_latched - estop_r) * 1e3, (estop_m - t_latched) * 1e3));
    }
    if (estop_m > 0)
      result(moved_between(estop_m, 1e300), "moving_after_rearm", "a non-zero setpoint after the re-arm (it was taken)");
  }
  if (cam_last >= 0) {
    result(moved_between(cam_last - 1.0, cam_last + 1e-6), "moving_when_camera_stopped", "a non-zero setpoint in the second before its last frame");
    double last_move = -1;
    for (const Frame& f : frames)
      for (unsigned n : nodes)
        if (is(f, n, 0x0D) && f.len >= 4 && f.t >= cam_last && f.t < cam_end && f32(f.d) != 0.0f) last_move = f.t;
    const double limit = cam_last + stale_ms / 1000.0 + period + 0.010;
    result(last_move <= limit, "zero_after_camera_stop",
           last_move < 0 ? std::string("no non-zero setpoint after the last frame")
                         : fmt("last non-zero setpoint %.1f ms after the last frame = %.1f ms after it went stale "
                               "(limit %.1f ms = stale %.0f ms + period + 10 ms)",
                               (last_move - cam_last) * 1e3, (last_move - cam_last) * 1e3 - stale_ms,
                               (limit - cam_last) * 1e3, stale_ms));
    for (unsigned n : nodes) {
      bool zero_after = false;
      for (const Frame& f : frames)
        zero_after = zero_after || (is(f, n, 0x0D) && f.len >= 4 && f.t > std::max(last_move, cam_last) &&
                                    f.t < cam_end && f32(f.d) == 0.0f);
      result(zero_after, "node" + std::to_string(n) + "_zero_sent_after_camera_stop", zero_after ? "a zero Set_Input_Vel" : "none: silence is not a stop");
    }
  }
  if (react_c >= 0) {
    double t_bus = -1;
    for (int k = 0; k < 2; ++k) {
      const unsigned n = nodes[k];
      double t = -1;
      for (const Frame& f : frames) {
        if (is(f, n, 0x0D) && f.len >= 4 && f.t >= react_s - 0.002 &&
            std::fabs(f32(f.d) - react_a[k]) <= 1e-5 * std::max(1.0, std::fabs(react_a[k]))) {
          t = f.t;
          break;
        }
      }
      const std::string nn = "node" + std::to_string(n) + "_";
      result(t >= 0 && t - react_s <= 0.050, nn + "reacting_setpoint_on_bus",
             t < 0 ? fmt("no Set_Input_Vel of %.6f turns/s after the app's send", react_a[k])
                   : fmt("%.1f ms after the app's send", (t - react_s) * 1e3));
      t_bus = std::max(t_bus, t);
    }
    if (t_bus >= 0) {
      const double ms = (t_bus - react_c) * 1e3;
      std::printf("reaction on the bus: %.1f ms from the capture to the reacting setpoint (the app's send: %.1f ms)\n", ms,
                  (react_s - react_c) * 1e3);
      if (react_max_ms > 0) result(ms <= react_max_ms, "reaction_time", fmt("%.1f ms (limit %.0f ms)", ms, react_max_ms));
    }
  }
  if (watchdog_stop_ms > 0) {
    // The app is gone (SIGKILL): only the controllers' own watchdog can stop the wheels. Measured
    // from the app's last Set_Input_Vel, the frame that feeds the watchdog.
    double t_app = -1;
    bool moving = false;
    for (const Frame& f : frames)
      for (unsigned n : nodes)
        if (is(f, n, 0x0D) && f.len >= 4 && f.t >= t_app) t_app = f.t;
    for (unsigned n : nodes) {
      float last = 0.0f;
      for (const Frame& f : frames)
        if (is(f, n, 0x0D) && f.len >= 4) last = f32(f.d);
      moving = moving || last != 0.0f;
    }
    // The controller notices the expiry at its next step and reports it in its next encoder frame
    // (10 ms) or heartbeat (100 ms); 4 slack (100 ms) for its steps and an emulated CPU's scheduling.
    const double longest = watchdog_stop_ms / 1000.0 + 4 * slack_s + 0.100;
    result(t_app >= 0 && moving && frames.back().t > t_app + longest, "app_killed_while_driving",
           t_app < 0 ? std::string("no Set_Input_Vel")
                     : std::string(moving ? "moving" : "not moving (nothing to stop)") +
                           fmt(": last Set_Input_Vel at t=%.3f s, the log goes on %.3f s after it", t_app - frames.front().t,
                               frames.back().t - t_app));
    bool turning = false;
    for (const Frame& f : frames)
      for (unsigned n : nodes)
        turning = turning || (is(f, n, 0x09) && f.len >= 8 && f.t >= t_app - 0.2 && f.t <= t_app && f32(f.d + 4) != 0.0f);
    result(turning, "wheels_turning_at_kill", "a non-zero encoder velocity in the 200 ms before the app's last setpoint");
    for (unsigned n : nodes) {
      // The watchdog the app armed over RxSdo (opcode 1 = write, endpoint u16 @1, float @4), if it
      // did and it is shorter than W: the controller's power-up setting no longer counts then.
      double armed = -1;
      for (const Frame& f : frames)
        if (is(f, n, 0x04) && f.len == 8 && f.t <= t_app && f.d[0] == 1 &&
            (f.d[1] | (f.d[2] << 8)) == watchdog_endpoint && std::isfinite(f32(f.d + 4)) && f32(f.d + 4) > 0.0f)
          armed = f32(f.d + 4);
      const double wd = armed > 0 ? std::min(armed, watchdog_stop_ms / 1000.0) : watchdog_stop_ms / 1000.0;
      const double enc_limit = wd + 4 * slack_s, hb_limit = enc_limit + 0.100;
      const std::string wd_text = armed > 0 ? fmt(" (watchdog %.0f ms, armed by the app over RxSdo)", wd * 1e3)
                                            : fmt(" (watchdog %.0f ms)", wd * 1e3);
      double t_zero = -1, t_err = -1, t_restart = -1;
      std::uint32_t err = 0;
      for (const Frame& f : frames) {
        if (f.t <= t_app) continue;
        if (is(f, n, 0x09) && f.len >= 8) {
          const float v = f32(f.d + 4);
          if (v == 0.0f && t_zero < 0) t_zero = f.t;
          if (v != 0.0f && t_zero >= 0 && t_restart < 0) t_restart = f.t;
        }
        if (is(f, n, 0x01) && f.len >= 5 && u32(f.d) != 0 && f.d[4] == 1 && t_err < 0) {
          t_err = f.t;
          err = u32(f.d);
        }
      }
      const std::string nn = "node" + std::to_string(n) + "_";
      result(t_zero >= 0 && t_zero - t_app <= enc_limit && t_restart < 0, nn + "watchdog_stopped_wheel",
             t_zero < 0      ? std::string("the encoder velocity never read 0 after the app's last setpoint")
             : t_restart > 0 ? fmt("velocity 0 at %.1f ms, moving again %.1f ms after the app's last setpoint",
                                   (t_zero - t_app) * 1e3, (t_restart - t_app) * 1e3)
                             : fmt("encoder velocity 0 %.1f ms after the app's last setpoint (limit %.1f ms)",
                                   (t_zero - t_app) * 1e3, enc_limit * 1e3) + wd_text);
      result(t_err >= 0 && t_err - t_app <= hb_limit, nn + "watchdog_error_reported",
             t_err < 0 ? std::string("no heartbeat with an axis error in IDLE after the app's last setpoint")
                       : "heartbeat IDLE with axis error " + hex32(err) +
                             fmt(" %.1f ms after the app's last setpoint (limit %.1f ms)", (t_err - t_app) * 1e3,
                                 hb_limit * 1e3) + wd_text);
    }
  }
  std::printf("%s hil-check-candump %s (%d failures)\n", failures ? "FAIL" : "PASS", path, failures);
  return failures ? 1 : 0;
}
