// The live view (`run --live [ADDR:]PORT`, docs/recording.md): a Foxglove WebSocket protocol server
// (subprotocol foxglove.websocket.v1: serverInfo and advertise on connect, subscribe / unsubscribe,
// binary Message Data frames) serving the recording's topics, encoded as they are for the file.
//
// It is the recorder's sink (out/recorder.h): the writer thread, never the loop, copies each
// encoded message into the queue of every client subscribed to its topic. Each client's queue is a
// fixed byte ring sized at connect; when a slow client's queue is full its oldest messages are
// dropped and counted, so nothing waits for a client. The network runs on its own thread
// (Boost.Beast / Asio); connections allocate there, counted apart from the loop's allocations
// (hal::alloc_guard::mark_thread_outside_loop).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "out/recorder.h"

namespace stereonav::app {

struct LiveLimits {
  int max_clients = 4;
  std::size_t client_queue_bytes = std::size_t{16} << 20;  // per client: a few frames of images
  std::size_t largest_message = std::size_t{8} << 20;      // encoded; larger ones are not sent
};

struct LiveCounts {
  std::uint64_t clients = 0;          // connections that completed the handshake
  std::uint64_t clients_refused = 0;  // over max_clients, or without the foxglove.websocket.v1 subprotocol
  std::uint64_t messages_sent = 0;    // Message Data frames written to clients
  std::uint64_t messages_dropped = 0; // dropped from a slow client's full queue (oldest first), or too large
  std::uint64_t bytes_sent = 0;
  std::uint64_t allocations = 0;      // on the network thread (connections), outside the loop's count
};

// "[ADDR:]PORT" -> address (127.0.0.1 when none is given) and port 1..65535 (0: any free port).
// False with *error when it is not one.
bool parse_live_endpoint(const std::string& text, std::string* address, int* port, std::string* error);

class LiveServer final : public RecordSink {
 public:
  LiveServer();
  ~LiveServer() override;  // stop()
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  // Init: binds and listens. False with *error (address in use, no such address, no permission).
  bool open(const std::string& address, int port, const LiveLimits& limits, std::string* error);
  int port() const { return port_; }  // the bound port
  // Init, after the topics were added: starts the network thread.
  bool start();
  void stop();
  LiveCounts counts() const;

  // RecordSink (the recorder's writer thread).
  void on_topic(int index, const std::string& topic, const std::string& schema_name, const std::string& json_schema) override;
  void on_message(int topic, std::uint64_t time_ns, const char* data, std::size_t size) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

}  // namespace stereonav::app
