// Test helpers for the drive tests: drain a peer endpoint, and a scripted CiA 402 drive pair that
// answers the way CiA 301/402 describe (SDO replies, NMT, controlword transitions, TPDOs, heartbeats).
#pragma once

#include <cstdint>
#include <vector>

#include "stereonav/hal/fake/fake_can_bus.h"
#include "stereonav/hal/motor/canopen_protocol.h"

namespace stereonav::hal::test {

inline std::vector<CanFrame> drain(CanBus& bus) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (bus.receive(f) == CanStatus::kOk) out.push_back(f);
  return out;
}

// Two CiA 402 drives behind one endpoint. step() answers what was received and, when `now` passes
// the periods, sends heartbeats (100 ms) and TPDOs (10 ms) while NMT operational.
class FakeCia402Pair {
 public:
  struct Drive {
    std::uint8_t node = 0;
    canopen::NmtState nmt = canopen::NmtState::kPreOperational;
    std::uint16_t statusword = 0x0250;  // switch on disabled
    std::int32_t target = 0;
    std::int32_t position = 0;
    std::vector<std::uint16_t> controlwords;  // every controlword received
    std::vector<std::uint32_t> sdo_writes;    // index << 8 | sub, in order
    std::uint32_t consumer_heartbeat = 0;     // 0x1016:1 as written
  };

  FakeCia402Pair(CanBus& bus, std::uint8_t left, std::uint8_t right) : bus_(bus) {
    d_[0].node = left;
    d_[1].node = right;
  }
  Drive& drive(int i) { return d_[i]; }
  bool silent = false;
  bool abort_sdo = false;  // answer every SDO write with an abort

  void step(std::int64_t now_ns) {
    CanFrame f;
    while (bus_.receive(f) == CanStatus::kOk) handle(f);
    if (silent) return;
    if (now_ns >= next_tpdo_) {
      next_tpdo_ = now_ns + 10'000'000;
      for (auto& d : d_) {
        if (d.nmt != canopen::NmtState::kOperational) continue;
        const std::int32_t vel = (d.statusword & 0x6F) == 0x27 ? d.target : 0;
        d.position += vel / 100;
        bus_.send(canopen::encode_tpdo1(d.node, canopen::Tpdo1{d.statusword, vel}));
        bus_.send(canopen::encode_tpdo2(d.node, d.position));
      }
    }
    if (now_ns >= next_hb_) {
      next_hb_ = now_ns + 100'000'000;
      for (auto& d : d_) bus_.send(canopen::encode_heartbeat(d.node, d.nmt));
    }
  }

 private:
  Drive* find(std::uint8_t node) {
    for (auto& d : d_) {
      if (d.node == node) return &d;
    }
    return nullptr;
  }
  void handle(const CanFrame& f) {
    std::uint8_t n = 0, sub = 0, size = 0;
    std::uint16_t idx = 0;
    std::uint32_t v = 0;
    canopen::NmtCommand cmd;
    canopen::Rpdo1 r;
    if (canopen::decode_nmt(f, &cmd, &n)) {
      for (auto& d : d_) {
        if (n != 0 && n != d.node) continue;
        if (cmd == canopen::NmtCommand::kStart) d.nmt = canopen::NmtState::kOperational;
        if (cmd == canopen::NmtCommand::kEnterPreOperational) d.nmt = canopen::NmtState::kPreOperational;
      }
    } else if (canopen::decode_sdo_download(f, &n, &idx, &sub, &v, &size)) {
      Drive* d = find(n);
      if (d == nullptr) return;
      d->sdo_writes.push_back(static_cast<std::uint32_t>(idx) << 8 | sub);
      if (idx == canopen::kObjConsumerHeartbeatTime && sub == 1) d->consumer_heartbeat = v;
      CanFrame reply = canopen::encode_sdo_reply_ok(n, idx, sub);
      if (abort_sdo) {
        reply.data[0] = 0x80;
        reply.data[7] = 0x06;
        reply.data[6] = 0x02;
      }
      bus_.send(reply);
    } else if (canopen::decode_rpdo1(f, &n, &r)) {
      Drive* d = find(n);
      if (d == nullptr || d->nmt != canopen::NmtState::kOperational) return;
      d->controlwords.push_back(r.controlword);
      d->target = r.target_velocity;
      const std::uint16_t s = d->statusword & 0x6F;
      const bool fault = (d->statusword & 0x4F) == 0x08;
      if (fault) {
        if (r.controlword & 0x80) d->statusword = 0x0250;
        return;
      }
      if ((r.controlword & 0x87) == 0x06 && (s == 0x40 || s == 0x50 || s == 0x60 || s == 0x23 || s == 0x27)) d->statusword = 0x0231;
      if ((r.controlword & 0x8F) == 0x07 && (s == 0x21 || s == 0x27)) d->statusword = 0x0233;
      if ((r.controlword & 0x8F) == 0x0F && (s == 0x23 || s == 0x21)) d->statusword = 0x0237;
      if ((r.controlword & 0x82) == 0x00) d->statusword = 0x0250;  // disable voltage
    }
  }

  CanBus& bus_;
  Drive d_[2];
  std::int64_t next_tpdo_ = 0;
  std::int64_t next_hb_ = 0;
};

}  // namespace stereonav::hal::test
