// The loop's recording (recorder.h): a single-producer ring of raw messages, drained by a writer
// thread that encodes them and writes the MCAP file.
#include "out/recorder.h"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace stereonav::app {

Recorder::~Recorder() { stop(); }

bool Recorder::open(const std::string& path, const RecorderLimits& limits) {
  stop();
  path_ = path;
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    error_.clear();
  }
  io::McapLimits m = limits.mcap;
  // A chunk holds at least one encoded message, with its record's head.
  m.chunk_bytes = std::max(m.chunk_bytes, limits.encoded_bytes + 64);
  file_ = !path.empty();
  if (file_ && !mcap_.open(path, "", m)) {
    std::lock_guard<std::mutex> lock(error_mutex_);
    error_ = mcap_.error();
    return false;
  }
  ring_.assign(std::max<std::size_t>(limits.ring_bytes, 4096) / 16 * 16, 0);
  encoded_.assign(limits.encoded_bytes, 0);
  topics_.clear();
  schemas_.clear();
  head_ = tail_ = 0;
  pending_ = 0;
  dropped_ = written_ = 0;
  bytes_ = mcap_.counts().bytes;
  stopped_ = quit_ = false;
  open_ = true;
  return true;
}

int Recorder::add_topic(const std::string& topic, const std::string& schema_name, const std::string& json_schema,
                        RecordEncoder encoder) {
  if (!open_ || started_ || encoder == nullptr) return -1;
  if (sink_ != nullptr) sink_->on_topic(static_cast<int>(topics_.size()), topic, schema_name, json_schema);
  if (!file_) {
    topics_.push_back(Topic{static_cast<std::uint16_t>(topics_.size() + 1), encoder});
    return static_cast<int>(topics_.size()) - 1;
  }
  std::uint16_t schema = 0;
  for (const auto& s : schemas_) {
    if (s.first == schema_name) schema = s.second;
  }
  if (!schema_name.empty() && schema == 0) {
    schema = mcap_.add_schema(schema_name, "jsonschema", json_schema);
    if (schema != 0) schemas_.emplace_back(schema_name, schema);
    if (schema == 0) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      error_ = "recording: no room for the schema of " + topic + (mcap_.error().empty() ? "" : ": " + mcap_.error());
      return -1;
    }
  }
  const std::uint16_t channel = mcap_.add_channel(schema, topic, "json");
  if (channel == 0) {
    std::lock_guard<std::mutex> lock(error_mutex_);
    error_ = "recording: no room for the channel " + topic + (mcap_.error().empty() ? "" : ": " + mcap_.error());
    return -1;
  }
  topics_.push_back(Topic{channel, encoder});
  return static_cast<int>(topics_.size()) - 1;
}

bool Recorder::add_metadata(const std::string& name, const std::vector<std::pair<std::string, std::string>>& entries) {
  if (!open_ || started_) return false;
  if (!file_ || mcap_.add_metadata(name, entries)) return true;
  std::lock_guard<std::mutex> lock(error_mutex_);
  error_ = mcap_.error().empty() ? "mcap: metadata not written" : mcap_.error();
  return false;
}

bool Recorder::start() {
  if (!open_ || started_) return false;
  started_ = true;
  writer_running_ = false;
  writer_ = std::thread([this] { writer_loop(); });
  // Wait until the writer runs, so whatever a new thread allocates as it starts happens here, at
  // init, and not later in the loop (seen under ASan: 3 allocations in a thread's start).
  while (!writer_running_.load(std::memory_order_acquire)) std::this_thread::yield();
  return true;
}

std::uint8_t* Recorder::reserve(int topic, std::size_t size, std::uint64_t time_ns) {
  if (!open_ || stopped_.load(std::memory_order_relaxed) || topic < 0 ||
      static_cast<std::size_t>(topic) >= topics_.size() || size > ring_.size() / 4) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  const std::size_t cap = ring_.size();
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  const std::uint64_t tail = tail_.load(std::memory_order_acquire);
  const std::size_t need = entry_bytes(size);
  const std::size_t at = static_cast<std::size_t>(head % cap);
  const std::size_t to_end = cap - at;
  const std::size_t pad = to_end < need ? to_end : 0;  // the message starts at the ring's start then
  if (head + pad + need - tail > cap) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  std::uint8_t* p = ring_.data() + at;
  if (pad != 0) {
    const Header h{static_cast<std::uint32_t>(pad - sizeof(Header)), kPad, 0, 0};
    std::memcpy(p, &h, sizeof h);
    p = ring_.data();
  }
  const Header h{static_cast<std::uint32_t>(size), static_cast<std::uint16_t>(topic), 0, time_ns};
  std::memcpy(p, &h, sizeof h);
  pending_ = head + pad + need;
  return p + sizeof(Header);
}

void Recorder::commit() {
  if (pending_ != 0) head_.store(pending_, std::memory_order_release);
  pending_ = 0;
}

bool Recorder::post(int topic, std::uint64_t time_ns, const void* data, std::size_t size) {
  std::uint8_t* p = reserve(topic, size, time_ns);
  if (p == nullptr) return false;
  if (size != 0) std::memcpy(p, data, size);
  commit();
  return true;
}

bool Recorder::drain() {
  const std::size_t cap = ring_.size();
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  if (tail == head) return false;
  while (tail != head) {
    const std::uint8_t* p = ring_.data() + static_cast<std::size_t>(tail % cap);
    Header h;
    std::memcpy(&h, p, sizeof h);
    if (h.topic != kPad && !stopped_.load(std::memory_order_relaxed)) {
      const Topic& t = topics_[h.topic];
      const std::size_t n = t.encoder(p + sizeof(Header), h.size, h.time_ns, encoded_.data(), encoded_.size());
      if (n != 0 && sink_ != nullptr) sink_->on_message(static_cast<int>(h.topic), h.time_ns, encoded_.data(), n);
      if (n == 0 || (file_ && !mcap_.write(t.channel, h.time_ns, h.time_ns, encoded_.data(), n))) {
        dropped_.fetch_add(1, std::memory_order_relaxed);
        if (!mcap_.error().empty() && !stopped_.load()) {
          {
            std::lock_guard<std::mutex> lock(error_mutex_);
            error_ = mcap_.error();
          }
          stopped_ = true;
        }
      } else {
        written_.fetch_add(1, std::memory_order_relaxed);
        bytes_.store(mcap_.counts().bytes, std::memory_order_relaxed);
      }
    } else if (h.topic != kPad) {
      dropped_.fetch_add(1, std::memory_order_relaxed);  // after the recording stopped
    }
    tail += h.topic == kPad ? sizeof(Header) + h.size : entry_bytes(h.size);
    tail_.store(tail, std::memory_order_release);
  }
  return true;
}

void Recorder::writer_loop() {
  writer_running_.store(true, std::memory_order_release);
  for (;;) {
    if (drain()) continue;
    if (quit_.load(std::memory_order_acquire)) {
      drain();  // what was committed before the quit
      return;
    }
    // The loop never signals (no system call on its side): the writer looks every 2 ms.
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void Recorder::stop() {
  if (!open_) return;
  if (started_) {
    quit_.store(true, std::memory_order_release);
    writer_.join();
    started_ = false;
  } else {
    drain();
  }
  const bool closed = !file_ || mcap_.close();
  bytes_ = mcap_.counts().bytes;
  if (!closed && !mcap_.error().empty()) {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (error_.empty()) error_ = mcap_.error();
    stopped_ = true;
  }
  open_ = false;
}

RecorderCounts Recorder::counts() const {
  RecorderCounts c;
  c.messages = written_.load(std::memory_order_relaxed);
  c.dropped = dropped_.load(std::memory_order_relaxed);
  c.bytes = bytes_.load(std::memory_order_relaxed);
  c.stopped = stopped_.load(std::memory_order_relaxed);
  return c;
}

std::string Recorder::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

}  // namespace stereonav::app
