// A recording that never stalls the loop (issue 19): the loop copies each message's raw bytes into
// a fixed ring (one producer, no lock, no allocation, no system call); a writer thread started at
// init takes them in order, encodes each with its topic's encoder (JSON) and writes it to an MCAP
// file (io::McapWriter). When the ring is full, or a message is larger than the ring allows, the
// message is dropped and counted, never the loop delayed. A failed write of the file stops the
// recording (counted, error() says why); the loop goes on either way.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <utility>
#include <thread>
#include <vector>

#include "stereonav/io/mcap_writer.h"

namespace stereonav::app {

// A topic's encoder, on the writer thread: the raw bytes the loop posted (and their time) into the
// message body at `out` (room for `cap` bytes); returns its size, or 0 when it does not fit (the
// message is dropped, counted). Must not allocate.
using RecordEncoder = std::size_t (*)(const std::uint8_t* raw, std::size_t size, std::uint64_t time_ns, char* out,
                                      std::size_t cap);

// Where encoded messages go besides the file (the live view, out/live_server.h): called on the
// writer thread, never the loop's. on_message must not allocate and must not block for long.
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void on_topic(int index, const std::string& topic, const std::string& schema_name,
                        const std::string& json_schema) = 0;  // init
  virtual void on_message(int topic, std::uint64_t time_ns, const char* data, std::size_t size) = 0;
};

struct RecorderLimits {
  std::size_t ring_bytes = std::size_t{64} << 20;  // raw messages waiting for the writer
  std::size_t encoded_bytes = std::size_t{8} << 20;  // the largest encoded message
  io::McapLimits mcap;                             // chunk_bytes is raised to fit encoded_bytes
};

struct RecorderCounts {
  std::uint64_t messages = 0;  // written to the file
  std::uint64_t dropped = 0;   // ring full, too large, did not encode, refused by the file
  std::uint64_t bytes = 0;     // file size so far
  bool stopped = false;        // a write of the file failed: nothing more is recorded
};

class Recorder {
 public:
  Recorder() = default;
  ~Recorder();  // stop()
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Init: creates the file and sizes the ring. False with error() set when it cannot. An empty
  // path: no file (messages go to the sink only).
  bool open(const std::string& path, const RecorderLimits& limits = {});
  // Init, before add_topic(): also hand every encoded message to `sink` (null: none).
  void set_sink(RecordSink* sink) { sink_ = sink; }
  // Init, before start(): a topic with its schema (JSON Schema text; empty name: none) and
  // encoder. Returns its index (>= 0), or -1 (error() says why).
  int add_topic(const std::string& topic, const std::string& schema_name, const std::string& json_schema,
                RecordEncoder encoder);
  // Init, before start(): a metadata record (MCAP Metadata, indexed). False: not written (error()).
  bool add_metadata(const std::string& name, const std::vector<std::pair<std::string, std::string>>& entries);
  // Init: starts the writer thread.
  bool start();

  // The loop (one thread): room for `size` raw bytes of `topic`, or null (dropped, counted).
  // Fill it, then commit(). Nothing else may be reserved before the commit.
  std::uint8_t* reserve(int topic, std::size_t size, std::uint64_t time_ns);
  void commit();
  bool post(int topic, std::uint64_t time_ns, const void* data, std::size_t size);

  // Drains what is in the ring, writes the summary and closes the file (output time).
  void stop();
  bool is_open() const { return open_; }
  RecorderCounts counts() const;
  std::string error() const;
  const std::string& path() const { return path_; }

 private:
  struct Topic {
    std::uint16_t channel;
    RecordEncoder encoder;
  };
  struct Header {  // before each message in the ring; a topic of kPad fills to the ring's end
    std::uint32_t size;
    std::uint16_t topic;
    std::uint16_t pad;
    std::uint64_t time_ns;
  };
  static constexpr std::uint16_t kPad = 0xFFFF;
  // Entries and the ring are multiples of 16 bytes, so a header always fits before the ring's end.
  static std::size_t entry_bytes(std::size_t size) { return sizeof(Header) + (size + 15) / 16 * 16; }
  void writer_loop();
  bool drain();  // false when the ring was empty

  std::string path_;
  bool open_ = false, started_ = false;
  io::McapWriter mcap_;
  RecordSink* sink_ = nullptr;
  bool file_ = false;  // an MCAP file is written
  std::vector<Topic> topics_;
  std::vector<std::pair<std::string, std::uint16_t>> schemas_;  // by name: topics share their schema
  std::vector<std::uint8_t> ring_;
  std::vector<char> encoded_;
  std::atomic<std::uint64_t> head_{0}, tail_{0};  // bytes ever reserved / consumed
  std::uint64_t pending_ = 0;                       // head after the reservation being filled
  std::atomic<std::uint64_t> dropped_{0}, written_{0}, bytes_{0};
  std::atomic<bool> stopped_{false}, quit_{false}, writer_running_{false};
  mutable std::mutex error_mutex_;
  std::string error_;
  std::thread writer_;
};

}  // namespace stereonav::app
