// Writing MCAP files (mcap.dev/spec, major version 0): the ROS 2 default bag format, read by
// Foxglove, Lichtblick and the @mcap/* libraries. Messages go into chunks (zstd-compressed, or
// stored), each followed by its message indexes; close() writes the summary section (schemas,
// channels, statistics, chunk indexes), the summary offsets and the footer, so readers can seek.
//
// Fixed memory: every buffer (the chunk being filled, its compressed copy, its message index, the
// chunk indexes of the whole file) is sized in open() from McapLimits; write() never allocates. A
// message that cannot fit, a file past max_chunks and a failed write of the file are counted
// refusals (write() returns false, error() says why). A full chunk table ends the recording with a
// complete file; after a failed write of the file nothing more goes to it. Not thread-safe: one writer thread owns it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace stereonav::io {

enum class McapCompression { kNone, kZstd };

struct McapLimits {
  std::size_t chunk_bytes = std::size_t{4} << 20;  // uncompressed records per chunk; also the largest message
  std::size_t max_chunks = 65536;                  // chunk indexes kept for the summary (64 B each)
  int max_channels = 64;                           // channels and schemas, each
  McapCompression compression = McapCompression::kZstd;
  int zstd_level = 1;                              // fast: recording must keep up with the camera
};

struct McapCounts {
  std::uint64_t messages = 0;  // written (in a chunk)
  std::uint64_t refused = 0;   // write() returned false
  std::uint64_t bytes = 0;     // file bytes so far
  std::uint32_t chunks = 0;
};

class McapWriter {
 public:
  McapWriter();
  ~McapWriter();  // closes the file if still open
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates `path` (truncated) and writes the magic and the header (profile, e.g. "" or "ros2";
  // library "stereonav"). False with error() set when the file cannot be created or the limits
  // are unusable.
  bool open(const std::string& path, const std::string& profile, const McapLimits& limits = {});
  // At setup, before the first message: ids from 1 (0 = refused: too many, or not open).
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding);
  // At setup: a metadata record (name, string map), indexed in the summary. False: not written.
  bool add_metadata(const std::string& name, const std::vector<std::pair<std::string, std::string>>& entries);
  // One message (log and publish time in ns); sequence numbers are counted per channel.
  bool write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::uint64_t publish_time_ns, const void* data,
             std::size_t size);
  // Flushes the last chunk, writes summary and footer, closes. True when the file is complete.
  bool close();

  bool is_open() const { return file_ != nullptr; }
  const std::string& error() const { return error_; }
  const McapCounts& counts() const { return counts_; }

 private:
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::uint32_t sequence;
    std::uint64_t messages;
  };
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct IndexEntry {
    std::uint16_t channel;
    std::uint64_t time, offset;  // offset: in the chunk's uncompressed records
  };
  struct MetadataIndex {
    std::uint64_t offset, length;
    std::string name;
  };
  std::vector<MetadataIndex> metadata_;
  struct ChunkIndex {
    std::uint64_t start_time, end_time, start, length, index_length, compressed, uncompressed;
  };

  bool put(const void* data, std::size_t size);  // to the file, counting bytes; false on failure
  bool flush_chunk();
  void fail(const std::string& why);
  void schema_record(std::vector<std::uint8_t>& out, const Schema& s) const;
  void channel_record(std::vector<std::uint8_t>& out, const Channel& c) const;

  std::FILE* file_ = nullptr;
  std::string path_, error_;
  McapLimits limits_;
  McapCounts counts_;
  std::uint64_t start_time_ = 0, end_time_ = 0;  // over all messages
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  // The chunk being filled: its records, their index, its time span.
  std::vector<std::uint8_t> records_;
  std::size_t records_used_ = 0;
  std::vector<IndexEntry> entries_;
  std::size_t entries_used_ = 0;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<std::uint8_t> compressed_, scratch_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::size_t chunk_count_ = 0;
  void* zstd_ = nullptr;  // ZSTD_CCtx, made at open
  bool io_failed_ = false;  // a write or read of the file failed: nothing more goes to it
};

}  // namespace stereonav::io
