// The MCAP writer (mcap_writer.h). Record layouts from the MCAP specification (mcap.dev/spec):
// every record is opcode (1 byte), content length (uint64) and content, little-endian; strings and
// byte arrays carry a uint32 length, a chunk's records a uint64 one; maps a uint32 byte length.
#include "stereonav/io/mcap_writer.h"

#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace stereonav::io {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};
constexpr std::size_t kMessageHead = 1 + 8 + 2 + 4 + 8 + 8;  // opcode, length, channel .. publish time

// Little-endian fields into a buffer the caller has sized.
struct Out {
  std::uint8_t* p;
  void u8(std::uint8_t v) { *p++ = v; }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void bytes(const void* d, std::size_t n) {
    if (n != 0) std::memcpy(p, d, n);
    p += n;
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(s.data(), s.size());
  }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) *p++ = static_cast<std::uint8_t>(v >> (8 * i));
  }
};

// Appending fields to a growing buffer: setup and close only, never per message.
struct Grow {
  std::vector<std::uint8_t>& v;
  std::uint8_t* room(std::size_t n) {
    v.resize(v.size() + n);
    return v.data() + v.size() - n;
  }
  void u8(std::uint8_t x) { Out{room(1)}.u8(x); }
  void u16(std::uint16_t x) { Out{room(2)}.u16(x); }
  void u32(std::uint32_t x) { Out{room(4)}.u32(x); }
  void u64(std::uint64_t x) { Out{room(8)}.u64(x); }
  void str(const std::string& s) { Out{room(4 + s.size())}.str(s); }
  void bytes32(const std::string& s) { str(s); }  // uint32-length bytes: the same layout
  // A record: opcode and a length to fill in when its content is complete.
  std::size_t begin(std::uint8_t op) {
    u8(op);
    u64(0);
    return v.size();
  }
  void end(std::size_t content_start) {
    Out{v.data() + content_start - 8}.u64(v.size() - content_start);
  }
};

std::uint64_t get_le(const std::uint8_t* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

}  // namespace

McapWriter::McapWriter() = default;

McapWriter::~McapWriter() {
  if (file_ != nullptr) close();
  if (zstd_ != nullptr) ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void McapWriter::fail(const std::string& why) {
  if (error_.empty()) error_ = why;
}

bool McapWriter::put(const void* data, std::size_t size) {
  if (size != 0 && std::fwrite(data, 1, size, file_) != size) {
    io_failed_ = true;
    fail("write to " + path_ + " failed (disk full?)");
    return false;
  }
  counts_.bytes += size;
  return true;
}

bool McapWriter::open(const std::string& path, const std::string& profile, const McapLimits& limits) {
  if (file_ != nullptr) close();
  error_.clear();
  io_failed_ = false;
  counts_ = {};
  path_ = path;
  limits_ = limits;
  if (limits.chunk_bytes < 4096 || limits.max_chunks < 1 || limits.max_channels < 1 || limits.max_channels > 65535) {
    error_ = "mcap: limits out of range (chunk_bytes >= 4096, max_chunks >= 1, max_channels 1..65535)";
    return false;
  }
  // Every buffer of the message path, sized now.
  records_.assign(limits.chunk_bytes, 0);
  entries_.assign(limits.chunk_bytes / kMessageHead + 1, IndexEntry{});
  // A chunk's message indexes: per channel opcode, length, id, array length; 16 bytes per message.
  scratch_.assign(entries_.size() * 16 + static_cast<std::size_t>(limits.max_channels) * 15, 0);
  chunk_indexes_.assign(limits.max_chunks, ChunkIndex{});
  schemas_.clear();
  channels_.clear();
  schemas_.reserve(static_cast<std::size_t>(limits.max_channels));
  channels_.reserve(static_cast<std::size_t>(limits.max_channels));
  records_used_ = entries_used_ = chunk_count_ = 0;
  start_time_ = end_time_ = 0;
  if (limits.compression == McapCompression::kZstd) {
    const std::size_t bound = ZSTD_compressBound(limits.chunk_bytes);
    compressed_.assign(bound, 0);
    if (zstd_ == nullptr) zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) {
      error_ = "mcap: cannot make a zstd context";
      return false;
    }
    // One full-size compression now, so the context's workspace is made here, not in a chunk.
    const std::size_t r = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), bound,
                                            records_.data(), records_.size(), limits.zstd_level);
    if (ZSTD_isError(r)) {
      error_ = std::string("mcap: zstd: ") + ZSTD_getErrorName(r);
      return false;
    }
  } else {
    compressed_.clear();
  }
  file_ = std::fopen(path.c_str(), "w+b");  // read back at close (the message index offsets)
  if (file_ == nullptr) {
    error_ = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  std::vector<std::uint8_t> head(kMagic, kMagic + 8);
  Grow g{head};
  const std::size_t h = g.begin(kHeader);
  g.str(profile);
  g.str("stereonav");
  g.end(h);
  if (!put(head.data(), head.size())) {
    std::fclose(file_);
    file_ = nullptr;
    return false;
  }
  return true;
}

void McapWriter::schema_record(std::vector<std::uint8_t>& out, const Schema& s) const {
  Grow g{out};
  const std::size_t at = g.begin(kSchema);
  g.u16(s.id);
  g.str(s.name);
  g.str(s.encoding);
  g.bytes32(s.data);
  g.end(at);
}

void McapWriter::channel_record(std::vector<std::uint8_t>& out, const Channel& c) const {
  Grow g{out};
  const std::size_t at = g.begin(kChannel);
  g.u16(c.id);
  g.u16(c.schema_id);
  g.str(c.topic);
  g.str(c.encoding);
  g.u32(0);  // metadata: an empty map
  g.end(at);
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (file_ == nullptr || !error_.empty() || schemas_.size() >= static_cast<std::size_t>(limits_.max_channels)) return 0;
  schemas_.push_back(Schema{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data});
  std::vector<std::uint8_t> r;
  schema_record(r, schemas_.back());
  return put(r.data(), r.size()) ? schemas_.back().id : 0;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding) {
  if (file_ == nullptr || !error_.empty() || channels_.size() >= static_cast<std::size_t>(limits_.max_channels)) return 0;
  if (schema_id > schemas_.size()) return 0;  // 0 = no schema (allowed by MCAP)
  channels_.push_back(Channel{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding, 0, 0});
  std::vector<std::uint8_t> r;
  channel_record(r, channels_.back());
  return put(r.data(), r.size()) ? channels_.back().id : 0;
}

bool McapWriter::add_metadata(const std::string& name,
                              const std::vector<std::pair<std::string, std::string>>& entries) {
  if (file_ == nullptr || !error_.empty()) return false;
  std::vector<std::uint8_t> r;
  Grow g{r};
  const std::size_t at = g.begin(kMetadata);
  g.str(name);
  const std::size_t map_at = r.size();
  g.u32(0);
  for (const auto& [k, v] : entries) {
    g.str(k);
    g.str(v);
  }
  Out{r.data() + map_at}.u32(static_cast<std::uint32_t>(r.size() - map_at - 4));
  g.end(at);
  const std::uint64_t offset = counts_.bytes;
  if (!put(r.data(), r.size())) return false;
  metadata_.push_back(MetadataIndex{offset, r.size(), name});
  return true;
}

bool McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns,
                       const void* data, std::size_t size) {
  if (file_ == nullptr || !error_.empty() || channel_id == 0 || channel_id > channels_.size() ||
      size > limits_.chunk_bytes - kMessageHead) {
    ++counts_.refused;
    return false;
  }
  if (records_used_ + kMessageHead + size > records_.size() || entries_used_ == entries_.size()) {
    if (!flush_chunk()) {
      ++counts_.refused;
      return false;
    }
  }
  if (entries_used_ == 0 && chunk_count_ == chunk_indexes_.size()) {  // no index left for a new chunk
    fail("mcap: " + std::to_string(chunk_count_) + " chunks written, the most this recording keeps an index for");
    ++counts_.refused;
    return false;
  }
  Channel& c = channels_[channel_id - 1u];
  if (entries_used_ == 0) chunk_start_ = chunk_end_ = log_time_ns;
  entries_[entries_used_++] = IndexEntry{channel_id, log_time_ns, records_used_};
  Out o{records_.data() + records_used_};
  o.u8(kMessage);
  o.u64(2 + 4 + 8 + 8 + size);
  o.u16(channel_id);
  o.u32(c.sequence++);
  o.u64(log_time_ns);
  o.u64(publish_time_ns);
  o.bytes(data, size);
  records_used_ += kMessageHead + size;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (counts_.messages == 0) start_time_ = end_time_ = log_time_ns;
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  ++c.messages;
  ++counts_.messages;
  return true;
}

bool McapWriter::flush_chunk() {
  if (entries_used_ == 0) return true;
  const bool zstd = limits_.compression == McapCompression::kZstd;
  const std::uint8_t* body = records_.data();
  std::size_t body_size = records_used_;
  if (zstd) {
    const std::size_t r = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), compressed_.size(),
                                            records_.data(), records_used_, limits_.zstd_level);
    if (ZSTD_isError(r)) {
      fail(std::string("mcap: zstd: ") + ZSTD_getErrorName(r));
      return false;
    }
    body = compressed_.data();
    body_size = r;
  }
  const std::string compression = zstd ? "zstd" : "";
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32(crc32(0L, Z_NULL, 0), records_.data(), static_cast<uInt>(records_used_)));
  std::uint8_t head[9 + 8 + 8 + 8 + 4 + 4 + 4 + 8];
  Out o{head};
  o.u8(kChunk);
  o.u64(8 + 8 + 8 + 4 + 4 + compression.size() + 8 + body_size);
  o.u64(chunk_start_);
  o.u64(chunk_end_);
  o.u64(records_used_);
  o.u32(crc);
  o.str(compression);
  o.u64(body_size);
  ChunkIndex& ci = chunk_indexes_[chunk_count_];
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.start = counts_.bytes;
  ci.length = static_cast<std::uint64_t>(o.p - head) + body_size;
  ci.compressed = body_size;
  ci.uncompressed = records_used_;
  if (!put(head, static_cast<std::size_t>(o.p - head)) || !put(body, body_size)) return false;
  // The chunk's message indexes, one record per channel in it, in channel order.
  Out m{scratch_.data()};
  for (const Channel& c : channels_) {
    std::uint32_t n = 0;
    for (std::size_t i = 0; i < entries_used_; ++i) n += entries_[i].channel == c.id ? 1u : 0u;
    if (n == 0) continue;
    m.u8(kMessageIndex);
    m.u64(2 + 4 + 16ull * n);
    m.u16(c.id);
    m.u32(16u * n);
    for (std::size_t i = 0; i < entries_used_; ++i) {
      if (entries_[i].channel != c.id) continue;
      m.u64(entries_[i].time);
      m.u64(entries_[i].offset);
    }
  }
  ci.index_length = static_cast<std::uint64_t>(m.p - scratch_.data());
  if (!put(scratch_.data(), static_cast<std::size_t>(ci.index_length))) return false;
  ++chunk_count_;
  ++counts_.chunks;
  records_used_ = entries_used_ = 0;
  return true;
}

bool McapWriter::close() {
  if (file_ == nullptr) return false;
  bool ok = !io_failed_ && flush_chunk();  // a full chunk table still ends in a complete file
  std::vector<std::uint8_t> tail;
  Grow g{tail};
  std::size_t at = g.begin(kDataEnd);
  g.u32(0);  // no data-section CRC
  g.end(at);
  const std::uint64_t summary_start = counts_.bytes + tail.size();
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, auto&& emit) {
    const std::uint64_t s = counts_.bytes + tail.size();
    emit();
    const std::uint64_t e = counts_.bytes + tail.size();
    if (e > s) groups.push_back(Group{op, s, e - s});
  };
  group(kSchema, [&] {
    for (const Schema& s : schemas_) schema_record(tail, s);
  });
  group(kChannel, [&] {
    for (const Channel& c : channels_) channel_record(tail, c);
  });
  group(kStatistics, [&] {
    at = g.begin(kStatistics);
    g.u64(counts_.messages);
    g.u16(static_cast<std::uint16_t>(schemas_.size()));
    g.u32(static_cast<std::uint32_t>(channels_.size()));
    g.u32(0);  // attachments
    g.u32(static_cast<std::uint32_t>(metadata_.size()));
    g.u32(static_cast<std::uint32_t>(chunk_count_));
    g.u64(start_time_);
    g.u64(end_time_);
    std::uint32_t with = 0;
    for (const Channel& c : channels_) with += c.messages > 0 ? 1u : 0u;
    g.u32(with * 10u);
    for (const Channel& c : channels_) {
      if (c.messages == 0) continue;
      g.u16(c.id);
      g.u64(c.messages);
    }
    g.end(at);
  });
  // Chunk indexes: each chunk's message index offsets read back from the file (one record per
  // channel, right after the chunk), so the writer kept no per-channel table for every chunk.
  std::vector<std::uint8_t> mi;
  group(kChunkIndex, [&] {
    for (std::size_t k = 0; k < chunk_count_ && ok; ++k) {
      const ChunkIndex& ci = chunk_indexes_[k];
      mi.resize(static_cast<std::size_t>(ci.index_length));
      const std::uint64_t mi_start = ci.start + ci.length;
      if (std::fflush(file_) != 0 || std::fseek(file_, static_cast<long>(mi_start), SEEK_SET) != 0 ||
          std::fread(mi.data(), 1, mi.size(), file_) != mi.size()) {
        io_failed_ = true;
        fail("mcap: cannot read back " + path_);
        ok = false;
        break;
      }
      at = g.begin(kChunkIndex);
      g.u64(ci.start_time);
      g.u64(ci.end_time);
      g.u64(ci.start);
      g.u64(ci.length);
      const std::size_t map_at = tail.size();
      g.u32(0);
      for (std::size_t p = 0; p + 11 <= mi.size();) {
        g.u16(static_cast<std::uint16_t>(get_le(&mi[p + 9], 2)));
        g.u64(mi_start + p);
        p += 9 + static_cast<std::size_t>(get_le(&mi[p + 1], 8));
      }
      Out{tail.data() + map_at}.u32(static_cast<std::uint32_t>(tail.size() - map_at - 4));
      g.u64(ci.index_length);
      g.str(limits_.compression == McapCompression::kZstd ? "zstd" : "");
      g.u64(ci.compressed);
      g.u64(ci.uncompressed);
      g.end(at);
    }
  });
  group(kMetadataIndex, [&] {
    for (const MetadataIndex& m : metadata_) {
      at = g.begin(kMetadataIndex);
      g.u64(m.offset);
      g.u64(m.length);
      g.str(m.name);
      g.end(at);
    }
  });
  const std::uint64_t offsets_start = counts_.bytes + tail.size();
  for (const Group& gr : groups) {
    at = g.begin(kSummaryOffset);
    g.u8(gr.op);
    g.u64(gr.start);
    g.u64(gr.length);
    g.end(at);
  }
  // The footer's CRC covers the summary up to and including its own summary_offset_start.
  g.u8(kFooter);
  g.u64(8 + 8 + 4);
  g.u64(summary_start);
  g.u64(offsets_start);
  const std::size_t summary_at = static_cast<std::size_t>(summary_start - counts_.bytes);
  g.u32(static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), tail.data() + summary_at,
                                         static_cast<uInt>(tail.size() - summary_at))));
  tail.insert(tail.end(), kMagic, kMagic + 8);
  ok = ok && std::fseek(file_, 0, SEEK_END) == 0 && put(tail.data(), tail.size());
  if (std::fclose(file_) != 0) {
    io_failed_ = true;
    fail("closing " + path_ + " failed (disk full?)");
    ok = false;
  }
  file_ = nullptr;
  return ok;
}

}  // namespace stereonav::io
