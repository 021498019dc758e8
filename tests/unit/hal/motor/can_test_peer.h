// Test helpers for the drive tests: drain a peer endpoint, and a scripted CiA 402 drive pair that
// answers the way CiA 301/402 describe (SDO replies, NMT, controlword transitions, TPDOs, heartbeats).
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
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
    std::vector<std::int32_t> targets;        // every target velocity received, with its controlword
    std::vector<std::uint32_t> sdo_writes;    // index << 8 | sub, in order
    std::uint32_t consumer_heartbeat = 0;     // 0x1016:1 as written
    std::map<std::uint32_t, std::uint32_t> objects;  // index << 8 | sub -> value written
    std::vector<std::uint32_t> sdo_reads;     // index << 8 | sub, in order
  };

  FakeCia402Pair(CanBus& bus, std::uint8_t left, std::uint8_t right) : bus_(bus) {
    d_[0].node = left;
    d_[1].node = right;
  }
  Drive& drive(int i) { return d_[i]; }
  bool silent = false;
  bool abort_sdo = false;  // answer every SDO write with an abort
  std::map<std::uint32_t, std::uint32_t> upload_override;  // index << 8 | sub -> what a read answers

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
      d->objects[static_cast<std::uint32_t>(idx) << 8 | sub] = v;
      if (idx == canopen::kObjConsumerHeartbeatTime && sub == 1) d->consumer_heartbeat = v;
      CanFrame reply = canopen::encode_sdo_reply_ok(n, idx, sub);
      if (abort_sdo) {
        reply.data[0] = 0x80;
        reply.data[7] = 0x06;
        reply.data[6] = 0x02;
      }
      bus_.send(reply);
    } else if (f.id > canopen::kSdoRxBase && f.id <= canopen::kSdoRxBase + 127 && f.len == 8 && f.data[0] == 0x40) {
      Drive* d = find(static_cast<std::uint8_t>(f.id - canopen::kSdoRxBase));
      if (d == nullptr) return;
      const std::uint32_t key = static_cast<std::uint32_t>(f.data[1] | f.data[2] << 8) << 8 | f.data[3];
      d->sdo_reads.push_back(key);
      const auto o = upload_override.find(key);
      const std::uint32_t value = o != upload_override.end() ? o->second : d->objects[key];
      bus_.send(canopen::encode_sdo_upload_reply(d->node, static_cast<std::uint16_t>(key >> 8),
                                                 static_cast<std::uint8_t>(key & 0xFF), value, 4));
    } else if (canopen::decode_rpdo1(f, &n, &r)) {
      Drive* d = find(n);
      if (d == nullptr || d->nmt != canopen::NmtState::kOperational) return;
      d->controlwords.push_back(r.controlword);
      d->targets.push_back(r.target_velocity);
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
      // Quick stop (bit 2 clear, bit 1 set): decelerate, then Switch On Disabled (0x605A = 2).
      if ((r.controlword & 0x86) == 0x02) d->statusword = 0x0250;
    }
  }

  CanBus& bus_;
  Drive d_[2];
  std::int64_t next_tpdo_ = 0;
  std::int64_t next_hb_ = 0;
};

// Two ODrive axes behind one endpoint, spoken to in raw CAN Simple bytes (independent of the
// driver's codec): Set_Axis_State moves the axis (CLOSED_LOOP only without error), RxSdo writes
// are stored and reads answered with a TxSdo of the stored value (unless `answer_sdo` is off or
// `sdo_override` holds a value for that endpoint); heartbeats() sends one heartbeat per axis.
// Every frame received is kept in `received`, in order.
class FakeOdrivePair {
 public:
  struct Axis {
    std::uint8_t node = 0;
    std::uint8_t state = 1;  // IDLE
    std::uint32_t error = 0;
    std::map<std::uint16_t, std::uint32_t> endpoints;  // written by RxSdo
  };
  FakeOdrivePair(CanBus& bus, std::uint8_t left, std::uint8_t right) : bus_(bus) {
    a_[0].node = left;
    a_[1].node = right;
  }
  Axis& axis(int i) { return a_[i]; }
  bool answer_sdo = true;
  std::map<std::uint16_t, std::uint32_t> sdo_override;  // endpoint -> the value reads answer with
  std::vector<CanFrame> received;

  void step() {
    CanFrame f;
    while (bus_.receive(f) == CanStatus::kOk) handle(f);
  }
  void heartbeats() {
    for (const Axis& a : a_) {
      CanFrame f;
      f.id = static_cast<std::uint32_t>(a.node) << 5 | 0x01;
      f.len = 8;
      for (int i = 0; i < 4; ++i) f.data[i] = static_cast<std::uint8_t>(a.error >> (8 * i));
      f.data[4] = a.state;
      bus_.send(f);
    }
  }
  // The frames of one command id sent to one node, in order.
  std::vector<CanFrame> sent_to(std::uint8_t node, std::uint8_t cmd) const {
    std::vector<CanFrame> out;
    for (const CanFrame& f : received) {
      if (!f.extended && (f.id >> 5) == node && (f.id & 0x1F) == cmd) out.push_back(f);
    }
    return out;
  }
  static float vel_of(const CanFrame& f) {
    std::uint32_t u = 0;
    for (int i = 0; i < 4; ++i) u |= static_cast<std::uint32_t>(f.data[i]) << (8 * i);
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  static std::uint32_t u32_of(const CanFrame& f, int at) {
    std::uint32_t u = 0;
    for (int i = 0; i < 4; ++i) u |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
    return u;
  }

 private:
  void handle(const CanFrame& f) {
    received.push_back(f);
    if (f.extended || f.rtr) return;
    Axis* a = nullptr;
    for (Axis& x : a_) {
      if ((f.id >> 5) == x.node) a = &x;
    }
    if (a == nullptr) return;
    const std::uint8_t cmd = f.id & 0x1F;
    if (cmd == 0x07 && f.len >= 4) {
      const std::uint32_t req = u32_of(f, 0);
      if (req == 8 && a->error == 0) a->state = 8;
      if (req == 1) a->state = 1;
    } else if (cmd == 0x18) {
      a->error = 0;
    } else if (cmd == 0x04 && f.len == 8) {
      const std::uint16_t ep = static_cast<std::uint16_t>(f.data[1] | f.data[2] << 8);
      if (f.data[0] == 1) a->endpoints[ep] = u32_of(f, 4);
      if (f.data[0] == 0 && answer_sdo) {
        CanFrame r;
        r.id = static_cast<std::uint32_t>(a->node) << 5 | 0x05;
        r.len = 8;
        r.data[1] = f.data[1];
        r.data[2] = f.data[2];
        const auto o = sdo_override.find(ep);
        const std::uint32_t v = o != sdo_override.end() ? o->second : a->endpoints[ep];
        for (int i = 0; i < 4; ++i) r.data[4 + i] = static_cast<std::uint8_t>(v >> (8 * i));
        bus_.send(r);
      }
    }
  }

  CanBus& bus_;
  Axis a_[2];
};

}  // namespace stereonav::hal::test
