// LZF compression (the codec inside PCD's binary_compressed data), written for stereonav.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stereonav::io {

// LZF stream limits, fixed by the format: a literal run holds 1..32 bytes, a back reference copies
// 3..264 bytes from 1..8192 bytes back.
inline constexpr std::size_t kLzfMaxLiteral = 32;
inline constexpr std::size_t kLzfMaxOffset = 8192;
inline constexpr std::size_t kLzfMaxMatch = 264;
// The most output bytes one input byte can produce (a 3-byte reference copying 264 bytes): lets a
// reader refuse an uncompressed size its compressed data could never reach, before allocating.
inline constexpr std::size_t kLzfMaxExpansion = kLzfMaxMatch / 3;

// An output capacity lzf_compress never exceeds for `n` input bytes (incompressible data costs one
// control byte per 32 literals).
constexpr std::size_t lzf_compress_bound(std::size_t n) { return n + n / kLzfMaxLiteral + 1; }

// Decompresses `in_len` bytes of LZF into `out` (room for `out_cap` bytes). Returns the bytes
// written, or 0 when the stream is corrupt (a reference before the start of the output, a token cut
// short) or would not fit in `out_cap`. Never reads or writes out of bounds; empty input gives 0.
// Bytes of `out` past the returned size (but within `out_cap`) may be overwritten.
std::size_t lzf_decompress(const std::uint8_t* in, std::size_t in_len, std::uint8_t* out,
                           std::size_t out_cap);

// Compresses `in_len` bytes into `out` with a hash table of recent 3-byte sequences. Returns the
// compressed size, or 0 when the result would not fit in `out_cap` (or `in_len` is 0).
// lzf_compress_bound(in_len) bytes are always enough. Allocates a 64 KiB hash table per call.
std::size_t lzf_compress(const std::uint8_t* in, std::size_t in_len, std::uint8_t* out,
                         std::size_t out_cap);

}  // namespace stereonav::io
