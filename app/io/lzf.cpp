// LZF decompressor and hash-table compressor, written from the format description (see
// docs/formats-pcd.md): a stream of literal runs and back references, no header, no checksum.
#include "stereonav/io/lzf.h"

#include <cstring>
#include <memory>

namespace stereonav::io {

namespace {

// Control byte layout: top 3 bits 0 = literal run of (ctrl + 1) bytes; otherwise a back reference
// whose length field is the top 3 bits (7 = "one more length byte follows") and whose offset is
// the low 5 bits then one more byte.
constexpr unsigned kLiteralLimit = 1u << 5;  // ctrl < 32: literal run
constexpr unsigned kLongLength = 7;          // length field value that needs an extra byte

constexpr unsigned kHashBits = 14;
constexpr std::size_t kHashSize = std::size_t{1} << kHashBits;

inline std::uint32_t hash3(const std::uint8_t* p) {
  const std::uint32_t v = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
  // Multiplicative (Fibonacci) hashing: the top bits of the product mix all three bytes.
  return (v * 2654435761u) >> (32 - kHashBits);
}

}  // namespace

std::size_t lzf_decompress(const std::uint8_t* in, std::size_t in_len, std::uint8_t* out,
                           std::size_t out_cap) {
  if (in == nullptr || out == nullptr) return 0;
  std::size_t ip = 0;
  std::size_t op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < kLiteralLimit) {
      const std::size_t run = ctrl + 1;
      if (run > in_len - ip) return 0;    // stream ends inside the literal run
      if (run > out_cap - op) return 0;   // output would overflow
      if (in_len - ip >= kLzfMaxLiteral && out_cap - op >= kLzfMaxLiteral) {
        // Fixed-size copy (two vector moves) instead of a variable-length memcpy call; the bytes
        // past the run are inside both buffers and get overwritten by what follows.
        std::memcpy(out + op, in + ip, kLzfMaxLiteral);
      } else {
        std::memcpy(out + op, in + ip, run);
      }
      ip += run;
      op += run;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == kLongLength) {
      if (ip >= in_len) return 0;
      len += in[ip++];
    }
    if (ip >= in_len) return 0;
    const std::size_t back = ((std::size_t{ctrl} & 0x1f) << 8) + in[ip++] + 1;
    len += 2;
    if (back > op) return 0;            // reference before the start of the output
    if (len > out_cap - op) return 0;   // output would overflow
    std::uint8_t* dst = out + op;
    const std::uint8_t* ref = dst - back;
    op += len;
    constexpr std::size_t kChunk = 16;
    if (out_cap - (op - len) >= len + kChunk) {
      // Fast path, with room for one chunk of overshoot. out[j] = out[j - back] also holds for
      // any multiple of back as the distance once the first copies exist, so a short period (a run
      // of repeated NaNs has back = 4) is widened to a distance >= 16 after a few byte copies, and
      // the rest goes in 16-byte chunks that never overlap their source.
      std::size_t dist = back;
      std::size_t done = 0;
      if (back < kChunk) {
        dist = back * ((kChunk + back - 1) / back);
        const std::size_t head = dist - back < len ? dist - back : len;
        for (; done < head; ++done) dst[done] = ref[done];
      }
      for (; done < len; done += kChunk) std::memcpy(dst + done, dst + done - dist, kChunk);
    } else if (back >= len) {
      std::memcpy(dst, ref, len);
    } else {
      // Overlapping copy near the end of the output: forward byte by byte, so each byte reads
      // what was just written.
      for (std::size_t i = 0; i < len; ++i) dst[i] = ref[i];
    }
  }
  return op;
}

std::size_t lzf_compress(const std::uint8_t* in, std::size_t in_len, std::uint8_t* out,
                         std::size_t out_cap) {
  if (in == nullptr || out == nullptr || in_len == 0) return 0;
  // The table stores 32-bit positions: refuse inputs they could not address rather than emit
  // references computed from wrapped positions.
  if (in_len >= 0xffffffffu) return 0;
  // Positions + 1 of the last occurrence of each 3-byte hash; 0 = none yet.
  std::unique_ptr<std::uint32_t[]> table(new std::uint32_t[kHashSize]());

  std::size_t ip = 0;
  std::size_t op = 0;
  std::size_t ctrl_pos = op++;  // placeholder for the current literal run's control byte
  std::size_t lit = 0;          // bytes in the current literal run

  auto put_literal = [&](std::uint8_t b) -> bool {
    if (op >= out_cap) return false;
    out[op++] = b;
    if (++lit == kLzfMaxLiteral) {
      out[ctrl_pos] = static_cast<std::uint8_t>(lit - 1);
      ctrl_pos = op++;
      lit = 0;
    }
    return true;
  };

  while (ip + 2 < in_len) {
    const std::uint32_t h = hash3(in + ip);
    const std::size_t cand = table[h];
    table[h] = static_cast<std::uint32_t>(ip + 1);
    if (cand != 0) {
      const std::size_t ref = cand - 1;
      const std::size_t back = ip - ref;  // >= 1: every stored position is behind ip
      if (back <= kLzfMaxOffset && in[ref] == in[ip] && in[ref + 1] == in[ip + 1] &&
          in[ref + 2] == in[ip + 2]) {
        std::size_t max_len = in_len - ip;
        if (max_len > kLzfMaxMatch) max_len = kLzfMaxMatch;
        std::size_t len = 3;
        while (len < max_len && in[ref + len] == in[ip + len]) ++len;

        // Close the literal run (or take back its unused control byte).
        if (lit > 0) {
          out[ctrl_pos] = static_cast<std::uint8_t>(lit - 1);
        } else {
          op = ctrl_pos;
        }
        const std::size_t code_len = len - 2;
        const std::size_t off = back - 1;
        if (code_len < kLongLength) {
          if (out_cap - op < 2) return 0;
          out[op++] = static_cast<std::uint8_t>((code_len << 5) | (off >> 8));
        } else {
          if (out_cap - op < 3) return 0;
          out[op++] = static_cast<std::uint8_t>((kLongLength << 5) | (off >> 8));
          out[op++] = static_cast<std::uint8_t>(code_len - kLongLength);
        }
        out[op++] = static_cast<std::uint8_t>(off & 0xff);

        // Index the positions inside the match too, so later repeats find the nearest copy.
        const std::size_t end = ip + len;
        for (std::size_t p = ip + 1; p < end && p + 2 < in_len; ++p) {
          table[hash3(in + p)] = static_cast<std::uint32_t>(p + 1);
        }
        ip = end;
        ctrl_pos = op++;
        lit = 0;
        continue;
      }
    }
    if (!put_literal(in[ip++])) return 0;
  }
  while (ip < in_len) {
    if (!put_literal(in[ip++])) return 0;
  }
  if (lit > 0) {
    out[ctrl_pos] = static_cast<std::uint8_t>(lit - 1);
  } else {
    op = ctrl_pos;  // no open run: drop the placeholder
  }
  return op;
}

}  // namespace stereonav::io
