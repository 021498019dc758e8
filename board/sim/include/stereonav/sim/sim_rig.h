// The simulator rig: a scenario's world, the simulated body, a SimCamera on simulated time, the
// scenario's scripted events (pushes, e-stops with their scripted re-arm, goals, camera dropouts),
// and the wheels' source: on the in-process CAN network (hal::FakeCanNetwork) a SimOdrive, the
// simulated controller, answers the driver on app_bus(); on a real bus (the controllers are another
// process, e.g. stereonav-sim-odrive on vcan0) the wheels turn as the driver's feedback says and the
// simulated time is paced to `real_clock` through `real_waiter` (SteadyClock + SleepWaiter in the
// product, a FakeClock + FakeClockWaiter in tests). Knows nothing of the app: the sim composition
// root (app/run/compose_sim.cpp) maps the board file and the run config onto SimRigConfig.
// Init time allocates; advance_to() and the take_* calls do not.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stereonav/algo/common/pose2.h"
#include "stereonav/hal/camera.h"
#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/fake/fake_can_bus.h"
#include "stereonav/hal/fake/fake_gpio.h"
#include "stereonav/sim/scenario.h"
#include "stereonav/sim/sim_camera.h"
#include "stereonav/sim/sim_odrive.h"
#include "stereonav/sim/sim_robot.h"
#include "stereonav/sim/sim_world.h"

namespace stereonav::hal {
class WheelDrive;
}

namespace stereonav::sim {

struct SimRigConfig {
  RobotGeometry robot;                           // body, footprint (collisions, clearance)
  float gear_ratio = 1.f;                        // motor turns per wheel turn
  int direction_left = 1, direction_right = 1;   // +1 / -1: axis sign for forward motion
  SimOdriveConfig odrive;                        // the in-process controllers
  SimCameraConfig camera;                        // the scenario's dropouts are added to its windows
  std::int64_t control_period_ns = 100000000;    // the loop's: feedback older than two is silence
  // "" : the in-process bus with a SimOdrive. Else the name of the real bus the controllers are on
  // (for the logs): no SimOdrive, wheels follow follow()'s driver, time paced to the real clock.
  std::string real_bus;
  // Simulated time paced to the real clock with the in-process bus too (`run --live`: a person
  // watches the run as it happens).
  bool pace_real_time = false;
};

class SimRig {
 public:
  static constexpr std::int64_t kPhysicsStepNs = 10000000;  // 100 Hz: the controllers' encoder rate
  static constexpr double kRearmDelayS = 0.5;  // the scripted operator re-arms this long after release

  SimRig(const SimRigConfig& config, const Scenario& scenario, const hal::Clock& real_clock,
         hal::Waiter& real_waiter);
  ~SimRig();  // real bus: prints how well the pacing kept up
  SimRig(const SimRig&) = delete;
  SimRig& operator=(const SimRig&) = delete;

  // The in-process network's end for the driver (the SimOdrive holds the other end).
  hal::CanBus& app_bus() { return app_bus_; }
  // Real bus: the wheels turn as this driver's feedback (the encoder estimates heard) says.
  void follow(const hal::WheelDrive& drive) { follow_ = &drive; }

  // Steps events, world, controllers and body to now_ns (simulated) in kPhysicsStepNs steps; on a
  // real bus first waits until now_ns on the real clock (t=0 at the first call).
  void advance_to(std::int64_t now_ns);
  bool take_goal(float* x_m, float* y_m);  // a scripted new goal since the last call
  bool take_rearm();                       // a scripted e-stop re-arm since the last call

  std::uint32_t collisions() const { return collisions_; }
  float min_clearance_m() const { return min_clearance_; }
  Pose2 pose() const { return robot_.pose(); }
  Twist2 twist() const { return robot_.twist(); }
  const Scenario& scenario() const { return scenario_; }
  const World& world() const { return world_; }  // as of the last advance_to()
  // The boxes the robot cannot pass under, as x_min, y_min, x_max, y_max (allocates).
  std::vector<float> truth_boxes_xyxy() const;
  const std::vector<float>& push_points_xy() const { return pushes_; }  // x, y of each push

  hal::FakeClock& clock() { return clock_; }     // simulated time
  hal::Waiter& waiter() { return waiter_; }      // on simulated time: instant
  SimCamera& camera() { return *camera_; }
  hal::FakeDigitalInput& estop() { return estop_; }
  const PinholeCamera& camera_model() const { return config_.camera.camera; }
  const SimOdrive* controllers() const { return odrive_.get(); }  // null on a real bus
  bool real_bus() const { return !config_.real_bus.empty(); }
  std::uint64_t late_cycles() const { return late_cycles_; }  // real bus: more than 1 ms late
  std::uint64_t boxes_skipped() const { return boxes_skipped_; }  // add_box_ahead with no clear way
  std::int64_t worst_lag_ns() const { return worst_lag_ns_; }

 private:
  void pace(std::int64_t now_ns);
  void apply_events(double t_s);
  void place_ahead(const ScenarioEvent& e);
  void log_event(const char* what, double t_s) const;

  SimRigConfig config_;
  Scenario scenario_;
  const hal::Clock& real_clock_;
  hal::Waiter& real_waiter_;
  hal::FakeClock clock_;
  hal::FakeClockWaiter waiter_{clock_};
  World world_;
  SimRobot robot_;
  hal::FakeCanNetwork net_;
  hal::FakeCanEndpoint& app_bus_;
  hal::FakeCanEndpoint& odrive_bus_;
  std::unique_ptr<SimOdrive> odrive_;  // only on the in-process bus
  const hal::WheelDrive* follow_ = nullptr;
  hal::FakeDigitalInput estop_;
  std::unique_ptr<SimCamera> camera_;  // on a real bus it logs its dropouts
  std::vector<ScenarioEvent> events_;          // sorted by time
  std::vector<std::uint8_t> fired_;            // 0 pending, 1 fired, 2 released (e-stop), 3 re-armed
  std::vector<float> pushes_;
  std::int64_t sim_ns_ = 0;
  float min_clearance_ = 0.f;
  bool in_contact_ = false;
  std::uint32_t collisions_ = 0;
  bool goal_pending_ = false, rearm_pending_ = false;
  float goal_x_ = 0.f, goal_y_ = 0.f;
  bool paced_ = false;
  std::int64_t origin_real_ns_ = 0;
  std::uint64_t late_cycles_ = 0;
  std::uint64_t boxes_skipped_ = 0;
  std::int64_t worst_lag_ns_ = 0;
};

}  // namespace stereonav::sim
