// CANopen codec against the frame layouts of CiA 301 (NMT, heartbeat, SDO expedited, EMCY, PDO)
// and CiA 402 (statusword states); docs/can.md lists them.
#include <gtest/gtest.h>

#include <vector>

#include "stereonav/hal/motor/canopen_protocol.h"

namespace stereonav::hal::canopen {
namespace {

std::vector<int> bytes(const CanFrame& f) { return std::vector<int>(f.data, f.data + f.len); }

CanFrame make(std::uint32_t id, std::vector<std::uint8_t> d) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) f.data[i] = d[i];
  return f;
}

TEST(CanopenProtocol, NmtStartAllNodesIs000_0100) {
  const CanFrame f = encode_nmt(NmtCommand::kStart, 0);
  EXPECT_EQ(f.id, 0x000u);
  EXPECT_EQ(bytes(f), (std::vector<int>{0x01, 0x00}));
  const CanFrame g = encode_nmt(NmtCommand::kEnterPreOperational, 5);
  EXPECT_EQ(bytes(g), (std::vector<int>{0x80, 0x05}));
  NmtCommand c;
  std::uint8_t n;
  ASSERT_TRUE(decode_nmt(g, &c, &n));
  EXPECT_EQ(c, NmtCommand::kEnterPreOperational);
  EXPECT_EQ(n, 5);
}

TEST(CanopenProtocol, HeartbeatIs700PlusNodeWithState) {
  EXPECT_EQ(encode_heartbeat(0x7F, NmtState::kOperational), make(0x77F, {0x05}));
  std::uint8_t n;
  NmtState s;
  ASSERT_TRUE(decode_heartbeat(make(0x701, {0x00}), &n, &s));  // boot-up message
  EXPECT_EQ(n, 1);
  EXPECT_EQ(s, NmtState::kBootUp);
  ASSERT_TRUE(decode_heartbeat(make(0x702, {0x7F}), &n, &s));
  EXPECT_EQ(s, NmtState::kPreOperational);
  EXPECT_FALSE(decode_heartbeat(make(0x702, {0x33}), &n, &s));
  EXPECT_FALSE(decode_heartbeat(make(0x700, {0x05}), &n, &s));  // node 0 does not exist
}

TEST(CanopenProtocol, SdoExpeditedDownloadCommandBytes) {
  // Write 0x6060:00 = 3 (1 byte) on node 1: 601 # 2F 60 60 00 03 00 00 00.
  EXPECT_EQ(encode_sdo_download(1, 0x6060, 0, 3, 1), make(0x601, {0x2F, 0x60, 0x60, 0x00, 0x03, 0, 0, 0}));
  // 0x1017:00 = 100 ms (2 bytes): 2B 17 10 00 64 00 00 00.
  EXPECT_EQ(encode_sdo_download(2, 0x1017, 0, 100, 2), make(0x602, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}));
  // 0x1016:01 = node 0x7F, 250 ms (4 bytes): 23 16 10 01 FA 00 7F 00.
  EXPECT_EQ(encode_sdo_download(1, 0x1016, 1, 0x007F00FAu, 4),
            make(0x601, {0x23, 0x16, 0x10, 0x01, 0xFA, 0x00, 0x7F, 0x00}));
  // 3 bytes: 0x27; value bytes beyond the size are zero.
  EXPECT_EQ(encode_sdo_download(1, 0x2000, 0, 0xFF123456u, 3).data[0], 0x27);
  EXPECT_EQ(encode_sdo_download(1, 0x2000, 0, 0xFF123456u, 3).data[7], 0x00);
  std::uint8_t n, sub, size;
  std::uint16_t idx;
  std::uint32_t v;
  ASSERT_TRUE(decode_sdo_download(make(0x601, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0xEE, 0xEE}), &n, &idx, &sub, &v, &size));
  EXPECT_EQ(idx, 0x1017);
  EXPECT_EQ(size, 2);
  EXPECT_EQ(v, 100u);
}

TEST(CanopenProtocol, SdoRepliesOkAndAbort) {
  std::uint8_t n;
  SdoReply r;
  ASSERT_TRUE(decode_sdo_reply(make(0x581, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}), &n, &r));
  EXPECT_EQ(n, 1);
  EXPECT_EQ(r.kind, SdoReply::Kind::kDownloadOk);
  EXPECT_EQ(r.index, 0x6060);
  // Abort 0x06020000 "object does not exist in the object dictionary".
  ASSERT_TRUE(decode_sdo_reply(make(0x582, {0x80, 0x60, 0x60, 0x00, 0x00, 0x00, 0x02, 0x06}), &n, &r));
  EXPECT_EQ(r.kind, SdoReply::Kind::kAbort);
  EXPECT_EQ(r.abort_code, 0x06020000u);
  EXPECT_FALSE(decode_sdo_reply(make(0x581, {0x60, 0x60, 0x60}), &n, &r));
}

TEST(CanopenProtocol, EmcyLayout) {
  // 0x8130: "life guard error or heartbeat error" (CiA 301), error register bit 4 (communication).
  std::uint8_t n;
  Emcy e;
  ASSERT_TRUE(decode_emcy(make(0x081, {0x30, 0x81, 0x11, 1, 2, 3, 4, 5}), &n, &e));
  EXPECT_EQ(n, 1);
  EXPECT_EQ(e.error_code, 0x8130);
  EXPECT_EQ(e.error_register, 0x11);
  EXPECT_FALSE(decode_emcy(make(0x080, {}), &n, &e));  // that id is SYNC
  EXPECT_EQ(encode_sync(), make(0x080, {}));
}

TEST(CanopenProtocol, PdosAsMapped) {
  // RPDO1: controlword 0x000F, target velocity -1000 (0xFFFFFC18).
  EXPECT_EQ(encode_rpdo1(1, Rpdo1{0x000F, -1000}), make(0x201, {0x0F, 0x00, 0x18, 0xFC, 0xFF, 0xFF}));
  std::uint8_t n;
  Tpdo1 t;
  ASSERT_TRUE(decode_tpdo1(make(0x182, {0x37, 0x06, 0xE8, 0x03, 0x00, 0x00}), &n, &t));
  EXPECT_EQ(n, 2);
  EXPECT_EQ(t.statusword, 0x0637);
  EXPECT_EQ(t.velocity_actual, 1000);
  std::int32_t pos;
  ASSERT_TRUE(decode_tpdo2(make(0x281, {0xFF, 0xFF, 0xFF, 0xFF}), &n, &pos));
  EXPECT_EQ(pos, -1);
}

TEST(CanopenProtocol, StatuswordStatesPerCia402) {
  EXPECT_EQ(decode_statusword(0x0000), Cia402State::kNotReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0250), Cia402State::kSwitchOnDisabled);
  EXPECT_EQ(decode_statusword(0x0231), Cia402State::kReadyToSwitchOn);
  EXPECT_EQ(decode_statusword(0x0233), Cia402State::kSwitchedOn);
  EXPECT_EQ(decode_statusword(0x0237), Cia402State::kOperationEnabled);
  EXPECT_EQ(decode_statusword(0x0217), Cia402State::kQuickStopActive);
  EXPECT_EQ(decode_statusword(0x021F), Cia402State::kFaultReactionActive);
  EXPECT_EQ(decode_statusword(0x0218), Cia402State::kFault);
  EXPECT_EQ(kCwShutdown, 0x06);
  EXPECT_EQ(kCwSwitchOn, 0x07);
  EXPECT_EQ(kCwEnableOperation, 0x0F);
  EXPECT_EQ(kCwFaultReset, 0x80);
}

}  // namespace
}  // namespace stereonav::hal::canopen
