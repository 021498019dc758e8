// The CAN bus interface: SocketCAN on the robot, a userspace fake in tests and the simulator.
// Every call is non-blocking so the control loop never waits on the bus.
#pragma once

#include <cstdint>
#include <cstring>

namespace stereonav::hal {

// One classic CAN frame (up to 8 data bytes).
struct CanFrame {
  std::uint32_t id = 0;      // 11-bit (or 29-bit when extended) identifier, no flag bits
  std::uint8_t len = 0;      // data bytes, 0..8
  bool extended = false;     // 29-bit identifier
  bool rtr = false;          // remote transmission request
  std::uint8_t pad = 0;
  std::uint8_t data[8] = {};
};
static_assert(sizeof(CanFrame) == 16, "CanFrame is a fixed 16-byte record");

inline bool operator==(const CanFrame& a, const CanFrame& b) {
  return a.id == b.id && a.len == b.len && a.extended == b.extended && a.rtr == b.rtr &&
         std::memcmp(a.data, b.data, a.len) == 0;
}

enum class CanStatus : std::uint8_t {
  kOk,          // sent / received one frame
  kWouldBlock,  // receive: nothing pending; send: queue full (frame dropped, counted)
  kBusOff,      // the controller is bus-off: nothing is sent until recovery
  kDown,        // the interface is down or gone (ENETDOWN, ENODEV)
  kError,       // any other error (counted; the loop goes on)
};

constexpr const char* to_string(CanStatus s) {
  switch (s) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kWouldBlock: return "would_block";
    case CanStatus::kBusOff: return "bus_off";
    case CanStatus::kDown: return "down";
    case CanStatus::kError: return "error";
  }
  return "unknown";
}

// The controller's error state as last reported (SocketCAN error frames).
enum class CanBusState : std::uint8_t { kActive, kErrorWarning, kErrorPassive, kBusOff, kDown };

struct CanCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t dropped = 0;         // frames not sent (queue full, bus-off, down)
  std::uint64_t tx_errors = 0;       // write errors other than a full queue
  std::uint64_t rx_errors = 0;       // read errors
  std::uint64_t error_frames = 0;    // error frames received from the controller
  std::uint64_t bus_off_events = 0;
  std::uint64_t error_passive_events = 0;
  std::uint64_t tx_timeouts = 0;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Queues one frame for sending. Never blocks. Failures are counted and returned, never fatal.
  virtual CanStatus send(const CanFrame& frame) = 0;
  // Takes the next received data frame into `frame`; kWouldBlock when none is pending. Error frames
  // are consumed internally (they update state() and counters()), never returned.
  virtual CanStatus receive(CanFrame& frame) = 0;
  virtual CanBusState state() const = 0;
  virtual CanCounters counters() const = 0;
};

}  // namespace stereonav::hal
