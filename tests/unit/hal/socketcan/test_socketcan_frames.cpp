// The SocketCAN backend's pure parts: frame conversion, error frames -> bus state, errno -> status.
#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <cerrno>
#include <cmath>

#include "stereonav/hal/socketcan/socketcan_frames.h"

namespace stereonav::hal::socketcan {
namespace {

can_frame error_frame(canid_t classes, std::uint8_t crtl = 0) {
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | classes;
  f.len = CAN_ERR_DLC;
  f.data[1] = crtl;
  return f;
}

TEST(SocketCanFrames, StandardFrameRoundTrips) {
  CanFrame in;
  in.id = 0x00D;  // ODrive node 0, Set_Input_Vel
  in.len = 8;
  for (int i = 0; i < 8; ++i) in.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  can_frame k;
  ASSERT_TRUE(to_kernel(in, k));
  EXPECT_EQ(k.can_id, 0x00DU);
  EXPECT_EQ(k.len, 8);
  CanFrame back;
  from_kernel(k, back);
  EXPECT_EQ(back, in);
}

TEST(SocketCanFrames, ExtendedAndRemoteFlagsMapToKernelBits) {
  CanFrame in;
  in.id = 0x1ABCDE01;
  in.extended = true;
  in.rtr = true;
  can_frame k;
  ASSERT_TRUE(to_kernel(in, k));
  EXPECT_EQ(k.can_id, 0x1ABCDE01U | CAN_EFF_FLAG | CAN_RTR_FLAG);
  CanFrame back;
  from_kernel(k, back);
  EXPECT_TRUE(back.extended);
  EXPECT_TRUE(back.rtr);
  EXPECT_EQ(back.id, 0x1ABCDE01U);
}

TEST(SocketCanFrames, RefusesWhatAClassicBusCannotCarry) {
  can_frame k;
  CanFrame too_long;
  too_long.len = 9;
  EXPECT_FALSE(to_kernel(too_long, k));
  CanFrame wide_standard;
  wide_standard.id = 0x800;  // 12 bits without the extended flag
  EXPECT_FALSE(to_kernel(wide_standard, k));
  CanFrame wide_extended;
  wide_extended.id = 0x20000000;
  wide_extended.extended = true;
  EXPECT_FALSE(to_kernel(wide_extended, k));
}

TEST(SocketCanFrames, OverlongKernelLengthIsClamped) {
  can_frame k{};
  k.can_id = 0x123;
  k.len = 15;  // a corrupt length never overruns CanFrame::data
  CanFrame out;
  from_kernel(k, out);
  EXPECT_EQ(out.len, 8);
}

TEST(SocketCanErrorFrames, BusOffThenRestartReturnsToActive) {
  CanBusState s = CanBusState::kActive;
  CanCounters c;
  apply_error_frame(error_frame(CAN_ERR_BUSOFF), s, c);
  EXPECT_EQ(s, CanBusState::kBusOff);
  EXPECT_EQ(c.bus_off_events, 1U);
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING), s, c);
  EXPECT_EQ(s, CanBusState::kBusOff) << "a warning never takes the bus out of bus-off";
  apply_error_frame(error_frame(CAN_ERR_RESTARTED), s, c);
  EXPECT_EQ(s, CanBusState::kActive);
  EXPECT_EQ(c.error_frames, 3U);
}

TEST(SocketCanErrorFrames, ControllerPassiveWarningAndBackToActive) {
  CanBusState s = CanBusState::kActive;
  CanCounters c;
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING), s, c);
  EXPECT_EQ(s, CanBusState::kErrorWarning);
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE), s, c);
  EXPECT_EQ(s, CanBusState::kErrorPassive);
  EXPECT_EQ(c.error_passive_events, 1U);
  apply_error_frame(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE), s, c);
  EXPECT_EQ(s, CanBusState::kActive);
}

TEST(SocketCanErrorFrames, TxTimeoutIsCountedWithoutChangingState) {
  CanBusState s = CanBusState::kActive;
  CanCounters c;
  apply_error_frame(error_frame(CAN_ERR_TX_TIMEOUT), s, c);
  EXPECT_EQ(s, CanBusState::kActive);
  EXPECT_EQ(c.tx_timeouts, 1U);
}

TEST(SocketCanErrorFrames, RestartAndBusOffInOneFrameLeavesBusOff) {
  CanBusState s = CanBusState::kActive;
  CanCounters c;
  apply_error_frame(error_frame(CAN_ERR_RESTARTED | CAN_ERR_BUSOFF), s, c);
  EXPECT_EQ(s, CanBusState::kBusOff);
}

TEST(SocketCanErrorFrames, ShortControllerFrameIsCountedOnly) {
  CanBusState s = CanBusState::kActive;
  CanCounters c;
  can_frame f = error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  f.len = 1;  // data[1] not present
  apply_error_frame(f, s, c);
  EXPECT_EQ(s, CanBusState::kActive);
  EXPECT_EQ(c.error_frames, 1U);
}

TEST(SocketCanErrno, MapsToTheDocumentedStatuses) {
  EXPECT_EQ(status_for_errno(ENOBUFS), CanStatus::kWouldBlock);
  EXPECT_EQ(status_for_errno(EAGAIN), CanStatus::kWouldBlock);
  EXPECT_EQ(status_for_errno(ENETDOWN), CanStatus::kDown);
  EXPECT_EQ(status_for_errno(ENODEV), CanStatus::kDown);
  EXPECT_EQ(status_for_errno(ENXIO), CanStatus::kDown);
  EXPECT_EQ(status_for_errno(EIO), CanStatus::kError);
  EXPECT_TRUE(interface_gone(ENODEV));
  EXPECT_FALSE(interface_gone(ENETDOWN));
}

}  // namespace
}  // namespace stereonav::hal::socketcan
