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

// Throws ConfigFileError naming what is missing or wrong in the files, DeviceError naming a device
// that could not be opened (run/exit_status.h: exit 78 and 69).
std::shared_ptr<HardwareBoard> compose_hardware_board(const BoardConfig& board, const RunConfig& config, RunPorts* ports);

// The parts of it that are the board's files, not its devices (`stereonav replay` rebuilds a
// recorded run with them): the calibration and the camera model, the map's default extent; the
// motor driver the board names, on `bus`. ConfigFileError when refused.
void fill_hw_setup(const BoardConfig& board, const RunConfig& config, RunPorts* ports);
// What a real board without `camera.calibration` is told: why none ships, how to make one, where.
std::string missing_calibration_text();
std::unique_ptr<hal::WheelDrive> make_board_drive(const BoardConfig& board, const RunConfig& config, hal::CanBus& bus);

}  // namespace stereonav::app
