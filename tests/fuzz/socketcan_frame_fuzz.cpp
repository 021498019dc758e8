// libFuzzer entry point: arbitrary bytes as what a raw CAN socket hands the SocketCAN backend.
// 1. Each 16-byte record as a struct can_frame through from_kernel (data frames) or
//    apply_error_frame (CAN_ERR_FLAG), and as a hal::CanFrame through to_kernel: conversions must
//    round-trip, ids and lengths stay in range, and bus-off is left only by a restart.
// 2. The input as datagrams (a length byte 0..16, then the bytes) through SocketCanBus::receive on
//    a socketpair standing in for the socket: every datagram is counted exactly once (received,
//    error frame or rx error), and send() refuses while bus-off.
// Any crash, sanitizer report or broken rule (abort) is a bug. Run: ./socketcan_frame_fuzz -max_len=4096
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/clock.h"
#include "stereonav/hal/socketcan/socketcan_bus.h"
#include "stereonav/hal/socketcan/socketcan_frames.h"

namespace {

using namespace stereonav::hal;

bool id_fits(const CanFrame& f) { return (f.id & ~(f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) == 0; }

void check_data_frame(const can_frame& in) {
  CanFrame out;
  socketcan::from_kernel(in, out);
  if (out.len > CAN_MAX_DLEN || !id_fits(out)) std::abort();
  if (out.extended != ((in.can_id & CAN_EFF_FLAG) != 0) || out.rtr != ((in.can_id & CAN_RTR_FLAG) != 0)) std::abort();
  if (std::memcmp(out.data, in.data, out.len) != 0) std::abort();
  can_frame back;
  if (!socketcan::to_kernel(out, back)) std::abort();  // what came off the bus can go back on it
  const canid_t keep = (in.can_id & CAN_EFF_FLAG) ? (CAN_EFF_FLAG | CAN_EFF_MASK) : CAN_SFF_MASK;
  if (back.can_id != ((in.can_id & keep) | (in.can_id & CAN_RTR_FLAG)) || back.len != out.len) std::abort();
}

void check_error_frame(const can_frame& err, CanBusState& state, CanCounters& c) {
  const CanBusState before = state;
  const CanCounters was = c;
  socketcan::apply_error_frame(err, state, c);
  const canid_t cls = err.can_id & CAN_ERR_MASK;
  if (c.error_frames != was.error_frames + 1) std::abort();
  if (c.tx_timeouts != was.tx_timeouts + ((cls & CAN_ERR_TX_TIMEOUT) ? 1 : 0)) std::abort();
  if ((cls & CAN_ERR_BUSOFF) && state != CanBusState::kBusOff) std::abort();
  if (before == CanBusState::kBusOff && !(cls & CAN_ERR_RESTARTED) && state != CanBusState::kBusOff) std::abort();
  if (c.received != was.received || c.sent != was.sent) std::abort();
}

// A hal frame from the record's bytes, fields set one by one (a bool must hold 0 or 1).
void check_hal_frame(const std::uint8_t* p) {
  CanFrame f;
  std::memcpy(&f.id, p, 4);
  f.len = p[4];
  f.extended = (p[5] & 1) != 0;
  f.rtr = (p[5] & 2) != 0;
  std::memcpy(f.data, p + 8, 8);
  can_frame k;
  const bool ok = socketcan::to_kernel(f, k);
  if (ok != (f.len <= CAN_MAX_DLEN && id_fits(f))) std::abort();
  if (!ok) return;
  CanFrame again;
  socketcan::from_kernel(k, again);
  if (!(again == f)) std::abort();
}

// Pure pieces: one 16-byte record at a time.
void records(const std::uint8_t* data, std::size_t size) {
  CanBusState state = CanBusState::kActive;
  CanCounters counters{};
  for (; size >= sizeof(can_frame); data += sizeof(can_frame), size -= sizeof(can_frame)) {
    can_frame f;
    std::memcpy(&f, data, sizeof f);
    if (f.can_id & CAN_ERR_FLAG) {
      check_error_frame(f, state, counters);
    } else {
      check_data_frame(f);
    }
    check_hal_frame(data);
    int err;
    std::memcpy(&err, data, sizeof err);
    if (socketcan::interface_gone(err) && socketcan::status_for_errno(err) != CanStatus::kDown) std::abort();
  }
}

std::uint64_t consumed(const CanCounters& c) { return c.received + c.error_frames + c.rx_errors; }

// The bus on a socketpair, fed datagrams in batches and drained after each.
void bus_on_socketpair(const std::uint8_t* data, std::size_t size) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK, 0, fds) != 0) std::abort();
  FakeClock clock;
  SocketCanBus bus(clock);
  bus.adopt(fds[0], "fuzz0");  // no such interface: the link check while bus-off never succeeds
  const int peer = fds[1];
  constexpr int kBatch = 8;  // well below what the socket buffers before EAGAIN
  while (size > 0) {
    int sent = 0;
    for (; sent < kBatch && size > 0; ++sent) {
      const std::size_t n = data[0] % (sizeof(can_frame) + 1);
      if (size < 1 + n) break;
      if (::send(peer, data + 1, n, 0) != static_cast<ssize_t>(n)) std::abort();
      data += 1 + n;
      size -= 1 + n;
    }
    if (sent == 0) break;
    const std::uint64_t before = consumed(bus.counters());
    for (int calls = 0; consumed(bus.counters()) - before < static_cast<std::uint64_t>(sent) && calls <= sent; ++calls) {
      CanFrame f;
      if (bus.receive(f) == CanStatus::kOk && (f.len > CAN_MAX_DLEN || !id_fits(f))) std::abort();
    }
    if (consumed(bus.counters()) - before != static_cast<std::uint64_t>(sent)) std::abort();
    CanFrame probe;
    if (bus.receive(probe) == CanStatus::kOk) std::abort();  // nothing is left to read
    // A valid frame out: refused while bus-off, else on the wire unchanged.
    CanFrame out;
    out.id = 0x123;
    out.len = 2;
    out.data[0] = 0xAB;
    const bool off = bus.state() == CanBusState::kBusOff;
    const CanStatus s = bus.send(out);
    if (off != (s == CanStatus::kBusOff) || (!off && s != CanStatus::kOk)) std::abort();
    can_frame wire;
    while (::recv(peer, &wire, sizeof wire, 0) > 0) {
      if (wire.can_id != 0x123 || wire.len != 2 || wire.data[0] != 0xAB) std::abort();
    }
    clock.advance_ns(50'000'000);  // lets the bus-off recheck run every other batch
  }
  ::close(peer);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  records(data, size);
  bus_on_socketpair(data, size);
  return 0;
}
