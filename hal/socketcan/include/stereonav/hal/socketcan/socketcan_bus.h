// hal::CanBus on a Linux SocketCAN raw socket (can0 on the robot, vcan0 in the HIL VM).
// Non-blocking throughout: send() and receive() return at once, every failure is a status plus a
// counter, nothing is fatal. Error frames (bus-off, controller warning/passive, tx timeout,
// restarted) are subscribed with CAN_RAW_ERR_FILTER and consumed into state() and counters().
// A down interface (ENETDOWN) reads as kDown until a frame goes through again or the link is seen
// up; a removed interface (ENODEV) is re-opened by name, at most once per recheck interval.
// No allocation after open().
#pragma once

#include <net/if.h>

#include <cstdint>

#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/clock.h"

namespace stereonav::hal {

struct SocketCanOptions {
  bool reopen = true;                              // re-open by name once a removed interface is back
  std::int64_t recheck_interval_ns = 100'000'000;  // how often a down/bus-off link or re-open is retried
};

class SocketCanBus final : public CanBus {
 public:
  // `clock` paces the rechecks; it must outlive the bus.
  explicit SocketCanBus(const Clock& clock, SocketCanOptions options = {});
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // Opens a raw CAN socket bound to `interface` ("can0"). Returns false and leaves a message naming
  // the interface and the cause in error() (e.g. a kernel without AF_CAN, no such interface).
  bool open(const char* interface);
  void close();
  bool is_open() const { return fd_ >= 0; }
  const char* error() const { return error_; }       // last open/re-open failure, "" when none
  std::uint64_t reopens() const { return reopens_; }  // successful re-opens after removal

  // For tests on a kernel without AF_CAN: takes ownership of a connected datagram socket that
  // carries struct can_frame records (one end of a socketpair), as if it were the raw socket.
  void adopt(int fd, const char* name);

  CanStatus send(const CanFrame& frame) override;
  CanStatus receive(CanFrame& frame) override;
  CanBusState state() const override { return state_; }
  CanCounters counters() const override { return counters_; }

 private:
  int open_socket(const char* interface);  // fd or -1 with error_ set
  void set_error(const char* what, int err);
  void note_failure(int err);               // kDown / reopen bookkeeping after a failed call
  void maybe_recover();                     // rate-limited link check / re-open while not active

  const Clock& clock_;
  SocketCanOptions options_;
  int fd_ = -1;
  bool need_reopen_ = false;
  std::int64_t next_check_ns_ = 0;
  std::uint64_t reopens_ = 0;
  CanBusState state_ = CanBusState::kDown;
  CanCounters counters_{};
  char ifname_[IFNAMSIZ] = {};
  char error_[192] = {};
};

}  // namespace stereonav::hal
