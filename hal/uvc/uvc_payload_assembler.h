// UVC video payloads -> frames. A UVC camera sends each frame as a run of payloads (one per bulk
// transfer chunk or isochronous packet), each starting with the payload header of the USB Video
// Class 1.5 specification, section 2.4.3.3 "Video and Still Image Payload Headers". This unit parses
// those headers and assembles the payload data into one preallocated frame buffer, refusing damaged
// frames. It allocates only in its constructor.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

namespace stereonav::hal::uvc {

// bmHeaderInfo (the header's second byte; the spec's "BFH") bits, UVC 1.5 section 2.4.3.3.
namespace bfh {
constexpr std::uint8_t kFid = 0x01;  // frame identifier: toggles at the start of each new frame
constexpr std::uint8_t kEof = 0x02;  // end of frame: the last payload of this frame
constexpr std::uint8_t kPts = 0x04;  // a 4-byte presentation time stamp follows
constexpr std::uint8_t kScr = 0x08;  // a 6-byte source clock reference follows (after PTS)
constexpr std::uint8_t kRes = 0x10;  // payload-specific / reserved
constexpr std::uint8_t kSti = 0x20;  // still image
constexpr std::uint8_t kErr = 0x40;  // error in this payload's data (the device's stream error code says which)
constexpr std::uint8_t kEoh = 0x80;  // end of header
}  // namespace bfh

struct PayloadHeader {
  std::uint8_t length = 0;  // bHeaderLength (the spec's "HLE"), bytes, including itself
  std::uint8_t info = 0;    // bmHeaderInfo
  bool fid() const { return (info & bfh::kFid) != 0; }
  bool eof() const { return (info & bfh::kEof) != 0; }
  bool has_pts() const { return (info & bfh::kPts) != 0; }
  bool has_scr() const { return (info & bfh::kScr) != 0; }
  bool still() const { return (info & bfh::kSti) != 0; }
  bool error() const { return (info & bfh::kErr) != 0; }
  std::uint32_t pts = 0;      // dwPresentationTime, device clock ticks (little-endian on the wire)
  std::uint32_t scr_stc = 0;  // SCR: source time clock
  std::uint16_t scr_sof = 0;  // SCR: 1 kHz USB SOF token counter (11 bits used)
};

enum class HeaderResult : std::uint8_t {
  kOk,
  kTooShort,     // fewer than 2 bytes, or fewer bytes than bHeaderLength
  kBadLength,    // bHeaderLength < 2, or too small for the PTS / SCR fields its bits announce
};

// Parses the header at the start of a payload of `size` bytes.
HeaderResult parse_payload_header(const std::uint8_t* payload, std::size_t size, PayloadHeader* out);

// Why a frame was dropped.
enum class DropReason : std::uint8_t {
  kNone,
  kErrorBit,   // a payload of the frame had the ERR bit set
  kShort,      // EOF came before the expected number of bytes (uncompressed formats), or no data
  kFidToggle,  // a payload with the other FID arrived first: a new frame began, this one is short
  kOversized,  // more data than the expected size (uncompressed) or than the buffer (compressed)
  kBadHeader,  // a payload of the frame had an unparsable header: its data is lost
};

const char* to_string(DropReason r);

// The size rule for a frame that ended (at EOF when `saw_eof`, else at a FID toggle): exactly
// `expected_bytes` for uncompressed formats (> 0), 1..capacity bytes ending at EOF for compressed
// ones (expected_bytes 0). Shared by the assembler and by the check of frames libuvc assembled.
DropReason check_frame_size(std::size_t bytes, std::size_t expected_bytes, std::size_t capacity, bool saw_eof);

struct AssemblerCounters {
  std::uint64_t payloads = 0;
  std::uint64_t payloads_bad_header = 0;
  std::uint64_t payloads_ignored = 0;  // empty payloads between frames, stray data after EOF
  std::uint64_t frames_ok = 0;
  std::uint64_t frames_incomplete = 0;  // the sum of the reasons below
  std::uint64_t dropped_error_bit = 0;
  std::uint64_t dropped_short = 0;
  std::uint64_t dropped_fid_toggle = 0;
  std::uint64_t dropped_oversized = 0;
  std::uint64_t dropped_bad_header = 0;
};

// A complete frame, handed to the sink while it is in the assembler's buffer (valid only during
// the call: copy it out).
struct AssembledFrame {
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;
  bool has_pts = false;
  std::uint32_t pts = 0;  // of the frame's first payload carrying one
};
using FrameSink = void (*)(void* user, const AssembledFrame& frame);

class PayloadAssembler {
 public:
  // `expected_bytes` > 0: an uncompressed format (YUYV: width * height * 2): a frame is complete
  // only with exactly that many bytes. 0: a compressed format: any non-empty frame up to
  // `capacity` bytes. The buffer is max(expected_bytes, capacity) bytes, allocated here only.
  // `sink` is called for every complete frame, from push().
  PayloadAssembler(std::size_t expected_bytes, std::size_t capacity, FrameSink sink, void* user);

  // Feeds one payload (header + data). Never allocates. Returns the reason when this payload made
  // a frame be dropped (an ERR frame ends, a FID toggle cuts one short, ...), else kNone.
  DropReason push(const std::uint8_t* payload, std::size_t size);

  // Drops a frame in progress without counting it (stream restart).
  void reset();
  const AssemblerCounters& counters() const { return counters_; }

 private:
  DropReason end_frame(bool saw_eof);

  std::size_t expected_;
  std::size_t capacity_;
  std::unique_ptr<std::uint8_t[]> buffer_;
  FrameSink sink_;
  void* user_;
  AssemblerCounters counters_;

  bool in_frame_ = false;
  bool fid_ = false;            // FID of the frame in progress
  bool have_last_fid_ = false;  // a frame ended at EOF and its FID is remembered
  bool last_fid_ = false;
  std::size_t bytes_ = 0;
  DropReason damage_ = DropReason::kNone;
  bool has_pts_ = false;
  std::uint32_t pts_ = 0;
};

}  // namespace stereonav::hal::uvc
