// UVC payload assembly (USB Video Class 1.5, section 2.4.3.3). A frame ends at EOF, or when a
// payload with the other FID shows that a new frame began; it is passed on only when no payload of
// it was damaged and, for uncompressed formats, it has exactly the expected size.
#include "uvc_payload_assembler.h"

#include <algorithm>
#include <cstring>

namespace stereonav::hal::uvc {
namespace {

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

}  // namespace

const char* to_string(DropReason r) {
  switch (r) {
    case DropReason::kNone: return "none";
    case DropReason::kErrorBit: return "error bit";
    case DropReason::kShort: return "short frame";
    case DropReason::kFidToggle: return "new frame began (FID toggled) before this one was complete";
    case DropReason::kOversized: return "oversized frame";
    case DropReason::kBadHeader: return "bad payload header";
  }
  return "unknown";
}

DropReason check_frame_size(std::size_t bytes, std::size_t expected_bytes, std::size_t capacity, bool saw_eof) {
  if (expected_bytes > 0) {
    if (bytes > expected_bytes) return DropReason::kOversized;
    if (bytes < expected_bytes) return saw_eof ? DropReason::kShort : DropReason::kFidToggle;
    return DropReason::kNone;
  }
  if (bytes == 0) return DropReason::kShort;
  if (bytes > capacity) return DropReason::kOversized;
  return saw_eof ? DropReason::kNone : DropReason::kFidToggle;  // a compressed frame ends only at EOF
}

HeaderResult parse_payload_header(const std::uint8_t* payload, std::size_t size, PayloadHeader* out) {
  if (size < 2) return HeaderResult::kTooShort;
  PayloadHeader h;
  h.length = payload[0];
  h.info = payload[1];
  if (h.length < 2) return HeaderResult::kBadLength;
  if (h.length > size) return HeaderResult::kTooShort;
  // Optional fields in this order: dwPresentationTime (4 bytes), then SCR (4 + 2 bytes).
  const std::size_t needed = 2u + (h.has_pts() ? 4u : 0u) + (h.has_scr() ? 6u : 0u);
  if (h.length < needed) return HeaderResult::kBadLength;
  std::size_t at = 2;
  if (h.has_pts()) {
    h.pts = le32(payload + at);
    at += 4;
  }
  if (h.has_scr()) {
    h.scr_stc = le32(payload + at);
    h.scr_sof = static_cast<std::uint16_t>(payload[at + 4] | payload[at + 5] << 8);
  }
  *out = h;
  return HeaderResult::kOk;
}

PayloadAssembler::PayloadAssembler(std::size_t expected_bytes, std::size_t capacity, FrameSink sink, void* user)
    : expected_(expected_bytes),
      capacity_(std::max(expected_bytes, capacity)),
      buffer_(new std::uint8_t[std::max<std::size_t>(1, std::max(expected_bytes, capacity))]),
      sink_(sink),
      user_(user) {}

void PayloadAssembler::reset() {
  in_frame_ = false;
  have_last_fid_ = false;
  bytes_ = 0;
  damage_ = DropReason::kNone;
}

DropReason PayloadAssembler::end_frame(bool saw_eof) {
  DropReason reason = damage_;
  if (reason == DropReason::kNone) reason = check_frame_size(bytes_, expected_, capacity_, saw_eof);
  in_frame_ = false;
  have_last_fid_ = true;
  last_fid_ = fid_;
  if (reason == DropReason::kNone) {
    ++counters_.frames_ok;
    if (sink_ != nullptr) {
      AssembledFrame f;
      f.data = buffer_.get();
      f.bytes = bytes_;
      f.has_pts = has_pts_;
      f.pts = pts_;
      sink_(user_, f);
    }
    return reason;
  }
  ++counters_.frames_incomplete;
  switch (reason) {
    case DropReason::kErrorBit: ++counters_.dropped_error_bit; break;
    case DropReason::kShort: ++counters_.dropped_short; break;
    case DropReason::kFidToggle: ++counters_.dropped_fid_toggle; break;
    case DropReason::kOversized: ++counters_.dropped_oversized; break;
    case DropReason::kBadHeader: ++counters_.dropped_bad_header; break;
    case DropReason::kNone: break;
  }
  return reason;
}

DropReason PayloadAssembler::push(const std::uint8_t* payload, std::size_t size) {
  ++counters_.payloads;
  PayloadHeader h;
  if (payload == nullptr || parse_payload_header(payload, size, &h) != HeaderResult::kOk) {
    ++counters_.payloads_bad_header;
    // Its data is lost, so the frame in progress cannot be whole any more.
    if (in_frame_ && damage_ == DropReason::kNone) damage_ = DropReason::kBadHeader;
    return DropReason::kNone;
  }
  const std::uint8_t* data = payload + h.length;
  const std::size_t n = size - h.length;

  DropReason dropped = DropReason::kNone;
  if (in_frame_ && h.fid() != fid_) dropped = end_frame(false);
  if (!in_frame_) {
    // Payloads still carrying the FID of the frame that just ended (empty fillers, or data after
    // EOF) belong to no frame; nor do empty payloads before a frame's first data.
    if ((have_last_fid_ && h.fid() == last_fid_) || (n == 0 && !h.eof() && !h.error())) {
      ++counters_.payloads_ignored;
      return dropped;
    }
    in_frame_ = true;
    fid_ = h.fid();
    bytes_ = 0;
    damage_ = DropReason::kNone;
    has_pts_ = false;
    pts_ = 0;
  }
  if (h.has_pts() && !has_pts_) {
    has_pts_ = true;
    pts_ = h.pts;
  }
  if (h.error() && damage_ == DropReason::kNone) damage_ = DropReason::kErrorBit;
  const std::size_t limit = expected_ > 0 ? expected_ : capacity_;
  if (n > 0) {
    if (n > limit - bytes_) {
      if (damage_ == DropReason::kNone) damage_ = DropReason::kOversized;
    } else if (damage_ == DropReason::kNone) {
      std::memcpy(buffer_.get() + bytes_, data, n);
      bytes_ += n;
    }
  }
  if (h.eof()) {
    const DropReason d = end_frame(true);
    if (d != DropReason::kNone) dropped = d;
  }
  return dropped;
}

}  // namespace stereonav::hal::uvc
