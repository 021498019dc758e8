// The in-process CAN network: each endpoint owns a ring buffer; send() copies into every other one.
#include "stereonav/hal/fake/fake_can_bus.h"

#include <cstdio>
#include <cstdlib>

namespace stereonav::hal {

CanStatus FakeCanEndpoint::send(const CanFrame& frame) {
  if (state_ == CanBusState::kDown) {
    ++counters_.dropped;
    return CanStatus::kDown;
  }
  if (state_ == CanBusState::kBusOff) {
    ++counters_.dropped;
    return CanStatus::kBusOff;
  }
  if (fail_sends_ > 0) {
    --fail_sends_;
    ++counters_.tx_errors;
    return CanStatus::kError;
  }
  ++counters_.sent;
  net_->broadcast(this, frame);
  return CanStatus::kOk;
}

CanStatus FakeCanEndpoint::receive(CanFrame& frame) {
  if (state_ == CanBusState::kDown) return CanStatus::kDown;
  if (rx_size_ == 0) return CanStatus::kWouldBlock;
  frame = rx_[rx_head_];
  rx_head_ = (rx_head_ + 1) % kQueueCapacity;
  --rx_size_;
  ++counters_.received;
  return CanStatus::kOk;
}

void FakeCanEndpoint::set_state(CanBusState s) {
  if (s == state_) return;
  if (s == CanBusState::kBusOff) ++counters_.bus_off_events;
  if (s == CanBusState::kErrorPassive) ++counters_.error_passive_events;
  ++counters_.error_frames;
  state_ = s;
}

void FakeCanEndpoint::deliver(const CanFrame& frame) {
  // A bus-off or down controller takes nothing off the wire.
  if (state_ == CanBusState::kBusOff || state_ == CanBusState::kDown) return;
  if (rx_size_ == kQueueCapacity) {
    ++rx_overflow_;
    ++counters_.dropped;
    return;
  }
  rx_[(rx_head_ + rx_size_) % kQueueCapacity] = frame;
  ++rx_size_;
}

FakeCanNetwork::FakeCanNetwork() {
  for (auto& e : endpoints_) e.net_ = this;
}

FakeCanEndpoint& FakeCanNetwork::endpoint() {
  if (used_ == kMaxEndpoints) {
    std::fprintf(stderr, "FakeCanNetwork: more than %zu endpoints requested\n", kMaxEndpoints);
    std::abort();
  }
  return endpoints_[used_++];
}

void FakeCanNetwork::broadcast(const FakeCanEndpoint* from, const CanFrame& frame) {
  ++on_wire_;
  for (std::size_t i = 0; i < used_; ++i) {
    if (&endpoints_[i] != from) endpoints_[i].deliver(frame);
  }
}

}  // namespace stereonav::hal
