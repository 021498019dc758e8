// The simulator rig: physics stepping, scripted events and real-time pacing (sim_rig.h).
#include "stereonav/sim/sim_rig.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "stereonav/hal/wheel_drive.h"
#include "stereonav/sim/realtime_mark.h"

namespace stereonav::sim {

SimRig::SimRig(const SimRigConfig& config, const Scenario& scenario, const hal::Clock& real_clock,
               hal::Waiter& real_waiter)
    : config_(config),
      scenario_(scenario),
      real_clock_(real_clock),
      real_waiter_(real_waiter),
      world_(scenario_),
      robot_(config.robot, {scenario.start_x_m, scenario.start_y_m, scenario.start_yaw_rad}),
      app_bus_(net_.endpoint()),
      odrive_bus_(net_.endpoint()) {
  // The controllers on a real bus are another process (e.g. stereonav-sim-odrive): none here.
  if (!real_bus()) odrive_ = std::make_unique<SimOdrive>(odrive_bus_, config_.odrive, 0);
  for (const ScenarioEvent& e : scenario_.events) {
    if (e.kind == EventKind::kCameraDropout) config_.camera.dropouts_s.emplace_back(e.at_s, e.until_s);
  }
  config_.camera.log_dropouts = real_bus();
  camera_ = std::make_unique<SimCamera>(config_.camera, world_, robot_, clock_);
  events_ = scenario_.events;
  std::stable_sort(events_.begin(), events_.end(),
                   [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.at_s < b.at_s; });
  fired_.assign(events_.size(), 0);
  pushes_.reserve(2 * events_.size());
  min_clearance_ = world_.clearance_m(robot_.pose().x_m, robot_.pose().y_m, config_.robot.radius_m,
                                      config_.robot.height_m);
}

SimRig::~SimRig() {
  if (paced_) {
    std::printf("sim board: paced to CLOCK_MONOTONIC on %s: %llu cycles late, worst %.1f ms behind\n",
                real_bus() ? config_.real_bus.c_str() : "the in-process bus", static_cast<unsigned long long>(late_cycles_),
                static_cast<double>(worst_lag_ns_) * 1e-6);
  }
}

void SimRig::advance_to(std::int64_t now_ns) {
  if (real_bus() || config_.pace_real_time) pace(now_ns);
  while (sim_ns_ < now_ns) {
    const std::int64_t step = std::min(kPhysicsStepNs, now_ns - sim_ns_);
    sim_ns_ += step;
    const double t = static_cast<double>(sim_ns_) * 1e-9;
    apply_events(t);
    world_.update(t);
    double axis_vel[2] = {0.0, 0.0};  // turns/s, motor side
    if (odrive_) {
      odrive_->step(sim_ns_);
      axis_vel[0] = odrive_->axis(0).vel;
      axis_vel[1] = odrive_->axis(1).vel;
    } else if (follow_ != nullptr) {
      // Real bus: the wheels turn as the controllers' encoder estimates heard on the bus say (as
      // decoded by the driver's last poll); silent controllers (older than two control periods,
      // e.g. killed) leave the wheels standing.
      const hal::WheelFeedback fb = follow_->feedback();
      if (fb.valid && now_ns - fb.stamp_ns <= 2 * config_.control_period_ns) {
        axis_vel[0] = fb.vel_turns_s[0];
        axis_vel[1] = fb.vel_turns_s[1];
      }
    }
    // Axis turns/s (motor side) -> wheel turns/s.
    const double wl = axis_vel[0] / config_.gear_ratio * config_.direction_left;
    const double wr = axis_vel[1] / config_.gear_ratio * config_.direction_right;
    robot_.set_wheel_setpoints(wl, wr);
    robot_.step(static_cast<double>(step) * 1e-9);
    const float c = world_.clearance_m(robot_.pose().x_m, robot_.pose().y_m, config_.robot.radius_m,
                                       config_.robot.height_m);
    min_clearance_ = std::min(min_clearance_, c);
    const bool contact = c < 0.f;
    if (contact && !in_contact_) ++collisions_;
    in_contact_ = contact;
  }
  world_.update(static_cast<double>(now_ns) * 1e-9);
}

bool SimRig::take_goal(float* x_m, float* y_m) {
  if (!goal_pending_) return false;
  goal_pending_ = false;
  *x_m = goal_x_;
  *y_m = goal_y_;
  return true;
}

bool SimRig::take_rearm() {
  const bool r = rearm_pending_;
  rearm_pending_ = false;
  return r;
}

std::vector<float> SimRig::truth_boxes_xyxy() const {
  std::vector<float> out;
  for (std::size_t k = 0; k < world_.box_count(); ++k) {
    const Box& b = world_.boxes()[k].box;
    if (b.min_m.z() >= scenario_.floor_z_m + config_.robot.height_m) continue;
    out.insert(out.end(), {b.min_m.x(), b.min_m.y(), b.max_m.x(), b.max_m.y()});
  }
  return out;
}

// Real bus: the simulated clock (the loop's, starting at 0) follows the real clock, so the
// controllers on the bus, which run on real time, see setpoints at the real control rate. The loop
// advances the simulated clock by one period per cycle; here the cycle waits for its deadline. A
// late cycle is not waited for (the loop then catches up, as on a real board).
void SimRig::pace(std::int64_t now_ns) {
  if (!paced_) {
    paced_ = true;
    origin_real_ns_ = real_clock_.now_ns() - now_ns;
    const double origin_rt_s = realtime_s() - static_cast<double>(now_ns) * 1e-9;
    if (real_bus()) {
      std::printf("sim board: SocketCAN %s, no simulated controllers; simulated time paced to real time, "
                  "t=0 at realtime=%.6f\n",
                  config_.real_bus.c_str(), origin_rt_s);
    } else {
      std::printf("sim board: simulated time paced to real time (--live), t=0 at realtime=%.6f\n", origin_rt_s);
    }
    std::fflush(stdout);
  }
  const std::int64_t deadline = origin_real_ns_ + now_ns;
  const std::int64_t lag = real_clock_.now_ns() - deadline;
  if (lag > 0) {
    if (lag > 1000000) ++late_cycles_;
    worst_lag_ns_ = std::max(worst_lag_ns_, lag);
    return;
  }
  real_waiter_.wait_until_ns(deadline);
}

// The footprint ahead_m .. ahead_m + depth_m along the heading, width_m across it, bounded by an
// axis-aligned box (the world's boxes are); its height is the scenario box's. Only where the camera
// sees it: when a box or wall stands in the line of sight (a strip 0.3 m wide) from the robot to the
// new box's centre, the box is put out of the world instead (a box appearing behind or inside
// another is no sudden obstacle in view). Its ends may reach into walls (a corridor closed).
void SimRig::place_ahead(const ScenarioEvent& e) {
  const Pose2 p = robot_.pose();
  const float c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
  const float reach = e.ahead_m + 0.5f * e.depth_m, half_w = 0.15f;
  bool clear = true;
  for (float a = 0.f; a <= reach && clear; a += 0.05f) {
    for (float b = -half_w; b <= half_w && clear; b += 0.05f) {
      const float x = p.x_m + c * a - s * b, y = p.y_m + s * a + c * b;
      for (std::size_t k = 0; k < world_.box_count() && clear; ++k) {
        const Box& o = world_.boxes()[k].box;
        clear = !(x >= o.min_m.x() && x <= o.max_m.x() && y >= o.min_m.y() && y <= o.max_m.y());
      }
    }
  }
  if (!clear) {
    if (e.box_index < scenario_.boxes.size()) {
      Box far = scenario_.boxes[e.box_index].box;
      far.min_m.x() = far.max_m.x() = far.min_m.y() = far.max_m.y() = -1e4f;
      world_.place_box(e.box_index, far);
    }
    ++boxes_skipped_;
    log_event("box ahead skipped: the way to it is not clear", static_cast<double>(sim_ns_) * 1e-9);
    return;
  }
  const float mid = e.ahead_m + 0.5f * e.depth_m;
  const float cx = p.x_m + c * mid, cy = p.y_m + s * mid;
  const float hx = 0.5f * (std::fabs(c) * e.depth_m + std::fabs(s) * e.width_m);
  const float hy = 0.5f * (std::fabs(s) * e.depth_m + std::fabs(c) * e.width_m);
  if (e.box_index >= scenario_.boxes.size()) return;
  Box b = scenario_.boxes[e.box_index].box;
  b.min_m.x() = cx - hx;
  b.min_m.y() = cy - hy;
  b.max_m.x() = cx + hx;
  b.max_m.y() = cy + hy;
  world_.place_box(e.box_index, b);
  char what[128];
  std::snprintf(what, sizeof what, "box placed ahead [%.2f, %.2f, %.2f, %.2f]", static_cast<double>(b.min_m.x()),
                static_cast<double>(b.min_m.y()), static_cast<double>(b.max_m.x()), static_cast<double>(b.max_m.y()));
  log_event(what, static_cast<double>(sim_ns_) * 1e-9);
}

// Real bus: scripted events with their CLOCK_REALTIME, for the candump checks.
void SimRig::log_event(const char* what, double t_s) const {
  if (!real_bus()) return;
  std::printf("sim event: %s at t=%.3fs realtime=%.6f\n", what, t_s, realtime_s());
}

void SimRig::apply_events(double t_s) {
  for (std::size_t k = 0; k < events_.size(); ++k) {
    const ScenarioEvent& e = events_[k];
    if (e.at_s > t_s) break;
    if (fired_[k] == 0) {
      fired_[k] = 1;
      switch (e.kind) {
        case EventKind::kPush:
          if (pushes_.size() + 2 <= pushes_.capacity()) {
            pushes_.push_back(robot_.pose().x_m);
            pushes_.push_back(robot_.pose().y_m);
          }
          robot_.push(e.dx_m, e.dy_m, e.dyaw_rad);
          break;
        case EventKind::kEstop:
          estop_.set(true);
          log_event("e-stop asserted", t_s);
          break;
        case EventKind::kGoal:
          goal_pending_ = true;
          goal_x_ = e.x_m;
          goal_y_ = e.y_m;
          break;
        case EventKind::kBoxAhead: place_ahead(e); break;
        case EventKind::kCameraDropout: break;  // the camera holds its windows
      }
    }
    if (e.kind == EventKind::kEstop && fired_[k] == 1 && t_s >= e.until_s) {
      fired_[k] = 2;
      estop_.set(false);
      log_event("e-stop released", t_s);
    }
    if (e.kind == EventKind::kEstop && fired_[k] == 2 && t_s >= e.until_s + kRearmDelayS) {
      fired_[k] = 3;
      rearm_pending_ = true;
      log_event("e-stop re-armed by the scripted operator", t_s);
    }
  }
}

}  // namespace stereonav::sim
