// The fake CAN network: delivery to every other endpoint, fixed queues, injected bus states.
#include <gtest/gtest.h>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/fake/fake_can_bus.h"

namespace stereonav::hal {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint8_t fill = 0xAB) {
  CanFrame f;
  f.id = id;
  f.len = len;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

TEST(FakeCanNetwork, FrameSentOnOneEndpointReachesEveryOtherButNotTheSender) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  auto& c = net.endpoint();
  ASSERT_EQ(a.send(frame(0x123, 3)), CanStatus::kOk);
  CanFrame got;
  ASSERT_EQ(b.receive(got), CanStatus::kOk);
  EXPECT_EQ(got, frame(0x123, 3));
  ASSERT_EQ(c.receive(got), CanStatus::kOk);
  EXPECT_EQ(got, frame(0x123, 3));
  EXPECT_EQ(a.receive(got), CanStatus::kWouldBlock);
  EXPECT_EQ(b.receive(got), CanStatus::kWouldBlock);
  EXPECT_EQ(a.counters().sent, 1u);
  EXPECT_EQ(b.counters().received, 1u);
  EXPECT_EQ(net.frames_on_wire(), 1u);
}

TEST(FakeCanNetwork, FramesArriveInOrder) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  for (std::uint32_t id = 1; id <= 100; ++id) ASSERT_EQ(a.send(frame(id, 1)), CanStatus::kOk);
  CanFrame got;
  for (std::uint32_t id = 1; id <= 100; ++id) {
    ASSERT_EQ(b.receive(got), CanStatus::kOk);
    EXPECT_EQ(got.id, id);
  }
}

TEST(FakeCanNetwork, FullReceiveQueueDropsAndCountsOnTheReceiver) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  for (std::size_t i = 0; i < FakeCanEndpoint::kQueueCapacity; ++i) ASSERT_EQ(a.send(frame(1, 0)), CanStatus::kOk);
  EXPECT_EQ(b.rx_pending(), FakeCanEndpoint::kQueueCapacity);
  EXPECT_EQ(a.send(frame(2, 0)), CanStatus::kOk);  // on the wire; b has no room
  EXPECT_EQ(b.rx_overflow(), 1u);
  EXPECT_EQ(b.counters().dropped, 1u);
  EXPECT_EQ(b.rx_pending(), FakeCanEndpoint::kQueueCapacity);
}

TEST(FakeCanEndpoint, BusOffRefusesSendsCountsAndRecovers) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  a.set_state(CanBusState::kBusOff);
  EXPECT_EQ(a.state(), CanBusState::kBusOff);
  EXPECT_EQ(a.send(frame(5, 1)), CanStatus::kBusOff);
  EXPECT_EQ(a.counters().dropped, 1u);
  EXPECT_EQ(a.counters().bus_off_events, 1u);
  EXPECT_EQ(b.rx_pending(), 0u);
  // A bus-off controller takes nothing off the wire either.
  ASSERT_EQ(b.send(frame(6, 1)), CanStatus::kOk);
  EXPECT_EQ(a.rx_pending(), 0u);
  a.set_state(CanBusState::kActive);
  EXPECT_EQ(a.send(frame(7, 1)), CanStatus::kOk);
  EXPECT_EQ(b.rx_pending(), 1u);
}

TEST(FakeCanEndpoint, DownRefusesSendAndReceive) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  ASSERT_EQ(b.send(frame(1, 1)), CanStatus::kOk);
  a.set_state(CanBusState::kDown);
  CanFrame got;
  EXPECT_EQ(a.receive(got), CanStatus::kDown);
  EXPECT_EQ(a.send(frame(2, 1)), CanStatus::kDown);
  a.set_state(CanBusState::kActive);
  EXPECT_EQ(a.receive(got), CanStatus::kOk);  // what was pending is kept
}

TEST(FakeCanEndpoint, InjectedWriteErrorsAreCountedAndTransient) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  a.fail_next_sends(2);
  EXPECT_EQ(a.send(frame(1, 1)), CanStatus::kError);
  EXPECT_EQ(a.send(frame(1, 1)), CanStatus::kError);
  EXPECT_EQ(a.send(frame(1, 1)), CanStatus::kOk);
  EXPECT_EQ(a.counters().tx_errors, 2u);
  EXPECT_EQ(b.rx_pending(), 1u);
}

TEST(FakeCanEndpoint, ErrorPassiveIsCountedOnEntry) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  a.set_state(CanBusState::kErrorPassive);
  a.set_state(CanBusState::kErrorPassive);
  EXPECT_EQ(a.counters().error_passive_events, 1u);
  EXPECT_EQ(a.counters().error_frames, 1u);
}

TEST(FakeCanNetwork, SendAndReceiveDoNotAllocate) {
  FakeCanNetwork net;
  auto& a = net.endpoint();
  auto& b = net.endpoint();
  CanFrame got;
  alloc_guard::Scope scope;
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(a.send(frame(static_cast<std::uint32_t>(i & 0x7FF), 8)), CanStatus::kOk);
    ASSERT_EQ(b.receive(got), CanStatus::kOk);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace stereonav::hal
