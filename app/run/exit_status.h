// The run's exit statuses, chosen for what systemd should do next (flash/systemd/stereonav.service
// has RestartPreventExitStatus=3 78): a bad config is not retried, a device not there is.
#pragma once

#include <stdexcept>

namespace stereonav::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      // anything else that failed before driving: retried
inline constexpr int kExitUsage = 2;        // a bad command line
inline constexpr int kExitFault = 3;        // FAULT, a failed start, the time limit: an operator looks
inline constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE (sysexits.h): a device not there, retried
inline constexpr int kExitConfig = 78;      // EX_CONFIG (sysexits.h): board / config / calibration / map

// A device that could not be opened or used at start (camera, CAN, GPIO): exit kExitUnavailable.
class DeviceError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Anything else that stopped the start before driving (an unwritable --record file, a --live port
// in use): exit kExitFailure, retried.
class StartError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace stereonav::app
