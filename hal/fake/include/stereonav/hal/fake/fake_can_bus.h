// A userspace CAN bus for tests and the simulator: one FakeCanNetwork, any number (up to
// kMaxEndpoints) of endpoints; a frame sent on one endpoint is received by every other endpoint,
// as on a real bus (the sender does not see its own frame, like SocketCAN without loopback).
// Queues are fixed arrays (no allocation after construction); a full receive queue drops the frame
// and counts it on the receiver. Bus-off, down and write errors are injectable per endpoint.
//
//   hal::FakeCanNetwork net;
//   auto& robot = net.endpoint();   // endpoints are owned by the network: take references
//   auto& odrive = net.endpoint();
#pragma once

#include <cstddef>
#include <cstdint>

#include "stereonav/hal/can_bus.h"

namespace stereonav::hal {

class FakeCanNetwork;

class FakeCanEndpoint final : public CanBus {
 public:
  static constexpr std::size_t kQueueCapacity = 512;  // frames pending in this endpoint's receive queue

  FakeCanEndpoint(const FakeCanEndpoint&) = delete;
  FakeCanEndpoint& operator=(const FakeCanEndpoint&) = delete;

  // kOk: delivered to every other endpoint that is up (each full queue drops and counts).
  // kBusOff / kDown: nothing delivered, counted in `dropped`. kError: an injected write error
  // (counted in `tx_errors`, nothing delivered).
  CanStatus send(const CanFrame& frame) override;
  // The oldest pending frame; kWouldBlock when none; kDown while down (pending frames are kept).
  // While bus-off, frames already queued are still returned; new ones are not delivered to it.
  CanStatus receive(CanFrame& frame) override;
  CanBusState state() const override { return state_; }
  CanCounters counters() const override { return counters_; }

  // --- injection (tests) ---
  // kBusOff bumps bus_off_events, kErrorPassive bumps error_passive_events (each on entry);
  // kActive is the recovery. Every state change also counts one error frame, as the kernel reports.
  void set_state(CanBusState s);
  // The next `n` sends fail with kError (ENOBUFS-like write errors), then sends work again.
  void fail_next_sends(std::uint32_t n) { fail_sends_ = n; }
  std::size_t rx_pending() const { return rx_size_; }
  // Frames this endpoint could not take because its queue was full (also in counters().dropped).
  std::uint64_t rx_overflow() const { return rx_overflow_; }

 private:
  friend class FakeCanNetwork;
  FakeCanEndpoint() = default;
  void deliver(const CanFrame& frame);  // called by the network for frames sent by others

  FakeCanNetwork* net_ = nullptr;
  CanBusState state_ = CanBusState::kActive;
  CanCounters counters_{};
  std::uint32_t fail_sends_ = 0;
  std::uint64_t rx_overflow_ = 0;
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  CanFrame rx_[kQueueCapacity];
};

class FakeCanNetwork {
 public:
  static constexpr std::size_t kMaxEndpoints = 8;

  FakeCanNetwork();
  FakeCanNetwork(const FakeCanNetwork&) = delete;
  FakeCanNetwork& operator=(const FakeCanNetwork&) = delete;

  // The next unused endpoint. Calling it more than kMaxEndpoints times is a programming error
  // (init-time): it aborts with a message.
  FakeCanEndpoint& endpoint();
  // Frames that went onto the wire (sent with kOk) since construction, from any endpoint.
  std::uint64_t frames_on_wire() const { return on_wire_; }

 private:
  friend class FakeCanEndpoint;
  void broadcast(const FakeCanEndpoint* from, const CanFrame& frame);

  std::size_t used_ = 0;
  std::uint64_t on_wire_ = 0;
  FakeCanEndpoint endpoints_[kMaxEndpoints];
};

}  // namespace stereonav::hal
