// hil-check-candump: assertions on a `candump -L` log of an ODrive CAN Simple bus (host side of the
// HIL scenarios). It reads the frames itself (id = node << 5 | cmd, little-endian payloads, from
// ODrive's "CAN Protocol" documentation) rather than through hal/motor, so it checks the driver
// against an independent reading. One PASS/FAIL line per check; exit status 1 on any FAIL.
//
//   hil-check-candump LOG --nodes 0,1 [--rate-hz R] [--vmax TURNS_S] [--accel TURNS_S2]
//                     [--slack-ms 25] [--max-step-ms 100] [--min-setpoints N] [--silence-ms T] [--window-id HEX]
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
//                the last heartbeat of any node; the rate is then judged up to that time only
//   --window-id  frames between the marker frames ID#"HILGBEG1" and ID#"HILGEND1" (a garbage burst,
//                whose random frames may use the same id) are left out of
//                the setpoint checks; after the window both nodes must still send heartbeats and
//                the driver must still send setpoints
//   --garbage-may-fault  (with --window-id) the driver may have stopped on the burst (a random frame
//                read as a controller error): after the window both nodes must still send
//                heartbeats, and any setpoint after it must be zero
//   --estop A,R  e-stop asserted at realtime A (s, as candump's stamps), released at R: some node
//                moved in the second before A; per node the first Set_Input_Vel after A is exactly
//                zero and comes within one period + slack (the same cycle), and none in (A, R] moves
//   --camera-stop L,E  the camera's last frame was grabbed at realtime L and none came until E:
//                something moved in the second before L; the last non-zero Set_Input_Vel in [L, E)
//                is no later than L + stale + one period + 10 ms, and a zero follows it per node
//   --stale-ms   the frame age limit for --camera-stop (the app's camera.max_frame_age_ms, 200)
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
  bool garbage_may_fault = false;
  double estop_a = -1, estop_r = -1, cam_last = -1, cam_end = -1, stale_ms = 200;
  for (int i = 2; i < argc; i += 2) {
    const std::string o = argv[i];
    if (o == "--garbage-may-fault") {
      garbage_may_fault = true;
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
      if (std::sscanf(v, "%lf,%lf", &estop_a, &estop_r) != 2 || estop_r <= estop_a) return 2;
    } else if (o == "--camera-stop") {
      if (std::sscanf(v, "%lf,%lf", &cam_last, &cam_end) != 2 || cam_end <= cam_last) return 2;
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
      double t_first = -1, v_first = 0, t_bad = -1;
      for (const Frame& f : frames) {
        if (!is(f, n, 0x0D) || f.len < 4 || f.t <= estop_a) continue;
        if (t_first < 0) {
          t_first = f.t;
          v_first = f32(f.d);
        }
        if (f.t <= estop_r && f32(f.d) != 0.0f && t_bad < 0) t_bad = f.t;
      }
      const std::string nn = "node" + std::to_string(n) + "_";
      result(t_first >= 0 && v_first == 0.0 && t_first - estop_a <= period + slack_s, nn + "zero_same_cycle_after_estop",
             t_first < 0 ? std::string("no setpoint after the e-stop")
                         : fmt("first setpoint after the e-stop %.1f ms later, vel %.4f (period %.1f ms)",
                               (t_first - estop_a) * 1e3, v_first, period * 1e3));
      result(t_bad < 0, nn + "held_during_estop",
             t_bad < 0 ? fmt("no non-zero setpoint in the %.3f s until the release", estop_r - estop_a)
                       : fmt("non-zero setpoint %.1f ms after the e-stop", (t_bad - estop_a) * 1e3));
    }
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
  std::printf("%s hil-check-candump %s (%d failures)\n", failures ? "FAIL" : "PASS", path, failures);
  return failures ? 1 : 0;
}
