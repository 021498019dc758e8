// MCAP reading (mcap_reader.h). Records are opcode (1 byte), content length (uint64 LE), content;
// strings and byte arrays carry a uint32 length (mcap.dev/spec).
#include "stereonav/io/mcap_reader.h"

#include <zstd.h>

#include <cstring>
#include <fstream>
#include <iterator>

namespace stereonav::io {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

// Bounds-checked little-endian fields of one record's content.
struct Cursor {
  const std::uint8_t* p;
  std::size_t n, at = 0;
  std::size_t where;  // file offset of the content, for errors
  void need(std::size_t k) const {
    if (n - at < k) throw McapReadError("mcap: record at offset " + std::to_string(where) + " is truncated");
  }
  std::uint64_t le(int k) {
    need(static_cast<std::size_t>(k));
    std::uint64_t v = 0;
    for (int i = 0; i < k; ++i) v |= static_cast<std::uint64_t>(p[at + static_cast<std::size_t>(i)]) << (8 * i);
    at += static_cast<std::size_t>(k);
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const std::uint32_t k = u32();
    need(k);
    std::string s(reinterpret_cast<const char*>(p + at), k);
    at += k;
    return s;
  }
  const std::uint8_t* bytes(std::size_t k) {
    need(k);
    const std::uint8_t* b = p + at;
    at += k;
    return b;
  }
};

}  // namespace

void McapReader::read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapReadError("mcap: cannot read " + path);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  read_bytes(bytes.data(), bytes.size());
}

void McapReader::read_bytes(const std::uint8_t* data, std::size_t size) {
  *this = McapReader{};
  if (size < 8 || std::memcmp(data, kMagic, 8) != 0) throw McapReadError("mcap: not an MCAP file (no magic)");
  buffers_.emplace_back(data, data + size);
  const std::vector<std::uint8_t>& f = buffers_.back();
  parse_records(f.data() + 8, f.size() - 8, 8, false);
}

void McapReader::parse_records(const std::uint8_t* p, std::size_t n, std::size_t base, bool in_chunk) {
  std::size_t at = 0;
  while (at < n) {
    if (!in_chunk && n - at >= 8 && std::memcmp(p + at, kMagic, 8) == 0) return;  // the closing magic
    if (n - at < 9) throw McapReadError("mcap: truncated record header at offset " + std::to_string(base + at));
    const std::uint8_t op = p[at];
    std::uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<std::uint64_t>(p[at + 1 + static_cast<std::size_t>(i)]) << (8 * i);
    if (len > n - at - 9) throw McapReadError("mcap: record at offset " + std::to_string(base + at) + " runs past the end");
    Cursor c{p + at + 9, static_cast<std::size_t>(len), 0, base + at + 9};
    switch (op) {
      case 0x01:  // header
        profile_ = c.str();
        break;
      case 0x03: {  // schema
        const std::uint16_t id = c.u16();
        schemas_[id] = c.str();
        break;
      }
      case 0x04: {  // channel
        Channel ch;
        ch.id = c.u16();
        const std::uint16_t schema = c.u16();
        ch.topic = c.str();
        ch.message_encoding = c.str();
        const auto s = schemas_.find(schema);
        if (s != schemas_.end()) ch.schema_name = s->second;
        if (channel(ch.id) == nullptr) channels_.push_back(ch);
        break;
      }
      case 0x05: {  // message
        Message m;
        m.channel = c.u16();
        m.sequence = c.u32();
        m.log_time_ns = c.u64();
        m.publish_time_ns = c.u64();
        m.size = c.n - c.at;
        m.data = c.bytes(m.size);
        if (channel(m.channel) == nullptr) {
          throw McapReadError("mcap: message at offset " + std::to_string(c.where) + " on unknown channel " +
                              std::to_string(m.channel));
        }
        messages_.push_back(m);
        break;
      }
      case 0x06: {  // chunk
        if (in_chunk) throw McapReadError("mcap: chunk inside a chunk at offset " + std::to_string(c.where));
        c.u64();  // start time
        c.u64();  // end time
        const std::uint64_t raw_size = c.u64();
        c.u32();  // crc (0: none)
        const std::string compression = c.str();
        const std::uint64_t k = c.u64();
        const std::uint8_t* body = c.bytes(static_cast<std::size_t>(k));
        std::vector<std::uint8_t> raw;
        if (compression.empty()) {
          raw.assign(body, body + k);
        } else if (compression == "zstd") {
          if (raw_size > (std::uint64_t{1} << 34)) throw McapReadError("mcap: chunk at offset " + std::to_string(c.where) + " claims " + std::to_string(raw_size) + " bytes");
          raw.resize(static_cast<std::size_t>(raw_size));
          const std::size_t got = ZSTD_decompress(raw.data(), raw.size(), body, static_cast<std::size_t>(k));
          if (ZSTD_isError(got) || got != raw.size()) {
            throw McapReadError("mcap: chunk at offset " + std::to_string(c.where) + " does not decompress");
          }
        } else {
          throw McapReadError("mcap: chunk compression '" + compression + "' is not supported (zstd, none)");
        }
        buffers_.push_back(std::move(raw));
        const std::vector<std::uint8_t>& b = buffers_.back();
        parse_records(b.data(), b.size(), c.where, true);
        break;
      }
      case 0x0C: {  // metadata
        const std::string name = c.str();
        const std::uint32_t bytes = c.u32();
        Cursor m{c.bytes(bytes), bytes, 0, c.where};
        std::map<std::string, std::string>& kv = metadata_[name];
        while (m.at < m.n) {
          std::string key = m.str();
          kv[std::move(key)] = m.str();
        }
        break;
      }
      case 0x0F:  // data end: the summary follows (not needed here)
        if (!in_chunk) return;
        break;
      default:  // message indexes, attachments, and records of later versions: skipped
        break;
    }
    at += 9 + static_cast<std::size_t>(len);
  }
  if (!in_chunk) throw McapReadError("mcap: the file ends without data end and magic (an unfinished recording?)");
}

const McapReader::Channel* McapReader::channel(const std::string& topic) const {
  for (const Channel& c : channels_) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

const McapReader::Channel* McapReader::channel(std::uint16_t id) const {
  for (const Channel& c : channels_) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

std::vector<McapReader::Message> McapReader::messages_on(const std::string& topic) const {
  std::vector<Message> out;
  const Channel* c = channel(topic);
  if (c == nullptr) return out;
  for (const Message& m : messages_) {
    if (m.channel == c->id) out.push_back(m);
  }
  return out;
}

const std::map<std::string, std::string>* McapReader::metadata(const std::string& name) const {
  const auto it = metadata_.find(name);
  return it == metadata_.end() ? nullptr : &it->second;
}

}  // namespace stereonav::io
