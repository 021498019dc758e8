// Pure pieces of the SocketCAN backend, kept apart so the host's unit tests can check them on a
// kernel without AF_CAN: frame conversion, the error-frame decoder and the errno -> status mapping.
// Error-frame layout: linux/can/error.h (class bits in can_id, controller detail in data[1]).
#pragma once

#include <linux/can.h>

#include <cstdint>

#include "stereonav/hal/can_bus.h"

namespace stereonav::hal::socketcan {

// The error classes the bus subscribes to with CAN_RAW_ERR_FILTER.
constexpr can_err_mask_t kErrorMask = 0x00000001U /* CAN_ERR_TX_TIMEOUT */ |
                                      0x00000004U /* CAN_ERR_CRTL */ |
                                      0x00000040U /* CAN_ERR_BUSOFF */ |
                                      0x00000100U /* CAN_ERR_RESTARTED */;

// hal::CanFrame -> struct can_frame. false when the frame cannot be put on a classic CAN bus
// (len > 8, identifier wider than 11 / 29 bits): nothing is sent and the caller counts an error.
bool to_kernel(const CanFrame& in, can_frame& out);

// struct can_frame (a data or remote frame, not an error frame) -> hal::CanFrame. len is clamped to 8.
void from_kernel(const can_frame& in, CanFrame& out);

// Applies one error frame (can_id has CAN_ERR_FLAG) to the bus state and counters:
// bus-off -> kBusOff; controller passive/warning -> kErrorPassive/kErrorWarning (never out of
// bus-off); restarted or "back to error active" -> kActive; tx timeout counted.
void apply_error_frame(const can_frame& err, CanBusState& state, CanCounters& counters);

// What a failed send()/recv() errno means for the caller (see the CanStatus comments).
CanStatus status_for_errno(int err);

// True when the errno means the interface itself is gone (removed, renamed): only a re-open by name helps.
bool interface_gone(int err);

}  // namespace stereonav::hal::socketcan
