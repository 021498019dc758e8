// UVC payload headers and frame assembly (USB Video Class 1.5, section 2.4.3.3) on synthetic
// payload streams: bulk-sized and isochronous-sized payloads, FID toggles, EOF, ERR, PTS/SCR
// fields, short / oversized frames, bad headers, and no allocation per payload.
#include "uvc_payload_assembler.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "stereonav/hal/alloc_guard.h"

namespace stereonav::hal::uvc {
namespace {

using Bytes = std::vector<std::uint8_t>;

// One payload: header (with PTS / SCR when asked) + data.
Bytes payload(bool fid, std::uint8_t flags, const Bytes& data, bool pts = false, bool scr = false,
              std::uint32_t pts_value = 0) {
  Bytes p;
  const std::uint8_t info = static_cast<std::uint8_t>((fid ? bfh::kFid : 0) | flags | bfh::kEoh |
                                                      (pts ? bfh::kPts : 0) | (scr ? bfh::kScr : 0));
  p.push_back(static_cast<std::uint8_t>(2 + (pts ? 4 : 0) + (scr ? 6 : 0)));
  p.push_back(info);
  if (pts) {
    for (int i = 0; i < 4; ++i) p.push_back(static_cast<std::uint8_t>(pts_value >> (8 * i)));
  }
  if (scr) {
    for (std::uint8_t b : {0x11, 0x22, 0x33, 0x44, 0x55, 0x06}) p.push_back(b);
  }
  p.insert(p.end(), data.begin(), data.end());
  return p;
}

Bytes pattern(std::size_t n, std::uint8_t seed) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(seed + 7 * i);
  return b;
}

// Collects complete frames (preallocated, so the sink itself never allocates).
struct Frames {
  static void sink(void* user, const AssembledFrame& f) {
    auto* self = static_cast<Frames*>(user);
    if (self->count < self->store.size()) self->store[self->count].assign(f.data, f.data + f.bytes);
    self->last_bytes = f.bytes;
    self->last_pts = f.pts;
    self->last_has_pts = f.has_pts;
    ++self->count;
  }
  std::vector<Bytes> store = std::vector<Bytes>(8);
  std::size_t count = 0;
  std::size_t last_bytes = 0;
  std::uint32_t last_pts = 0;
  bool last_has_pts = false;
};

// Splits `frame` into payloads of `chunk` data bytes with `fid`, EOF on the last.
void send_frame(PayloadAssembler& a, bool fid, const Bytes& frame, std::size_t chunk, std::uint8_t extra = 0) {
  for (std::size_t at = 0; at < frame.size(); at += chunk) {
    const std::size_t n = std::min(chunk, frame.size() - at);
    const bool last = at + n == frame.size();
    const Bytes p = payload(fid, static_cast<std::uint8_t>((last ? bfh::kEof : 0) | extra),
                            Bytes(frame.begin() + static_cast<long>(at), frame.begin() + static_cast<long>(at + n)));
    a.push(p.data(), p.size());
  }
}

constexpr std::size_t kFrame = 4 * 3 * 2;  // a 4x3 YUYV frame

TEST(UvcPayloadHeader, ParsesLengthBitsAndOptionalFields) {
  PayloadHeader h;
  Bytes p = payload(true, bfh::kEof, {1, 2});
  ASSERT_EQ(parse_payload_header(p.data(), p.size(), &h), HeaderResult::kOk);
  EXPECT_EQ(h.length, 2);
  EXPECT_TRUE(h.fid());
  EXPECT_TRUE(h.eof());
  EXPECT_FALSE(h.has_pts());
  EXPECT_FALSE(h.error());

  p = payload(false, bfh::kErr | bfh::kSti, {}, true, true, 0xA1B2C3D4u);
  ASSERT_EQ(parse_payload_header(p.data(), p.size(), &h), HeaderResult::kOk);
  EXPECT_EQ(h.length, 12);
  EXPECT_FALSE(h.fid());
  EXPECT_TRUE(h.error());
  EXPECT_TRUE(h.still());
  EXPECT_EQ(h.pts, 0xA1B2C3D4u);  // little-endian on the wire
  EXPECT_EQ(h.scr_stc, 0x44332211u);
  EXPECT_EQ(h.scr_sof, 0x0655);
}

TEST(UvcPayloadHeader, RefusesBadLengths) {
  PayloadHeader h;
  const std::uint8_t one[] = {2};
  EXPECT_EQ(parse_payload_header(one, 1, &h), HeaderResult::kTooShort);
  const std::uint8_t hle1[] = {1, 0x80, 0};
  EXPECT_EQ(parse_payload_header(hle1, 3, &h), HeaderResult::kBadLength);
  const std::uint8_t beyond[] = {12, 0x80, 0, 0};
  EXPECT_EQ(parse_payload_header(beyond, 4, &h), HeaderResult::kTooShort);
  const std::uint8_t pts_no_room[] = {2, 0x80 | bfh::kPts, 0, 0, 0, 0};  // PTS announced, HLE 2
  EXPECT_EQ(parse_payload_header(pts_no_room, 6, &h), HeaderResult::kBadLength);
  const std::uint8_t scr_no_room[] = {6, 0x80 | bfh::kPts | bfh::kScr, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(parse_payload_header(scr_no_room, 12, &h), HeaderResult::kBadLength);
}

TEST(UvcFrameSizeRule, AppliesToFramesLibuvcAssembledToo) {
  // YUYV 4x3: exactly 24 bytes.
  EXPECT_EQ(check_frame_size(24, 24, 24, true), DropReason::kNone);
  EXPECT_EQ(check_frame_size(24, 24, 24, false), DropReason::kNone);
  EXPECT_EQ(check_frame_size(20, 24, 24, true), DropReason::kShort);
  EXPECT_EQ(check_frame_size(20, 24, 24, false), DropReason::kFidToggle);
  EXPECT_EQ(check_frame_size(28, 24, 24, true), DropReason::kOversized);
  // Compressed: 1..capacity, at EOF only.
  EXPECT_EQ(check_frame_size(0, 0, 100, true), DropReason::kShort);
  EXPECT_EQ(check_frame_size(100, 0, 100, true), DropReason::kNone);
  EXPECT_EQ(check_frame_size(101, 0, 100, true), DropReason::kOversized);
  EXPECT_EQ(check_frame_size(50, 0, 100, false), DropReason::kFidToggle);
  EXPECT_STREQ(to_string(DropReason::kErrorBit), "error bit");
}

TEST(UvcPayloadAssembler, BulkPayloadsMakeOneFrame) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes f = pattern(kFrame, 3);
  send_frame(a, false, f, 10);  // 10 + 10 + 4
  ASSERT_EQ(got.count, 1u);
  EXPECT_EQ(got.store[0], f);
  EXPECT_EQ(a.counters().frames_ok, 1u);
  EXPECT_EQ(a.counters().frames_incomplete, 0u);
  EXPECT_EQ(a.counters().payloads, 3u);
}

TEST(UvcPayloadAssembler, IsochronousStreamWithEmptyPayloadsAndTogglingFid) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  bool fid = false;
  for (int i = 0; i < 3; ++i) {
    const Bytes f = pattern(kFrame, static_cast<std::uint8_t>(i * 40));
    // Empty header-only payloads before, between and after the data, as isochronous streams send.
    const Bytes empty = payload(fid, 0, {});
    a.push(empty.data(), empty.size());
    for (std::size_t at = 0; at < kFrame; at += 3) {
      const Bytes p = payload(fid, at + 3 == kFrame ? bfh::kEof : 0,
                              Bytes(f.begin() + static_cast<long>(at), f.begin() + static_cast<long>(at + 3)), at == 0,
                              at == 0, 1000u + static_cast<std::uint32_t>(i));
      a.push(p.data(), p.size());
      a.push(empty.data(), empty.size());  // same FID, no data: neither damages nor ends the frame
    }
    EXPECT_EQ(got.store[static_cast<std::size_t>(i)], f) << i;
    EXPECT_TRUE(got.last_has_pts);
    EXPECT_EQ(got.last_pts, 1000u + static_cast<std::uint32_t>(i));
    fid = !fid;
  }
  EXPECT_EQ(got.count, 3u);
  EXPECT_EQ(a.counters().frames_ok, 3u);
  EXPECT_EQ(a.counters().frames_incomplete, 0u);
  EXPECT_GT(a.counters().payloads_ignored, 0u);
}

TEST(UvcPayloadAssembler, ErrorBitDropsTheFrame) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes f = pattern(kFrame, 1);
  const Bytes p1 = payload(false, 0, Bytes(f.begin(), f.begin() + 12));
  const Bytes p2 = payload(false, bfh::kErr, Bytes(f.begin() + 12, f.begin() + 20));
  const Bytes p3 = payload(false, bfh::kEof, Bytes(f.begin() + 20, f.end()));
  EXPECT_EQ(a.push(p1.data(), p1.size()), DropReason::kNone);
  EXPECT_EQ(a.push(p2.data(), p2.size()), DropReason::kNone);
  EXPECT_EQ(a.push(p3.data(), p3.size()), DropReason::kErrorBit);
  EXPECT_EQ(got.count, 0u);
  send_frame(a, true, f, 24);  // the next frame is fine
  EXPECT_EQ(got.count, 1u);
  EXPECT_EQ(a.counters().frames_ok, 1u);
  EXPECT_EQ(a.counters().frames_incomplete, 1u);
  EXPECT_EQ(a.counters().dropped_error_bit, 1u);
}

TEST(UvcPayloadAssembler, ShortFrameAtEofIsDropped) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes p = payload(false, bfh::kEof, pattern(kFrame - 2, 0));
  EXPECT_EQ(a.push(p.data(), p.size()), DropReason::kShort);
  EXPECT_EQ(got.count, 0u);
  EXPECT_EQ(a.counters().dropped_short, 1u);
  // An EOF with no data at all is a short (empty) frame too.
  const Bytes e = payload(true, bfh::kEof, {});
  EXPECT_EQ(a.push(e.data(), e.size()), DropReason::kShort);
  EXPECT_EQ(a.counters().dropped_short, 2u);
}

TEST(UvcPayloadAssembler, FidToggleMidFrameDropsTheOldFrameAndStartsTheNew) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes half = payload(false, 0, pattern(kFrame / 2, 9));
  a.push(half.data(), half.size());
  const Bytes f = pattern(kFrame, 50);
  const Bytes first = payload(true, 0, Bytes(f.begin(), f.begin() + 8));
  EXPECT_EQ(a.push(first.data(), first.size()), DropReason::kFidToggle);
  const Bytes rest = payload(true, bfh::kEof, Bytes(f.begin() + 8, f.end()));
  EXPECT_EQ(a.push(rest.data(), rest.size()), DropReason::kNone);
  ASSERT_EQ(got.count, 1u);
  EXPECT_EQ(got.store[0], f);
  EXPECT_EQ(a.counters().dropped_fid_toggle, 1u);
  EXPECT_EQ(a.counters().frames_ok, 1u);
}

TEST(UvcPayloadAssembler, FullFrameEndedByFidToggleWithoutEofIsComplete) {
  // Some cameras never set EOF; the FID toggle ends their frames.
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes f = pattern(kFrame, 5);
  const Bytes whole = payload(false, 0, f);
  a.push(whole.data(), whole.size());
  EXPECT_EQ(got.count, 0u);
  const Bytes next = payload(true, 0, pattern(4, 0));
  EXPECT_EQ(a.push(next.data(), next.size()), DropReason::kNone);
  ASSERT_EQ(got.count, 1u);
  EXPECT_EQ(got.store[0], f);
}

TEST(UvcPayloadAssembler, OversizedFrameIsDroppedWithoutOverflow) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes p1 = payload(false, 0, pattern(kFrame - 4, 0));
  const Bytes p2 = payload(false, bfh::kEof, pattern(8, 0));  // 4 bytes too many
  a.push(p1.data(), p1.size());
  EXPECT_EQ(a.push(p2.data(), p2.size()), DropReason::kOversized);
  EXPECT_EQ(got.count, 0u);
  EXPECT_EQ(a.counters().dropped_oversized, 1u);
}

TEST(UvcPayloadAssembler, DataAfterEofWithTheSameFidIsIgnored) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  send_frame(a, false, pattern(kFrame, 0), kFrame);
  const Bytes stray = payload(false, 0, pattern(6, 0));
  a.push(stray.data(), stray.size());
  const Bytes stray_eof = payload(false, bfh::kEof, {});
  a.push(stray_eof.data(), stray_eof.size());
  EXPECT_EQ(a.counters().payloads_ignored, 2u);
  EXPECT_EQ(a.counters().frames_incomplete, 0u);
  send_frame(a, true, pattern(kFrame, 1), 7);
  EXPECT_EQ(got.count, 2u);
}

TEST(UvcPayloadAssembler, BadHeaderMidFrameDropsTheFrame) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  const Bytes p1 = payload(false, 0, pattern(12, 0));
  a.push(p1.data(), p1.size());
  const std::uint8_t bad[] = {40, 0x80, 1, 2, 3};  // HLE beyond the payload
  a.push(bad, sizeof bad);
  const Bytes p2 = payload(false, bfh::kEof, pattern(12, 0));
  EXPECT_EQ(a.push(p2.data(), p2.size()), DropReason::kBadHeader);
  EXPECT_EQ(a.counters().payloads_bad_header, 1u);
  EXPECT_EQ(a.counters().dropped_bad_header, 1u);
  EXPECT_EQ(got.count, 0u);
}

TEST(UvcPayloadAssembler, CompressedFramesOfAnySizeUpToCapacity) {
  Frames got;
  PayloadAssembler a(0, 100, &Frames::sink, &got);
  send_frame(a, false, pattern(37, 0), 16);
  send_frame(a, true, pattern(100, 1), 30);
  EXPECT_EQ(got.count, 2u);
  EXPECT_EQ(got.store[0].size(), 37u);
  send_frame(a, false, pattern(101, 2), 30);  // over capacity
  EXPECT_EQ(a.counters().dropped_oversized, 1u);
  // Without EOF a compressed frame's end is unknown: cut by a FID toggle, it is dropped.
  const Bytes part = payload(true, 0, pattern(20, 0));
  a.push(part.data(), part.size());
  const Bytes next = payload(false, 0, pattern(20, 0));
  EXPECT_EQ(a.push(next.data(), next.size()), DropReason::kFidToggle);
  EXPECT_EQ(got.count, 2u);
}

TEST(UvcPayloadAssembler, EveryEndedFrameIsCountedOnce) {
  Frames got;
  PayloadAssembler a(kFrame, 0, &Frames::sink, &got);
  bool fid = false;
  int ended = 0;
  for (int i = 0; i < 30; ++i, fid = !fid) {
    const Bytes f = pattern(kFrame, static_cast<std::uint8_t>(i));
    switch (i % 4) {
      case 0: send_frame(a, fid, f, 5); break;                   // ok
      case 1: send_frame(a, fid, f, 5, bfh::kErr); break;        // error bit
      case 2: send_frame(a, fid, Bytes(f.begin(), f.begin() + 10), 5); break;  // short
      case 3: send_frame(a, fid, f, 24); break;                  // ok
    }
    ++ended;
  }
  const AssemblerCounters& c = a.counters();
  EXPECT_EQ(c.frames_ok + c.frames_incomplete, static_cast<std::uint64_t>(ended));
  EXPECT_EQ(c.frames_incomplete, c.dropped_error_bit + c.dropped_short + c.dropped_fid_toggle + c.dropped_oversized +
                                     c.dropped_bad_header);
  EXPECT_EQ(c.frames_ok, 15u);
  EXPECT_EQ(c.dropped_error_bit, 8u);
  EXPECT_EQ(c.dropped_short, 7u);
}

TEST(UvcPayloadAssembler, NoAllocationPerPayload) {
  ASSERT_TRUE(alloc_guard::active());
  constexpr std::size_t kBig = 640 * 480 * 2;
  Frames got;
  got.store.clear();  // count only: no copies
  PayloadAssembler a(kBig, 0, &Frames::sink, &got);
  // Payloads built before counting: 3 KiB isochronous-sized packets, the last with EOF, plus a damaged frame.
  std::vector<Bytes> stream;
  for (int f = 0; f < 4; ++f) {
    const bool fid = (f % 2) != 0;
    for (std::size_t at = 0; at < kBig; at += 3060) {
      const std::size_t n = std::min<std::size_t>(3060, kBig - at);
      const std::uint8_t flags = static_cast<std::uint8_t>((at + n == kBig ? bfh::kEof : 0) | (f == 2 && at == 0 ? bfh::kErr : 0));
      stream.push_back(payload(fid, flags, Bytes(n, static_cast<std::uint8_t>(f)), at == 0, at == 0, 7));
    }
  }
  alloc_guard::Scope scope;
  for (const Bytes& p : stream) a.push(p.data(), p.size());
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(got.count, 3u);
  EXPECT_EQ(a.counters().frames_ok, 3u);
  EXPECT_EQ(a.counters().dropped_error_bit, 1u);
}

}  // namespace
}  // namespace stereonav::hal::uvc
