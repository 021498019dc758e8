// SocketCanBus on the host: opening fails with a clear message (this kernel has no AF_CAN, a
// Jetson's has), and the send/receive/error-frame paths run over a datagram socketpair standing in
// for the raw socket. The real-bus behaviour (vcan, link down, garbage) is tested in the HIL VM.
#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <string>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/socketcan/socketcan_bus.h"

namespace stereonav::hal {
namespace {

bool kernel_has_af_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd >= 0) ::close(fd);
  return fd >= 0;
}

// A bus whose "raw socket" is one end of a socketpair; the test writes kernel frames on the other.
struct PairedBus {
  FakeClock clock;
  SocketCanBus bus{clock};
  int peer = -1;
  PairedBus() {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, fds), 0);
    bus.adopt(fds[0], "pair0");
    peer = fds[1];
  }
  ~PairedBus() {
    if (peer >= 0) ::close(peer);
  }
  void inject(canid_t id, std::uint8_t len, std::uint8_t d1 = 0) {
    can_frame f{};
    f.can_id = id;
    f.len = len;
    f.data[0] = 0x11;
    f.data[1] = d1;
    ASSERT_EQ(::send(peer, &f, sizeof(f), 0), static_cast<ssize_t>(sizeof(f)));
  }
};

TEST(SocketCanBusOpen, UnknownInterfaceFailsNamingItAndTheCause) {
  FakeClock clock;
  SocketCanBus bus(clock);
  EXPECT_FALSE(bus.open("nocan7"));
  EXPECT_FALSE(bus.is_open());
  const std::string msg = bus.error();
  EXPECT_NE(msg.find("'nocan7'"), std::string::npos) << msg;
  if (!kernel_has_af_can()) {
    EXPECT_NE(msg.find("does not support AF_CAN"), std::string::npos) << msg;
  } else {
    EXPECT_NE(msg.find("no such network interface"), std::string::npos) << msg;
  }
  EXPECT_EQ(bus.state(), CanBusState::kDown);
  CanFrame f;
  EXPECT_EQ(bus.send(f), CanStatus::kDown);
  EXPECT_EQ(bus.receive(f), CanStatus::kDown);
  EXPECT_EQ(bus.counters().dropped, 1U);
}

TEST(SocketCanBusOpen, OverlongNameIsRefused) {
  FakeClock clock;
  SocketCanBus bus(clock);
  EXPECT_FALSE(bus.open("an-interface-name-far-too-long"));
  EXPECT_NE(std::string(bus.error()).find("longer than"), std::string::npos) << bus.error();
}

TEST(SocketCanBus, EmptyReceiveReturnsWouldBlockAtOnce) {
  PairedBus p;
  CanFrame f;
  EXPECT_EQ(p.bus.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(p.bus.state(), CanBusState::kActive);
}

TEST(SocketCanBus, SendsAndReceivesFramesCountingThem) {
  PairedBus p;
  CanFrame out;
  out.id = 0x02D;
  out.len = 8;
  out.data[7] = 0x42;
  ASSERT_EQ(p.bus.send(out), CanStatus::kOk);
  can_frame k{};
  ASSERT_EQ(::recv(p.peer, &k, sizeof(k), 0), static_cast<ssize_t>(sizeof(k)));
  EXPECT_EQ(k.can_id, 0x02DU);
  EXPECT_EQ(k.data[7], 0x42);

  p.inject(0x001, 8);
  CanFrame in;
  ASSERT_EQ(p.bus.receive(in), CanStatus::kOk);
  EXPECT_EQ(in.id, 0x001U);
  EXPECT_EQ(in.data[0], 0x11);
  EXPECT_EQ(p.bus.counters().sent, 1U);
  EXPECT_EQ(p.bus.counters().received, 1U);
}

TEST(SocketCanBus, ErrorFramesAreConsumedIntoStateNotReturned) {
  PairedBus p;
  p.inject(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC);
  p.inject(0x123, 2);
  CanFrame in;
  ASSERT_EQ(p.bus.receive(in), CanStatus::kOk);
  EXPECT_EQ(in.id, 0x123U) << "the error frame before it was consumed";
  EXPECT_EQ(p.bus.state(), CanBusState::kBusOff);
  EXPECT_EQ(p.bus.counters().bus_off_events, 1U);
  EXPECT_EQ(p.bus.counters().received, 1U);
}

TEST(SocketCanBus, BusOffDropsSendsUntilRestarted) {
  PairedBus p;
  p.inject(CAN_ERR_FLAG | CAN_ERR_BUSOFF, CAN_ERR_DLC);
  CanFrame f;
  EXPECT_EQ(p.bus.receive(f), CanStatus::kWouldBlock);
  ASSERT_EQ(p.bus.state(), CanBusState::kBusOff);
  EXPECT_EQ(p.bus.send(f), CanStatus::kBusOff);
  EXPECT_EQ(p.bus.counters().dropped, 1U);
  can_frame k{};
  EXPECT_LT(::recv(p.peer, &k, sizeof(k), MSG_DONTWAIT), 0) << "nothing reached the bus";

  p.inject(CAN_ERR_FLAG | CAN_ERR_RESTARTED, CAN_ERR_DLC);
  EXPECT_EQ(p.bus.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(p.bus.state(), CanBusState::kActive);
  EXPECT_EQ(p.bus.send(f), CanStatus::kOk);
}

TEST(SocketCanBus, FullSendQueueIsWouldBlockAndDropped) {
  PairedBus p;
  CanFrame f;
  f.len = 8;
  int ok = 0;
  CanStatus last = CanStatus::kOk;
  for (int i = 0; i < 100000 && last == CanStatus::kOk; ++i) {
    last = p.bus.send(f);
    if (last == CanStatus::kOk) ++ok;
  }
  EXPECT_EQ(last, CanStatus::kWouldBlock);
  EXPECT_GT(ok, 0);
  EXPECT_EQ(p.bus.counters().dropped, 1U);
  EXPECT_EQ(p.bus.counters().tx_errors, 0U);
  EXPECT_EQ(p.bus.state(), CanBusState::kActive) << "a full queue is not a bus failure";
}

TEST(SocketCanBus, ClosedPeerIsAnErrorNeverFatal) {
  PairedBus p;
  ::close(p.peer);
  p.peer = -1;
  CanFrame f;
  EXPECT_EQ(p.bus.send(f), CanStatus::kError);  // EPIPE, no SIGPIPE
  EXPECT_EQ(p.bus.counters().tx_errors, 1U);
  EXPECT_EQ(p.bus.counters().dropped, 1U);
}

TEST(SocketCanBus, ErrorFrameStormIsDrainedInBoundedSteps) {
  PairedBus p;
  for (int i = 0; i < 100; ++i) p.inject(CAN_ERR_FLAG | CAN_ERR_TX_TIMEOUT, CAN_ERR_DLC);
  CanFrame f;
  EXPECT_EQ(p.bus.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(p.bus.counters().tx_timeouts, 64U) << "one call handles at most 64 error frames";
  EXPECT_EQ(p.bus.receive(f), CanStatus::kWouldBlock);
  EXPECT_EQ(p.bus.counters().tx_timeouts, 100U);
}

TEST(SocketCanBus, SendAndReceiveDoNotAllocate) {
  PairedBus p;
  CanFrame f;
  f.len = 8;
  alloc_guard::Scope scope;
  for (int i = 0; i < 100; ++i) {
    p.inject(0x10, 8);
    ASSERT_EQ(p.bus.receive(f), CanStatus::kOk);
    ASSERT_EQ(p.bus.send(f), CanStatus::kOk);
    can_frame k;
    ASSERT_GT(::recv(p.peer, &k, sizeof(k), 0), 0);
  }
  EXPECT_EQ(scope.allocations(), 0U);
}

}  // namespace
}  // namespace stereonav::hal
