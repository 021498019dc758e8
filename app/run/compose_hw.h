// The composition root of the real-hardware boards (board/jetson-*/board.yaml): camera by URI
// (hal::make_camera), the CAN bus (SocketCAN), the motor driver the board names (ODrive / CANopen),
// the e-stop line (libgpiod), wheel odometry as the pose source, SteadyClock. Whatever is missing
// from this build, or fails to open, is refused at start with a message: nothing is driven.
#pragma once

#include <memory>

#include "run/config.h"
#include "run/loop.h"

namespace stereonav::app {

class HardwareBoard;

// Throws ConfigFileError naming what is missing or failed.
std::shared_ptr<HardwareBoard> compose_hardware_board(const BoardConfig& board, const RunConfig& config, RunPorts* ports);

// The parts of it that are the board's files, not its devices (`stereonav replay` rebuilds a
// recorded run with them): the calibration and the camera model, the map's default extent; the
// motor driver the board names, on `bus`. ConfigFileError when refused.
void fill_hw_setup(const BoardConfig& board, const RunConfig& config, RunPorts* ports);
std::unique_ptr<hal::WheelDrive> make_board_drive(const BoardConfig& board, const RunConfig& config, hal::CanBus& bus);

}  // namespace stereonav::app
