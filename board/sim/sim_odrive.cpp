// SimOdrive: a two-axis ODrive as seen on its CAN bus. Its own little-endian codec (not hal/motor's)
// keeps the closed-loop test an independent check of the driver's reading of the protocol.
#include "stereonav/sim/sim_odrive.h"

#include <cmath>
#include <cstring>

namespace stereonav::sim {
namespace {

constexpr std::int64_t kNsPerMs = 1000000;
constexpr std::uint8_t kIdle = 1;
constexpr std::uint8_t kClosedLoop = 8;
constexpr std::uint32_t kErrorInvalidState = 0x1;  // both firmware lines: bit 0 = (INVALID_STATE / INITIALIZING)

std::uint32_t u32_at(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
float f32_at(const std::uint8_t* p) {
  const std::uint32_t u = u32_at(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put_u32(p, u);
}

}  // namespace

SimOdrive::SimOdrive(hal::CanBus& bus, const SimOdriveConfig& config, std::int64_t now_ns)
    : bus_(bus), cfg_(config), now_ns_(now_ns), next_hb_ns_(now_ns), next_enc_ns_(now_ns) {
  for (auto& a : axis_) {
    a.last_feed_ns = now_ns;
    a.watchdog_enabled = cfg_.watchdog_enabled;
    a.watchdog_timeout_s = cfg_.watchdog_timeout_s;
  }
}

// RxSdo: opcode u8 @0 (0 read, 1 write), endpoint u16 @1, value @4. Only the watchdog endpoints
// exist here; a read is answered by TxSdo (reserved @0, endpoint @1, reserved @3, value @4).
void SimOdrive::handle_sdo(int i, const hal::CanFrame& f) {
  SimAxis& a = axis_[i];
  const std::uint16_t ep = static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
  const bool timeout_ep = ep == cfg_.watchdog_timeout_endpoint;
  if (!timeout_ep && ep != cfg_.enable_watchdog_endpoint) {
    ++ignored_;
    return;
  }
  if (f.data[0] == 1) {
    ++a.sdo_writes;
    if (timeout_ep) {
      a.watchdog_timeout_s = f32_at(f.data + 4);
    } else {
      a.watchdog_enabled = f.data[4] != 0;
    }
  } else if (f.data[0] == 0) {
    ++a.sdo_reads;
    hal::CanFrame r;
    r.id = (static_cast<std::uint32_t>(cfg_.node_id[i]) << 5) | 0x05;
    r.len = 8;
    r.data[1] = f.data[1];
    r.data[2] = f.data[2];
    if (timeout_ep) {
      put_f32(r.data + 4, static_cast<float>(a.watchdog_timeout_s));
    } else {
      r.data[4] = a.watchdog_enabled ? 1 : 0;
    }
    bus_.send(r);
  } else {
    ++ignored_;
  }
}

std::uint32_t SimOdrive::watchdog_error_bit() const { return cfg_.firmware_v05 ? 0x00000800u : 0x01000000u; }

void SimOdrive::inject_error(int i, std::uint32_t error_bits) {
  SimAxis& a = axis_[i & 1];
  a.error |= error_bits;
  a.state = kIdle;
  a.input_vel = 0.0;
}

void SimOdrive::handle(const hal::CanFrame& f, std::int64_t now_ns) {
  if (f.extended || f.id > 0x7FF) {
    ++ignored_;
    return;
  }
  const std::uint8_t node = static_cast<std::uint8_t>(f.id >> 5);
  const std::uint8_t cmd = static_cast<std::uint8_t>(f.id & 0x1F);
  int i = -1;
  if (node == cfg_.node_id[0]) i = 0;
  if (node == cfg_.node_id[1]) i = 1;
  if (i < 0) {
    ++ignored_;
    return;
  }
  SimAxis& a = axis_[i];
  if (cfg_.watchdog_fed_by_any_frame) a.last_feed_ns = now_ns;
  switch (cmd) {
    case 0x07:  // Set_Axis_State
      if (f.rtr || f.len < 4) break;
      {
        const std::uint32_t req = u32_at(f.data);
        if (req == kClosedLoop) {
          if (a.error == 0) {
            a.state = kClosedLoop;
            a.last_feed_ns = now_ns;  // the firmware resets the watchdog on arming
          }
        } else if (req == kIdle) {
          a.state = kIdle;
          a.input_vel = 0.0;
        } else {
          a.error |= kErrorInvalidState;  // no calibration sequences in the simulator
          a.state = kIdle;
        }
      }
      return;
    case 0x0B:  // Set_Controller_Mode
      if (f.rtr || f.len < 8) break;
      a.control_mode = u32_at(f.data);
      a.input_mode = u32_at(f.data + 4);
      return;
    case 0x0D:  // Set_Input_Vel
      if (f.rtr || f.len < 8) break;
      {
        const float v = f32_at(f.data);
        if (std::isfinite(v)) a.input_vel = std::fmax(-cfg_.vel_limit_turns_s, std::fmin(cfg_.vel_limit_turns_s, v));
        a.last_feed_ns = now_ns;
        ++a.setpoints;
      }
      return;
    case 0x04:  // RxSdo
      if (f.rtr || f.len != 8) break;
      handle_sdo(i, f);
      return;
    case 0x18:  // Clear_Errors
      a.error = 0;
      return;
    case 0x02:  // Estop
      inject_error(i, cfg_.firmware_v05 ? 0x4000u : 0x02000000u);
      return;
    default:
      break;
  }
  ++ignored_;
}

void SimOdrive::send_heartbeat(int i) {
  const SimAxis& a = axis_[i];
  hal::CanFrame f;
  f.id = (static_cast<std::uint32_t>(cfg_.node_id[i]) << 5) | 0x01;
  f.len = 8;
  put_u32(f.data, a.error);
  f.data[4] = a.state;
  bus_.send(f);
}

void SimOdrive::send_encoder(int i) {
  const SimAxis& a = axis_[i];
  hal::CanFrame f;
  f.id = (static_cast<std::uint32_t>(cfg_.node_id[i]) << 5) | 0x09;
  f.len = 8;
  put_f32(f.data, static_cast<float>(a.pos));
  put_f32(f.data + 4, static_cast<float>(a.vel));
  bus_.send(f);
}

void SimOdrive::step(std::int64_t now_ns) {
  hal::CanFrame f;
  while (bus_.receive(f) == hal::CanStatus::kOk) handle(f, now_ns);

  const double dt = now_ns > now_ns_ ? static_cast<double>(now_ns - now_ns_) * 1e-9 : 0.0;
  now_ns_ = now_ns > now_ns_ ? now_ns : now_ns_;
  for (auto& a : axis_) {
    const std::int64_t wd_ns = static_cast<std::int64_t>(a.watchdog_timeout_s * 1e9);
    if (a.state == kClosedLoop && a.watchdog_enabled && now_ns_ - a.last_feed_ns > wd_ns) {
      a.error |= watchdog_error_bit();
      a.state = kIdle;
    }
    const bool driving = a.state == kClosedLoop && a.control_mode == 2;
    const double target = driving ? a.input_vel : 0.0;
    if (cfg_.velocity_time_constant_s > 0.0) {
      a.vel += (target - a.vel) * (1.0 - std::exp(-dt / cfg_.velocity_time_constant_s));
    } else {
      a.vel = target;
    }
    a.pos += a.vel * dt;
  }
  if (silent_) {
    next_hb_ns_ = now_ns_ + cfg_.heartbeat_period_ms * kNsPerMs;
    next_enc_ns_ = now_ns_ + cfg_.encoder_period_ms * kNsPerMs;
    return;
  }
  if (now_ns_ >= next_hb_ns_) {
    send_heartbeat(0);
    send_heartbeat(1);
    next_hb_ns_ = now_ns_ + cfg_.heartbeat_period_ms * kNsPerMs;
  }
  if (now_ns_ >= next_enc_ns_) {
    send_encoder(0);
    send_encoder(1);
    next_enc_ns_ = now_ns_ + cfg_.encoder_period_ms * kNsPerMs;
  }
}

}  // namespace stereonav::sim
