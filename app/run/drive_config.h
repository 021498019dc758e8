// The motor drivers' configs from the board file and the run config, shared by the hardware and
// the simulator compositions, and the drive-safety lines they print at every start.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "run/config.h"
#include "stereonav/hal/motor/canopen_drive.h"
#include "stereonav/hal/motor/odrive_drive.h"

namespace stereonav::app {

inline hal::OdriveConfig odrive_drive_config(const BoardConfig& b, const RunConfig& r) {
  hal::OdriveConfig c;
  c.node_id[0] = static_cast<std::uint8_t>(b.node_id_left);
  c.node_id[1] = static_cast<std::uint8_t>(b.node_id_right);
  c.watchdog_enabled = b.watchdog;
  c.watchdog_timeout_s = static_cast<float>(b.watchdog_timeout_ms) / 1000.0f;
  c.sdo_watchdog_timeout_endpoint = static_cast<std::uint16_t>(b.odrive_watchdog_timeout_endpoint);
  c.sdo_enable_watchdog_endpoint = static_cast<std::uint16_t>(b.odrive_enable_watchdog_endpoint);
  c.clear_errors = r.clear_errors;
  return c;
}

inline hal::CanopenConfig canopen_drive_config(const BoardConfig& b, const RunConfig& r) {
  hal::CanopenConfig c;
  c.node_id[0] = static_cast<std::uint8_t>(b.node_id_left);
  c.node_id[1] = static_cast<std::uint8_t>(b.node_id_right);
  c.watchdog_enabled = b.watchdog;
  c.consumer_timeout_ms = static_cast<std::uint16_t>(b.watchdog_timeout_ms);
  c.abort_connection_option = static_cast<std::int16_t>(b.canopen_abort_connection_option);
  c.clear_errors = r.clear_errors;
  return c;
}

// The controllers' watchdog must outlast two control periods, or a single late cycle trips it.
inline void check_drive_safety(const BoardConfig& b, const RunConfig& r) {
  const double period_ms = 1000.0 / r.rate_hz;
  if (b.watchdog && b.watchdog_timeout_ms <= 2.0 * period_ms) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "board %s: can.watchdog_timeout_ms %d is not more than 2 control periods (%.0f ms at %.1f Hz)",
                  b.name.c_str(), b.watchdog_timeout_ms, 2.0 * period_ms, r.rate_hz);
    throw ConfigFileError(text);
  }
}

// Printed at every start: what a reader of the log must know about how this robot can be stopped.
inline void log_drive_safety(const BoardConfig& b, const RunConfig& r, bool real_board) {
  if (!b.watchdog) {
    std::fprintf(stderr, "stereonav run: WARNING board %s: can.watchdog off: the controllers' own watchdog is "
                 "neither armed nor checked; a dead computer may leave the wheels turning\n", b.name.c_str());
  }
  if (real_board && b.estop_none) {
    std::fprintf(stderr, "stereonav run: WARNING board %s: gpio.estop none: this robot runs WITHOUT an e-stop\n",
                 b.name.c_str());
  }
  if (r.clear_errors) {
    std::fprintf(stderr, "stereonav run: --clear-errors: the controllers' errors are cleared at start "
                 "(operator's decision)\n");
  }
  std::fflush(stderr);
}

}  // namespace stereonav::app
