// Reading MCAP files (mcap.dev/spec, major version 0) as `stereonav replay` needs them: the whole
// file at once, every message of the data section in file order (chunks decompressed: zstd or
// stored), the channels with their schema names, and the metadata records. Not for the loop: it
// allocates as it reads. Damaged input is an McapReadError naming the offset, never a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace stereonav::io {

struct McapReadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class McapReader {
 public:
  struct Channel {
    std::uint16_t id = 0;
    std::string topic, message_encoding, schema_name;
  };
  struct Message {
    std::uint16_t channel = 0;
    std::uint32_t sequence = 0;
    std::uint64_t log_time_ns = 0, publish_time_ns = 0;
    const std::uint8_t* data = nullptr;  // into the reader's buffers: valid while it lives
    std::size_t size = 0;
  };

  // Reads `path` (McapReadError when it cannot be read or is no complete MCAP data section).
  void read_file(const std::string& path);
  // The same from bytes in memory (copied).
  void read_bytes(const std::uint8_t* data, std::size_t size);

  const std::string& profile() const { return profile_; }
  const std::vector<Message>& messages() const { return messages_; }
  const std::vector<Channel>& channels() const { return channels_; }  // in file order
  const std::map<std::string, std::map<std::string, std::string>>& all_metadata() const { return metadata_; }
  // The channel of a topic (null: none).
  const Channel* channel(const std::string& topic) const;
  const Channel* channel(std::uint16_t id) const;
  // The messages of one topic, in file order (empty: none).
  std::vector<Message> messages_on(const std::string& topic) const;
  // A metadata record by name (null: none).
  const std::map<std::string, std::string>* metadata(const std::string& name) const;

 private:
  void parse_records(const std::uint8_t* p, std::size_t n, std::size_t base, bool in_chunk);
  std::string profile_;
  std::vector<std::vector<std::uint8_t>> buffers_;  // the file, then each decompressed chunk
  std::map<std::uint16_t, std::string> schemas_;    // id -> name
  std::vector<Channel> channels_;
  std::vector<Message> messages_;
  std::map<std::string, std::map<std::string, std::string>> metadata_;
};

}  // namespace stereonav::io
