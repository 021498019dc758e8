#include "stereonav/hal/socketcan/socketcan_frames.h"

#include <linux/can/error.h>

#include <cerrno>
#include <cstring>

namespace stereonav::hal::socketcan {

bool to_kernel(const CanFrame& in, can_frame& out) {
  if (in.len > CAN_MAX_DLEN) return false;
  const std::uint32_t mask = in.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  if ((in.id & ~mask) != 0) return false;
  std::memset(&out, 0, sizeof(out));
  out.can_id = in.id | (in.extended ? CAN_EFF_FLAG : 0U) | (in.rtr ? CAN_RTR_FLAG : 0U);
  out.len = in.len;
  std::memcpy(out.data, in.data, in.len);
  return true;
}

void from_kernel(const can_frame& in, CanFrame& out) {
  out = CanFrame{};
  out.extended = (in.can_id & CAN_EFF_FLAG) != 0;
  out.rtr = (in.can_id & CAN_RTR_FLAG) != 0;
  out.id = in.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.len = in.len > CAN_MAX_DLEN ? CAN_MAX_DLEN : in.len;
  std::memcpy(out.data, in.data, out.len);
}

void apply_error_frame(const can_frame& err, CanBusState& state, CanCounters& counters) {
  ++counters.error_frames;
  const canid_t cls = err.can_id & CAN_ERR_MASK;
  if (cls & CAN_ERR_TX_TIMEOUT) ++counters.tx_timeouts;
  if (cls & CAN_ERR_RESTARTED) state = CanBusState::kActive;
  if ((cls & CAN_ERR_CRTL) && err.len >= 2) {
    const std::uint8_t crtl = err.data[1];
    if (crtl & CAN_ERR_CRTL_ACTIVE) {
      if (state != CanBusState::kBusOff) state = CanBusState::kActive;
    } else if (crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      ++counters.error_passive_events;
      if (state != CanBusState::kBusOff) state = CanBusState::kErrorPassive;
    } else if (crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      if (state != CanBusState::kBusOff) state = CanBusState::kErrorWarning;
    }
  }
  // Last, so a frame reporting both a restart and a new bus-off leaves the bus off.
  if (cls & CAN_ERR_BUSOFF) {
    ++counters.bus_off_events;
    state = CanBusState::kBusOff;
  }
}

CanStatus status_for_errno(int err) {
  switch (err) {
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
    case ENOBUFS:  // the interface's tx queue is full: this frame is dropped
      return CanStatus::kWouldBlock;
    case ENETDOWN:
    case ENODEV:
    case ENXIO:  // bound interface index no longer exists (after NETDEV_UNREGISTER)
      return CanStatus::kDown;
    default:
      return CanStatus::kError;
  }
}

bool interface_gone(int err) { return err == ENODEV || err == ENXIO; }

}  // namespace stereonav::hal::socketcan
