// The composition root of the simulator board (board/sim): a thin adapter from the board file,
// the run config and the scenario to board/sim's SimRig (the world, the simulated body, a SimCamera
// on simulated time, the scripted events, and on a real bus the pacing to CLOCK_MONOTONIC), plus
// the drive side exactly as on a robot — the real OdriveDrive driver on a CAN bus (the rig's
// in-process FakeCanNetwork, answered by its SimOdrive). The e-stop is the rig's fake GPIO line that
// the scenario's events assert. Init time: allocates.
//
// With the board's `can.interface` naming a SocketCAN interface (e.g. vcan0, for the HIL VM) the
// driver talks on that bus instead, no simulated controller is created (stereonav-sim-odrive runs
// as its own process on the bus), the wheels turn as the encoder estimates heard on the bus say,
// and the simulated time is paced to CLOCK_MONOTONIC; the rig logs its t=0, the scripted e-stop
// and the camera's last frame before a dropout with CLOCK_REALTIME (docs/simulator.md, docs/hil.md).
#pragma once

#include <functional>
#include <memory>

#include "run/config.h"
#include "run/loop.h"
#include "stereonav/sim/scenario.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav::app {

class SimBoard;

// What the drive sees of the bus: given the board's bus, the bus to put between it and the driver
// (`stereonav soak`'s fault injection); it must outlive the board. Empty: the bus itself.
// `clock`: the board's (simulated) clock.
using BusInterposer = std::function<hal::CanBus*(hal::CanBus& bus, const hal::Clock& clock)>;

// Builds the board and fills `ports`; the returned object owns everything the ports point at.
std::shared_ptr<SimBoard> compose_sim_board(const BoardConfig& board, const RunConfig& config,
                                            const sim::Scenario& scenario, RunPorts* ports,
                                            const BusInterposer& interpose = {});

// What the sim board's ports carry besides its devices (start pose, goal, map extent, the camera
// model and calibration, the stereo front end's settings), from the files alone: `stereonav replay`
// rebuilds a recorded sim run's setup with it.
void fill_sim_setup(const BoardConfig& board, const RunConfig& config, const sim::Scenario& scenario, RunPorts* ports);
sim::PinholeCamera sim_camera_model(const BoardConfig& board, const RunConfig& config);

}  // namespace stereonav::app
