// The live view's server (live_server.h) on Boost.Beast: one network thread runs the acceptor,
// the handshakes, each client's reads (subscribe / unsubscribe) and writes (one at a time per
// client, from its queue); the recorder's writer thread fills the queues. Protocol facts from the
// foxglove.websocket.v1 specification (github.com/foxglove/ws-protocol, docs/spec.md).
#include "out/live_server.h"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <array>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "out/json_writer.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/io/json_reader.h"

namespace stereonav::app {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

constexpr int kMaxTopics = 64;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::size_t kFrameHead = 1 + 4 + 8;  // opcode 0x01 Message Data, subscription id, timestamp

// Frames in a fixed byte ring: [u32 size][size bytes]; the oldest go to make room.
class FrameQueue {
 public:
  void init(std::size_t cap) { buf_.assign(cap, 0); }
  // False when the frame can never fit. Drops the oldest frames until it does, counting them.
  bool push(const std::uint8_t* head, std::size_t hn, const char* body, std::size_t bn, std::uint64_t* dropped) {
    const std::size_t need = 4 + hn + bn;
    if (need > buf_.size()) return false;
    while (buf_.size() - used_ < need) {
      discard();
      ++*dropped;
    }
    const std::uint32_t n = static_cast<std::uint32_t>(hn + bn);
    put(&n, 4);
    put(head, hn);
    put(body, bn);
    ++frames_;
    return true;
  }
  // The oldest frame into `out` (room for `cap`): its size, or 0 when there is none.
  std::size_t pop(std::uint8_t* out, std::size_t cap) {
    while (frames_ > 0) {
      std::uint32_t n = 0;
      get(&n, 4);
      --frames_;
      if (n <= cap) {
        get(out, n);
        return n;
      }
      skip(n);
    }
    return 0;
  }

 private:
  void put(const void* p, std::size_t n) {
    const std::size_t cap = buf_.size(), at = (head_ + used_) % cap, first = std::min(n, cap - at);
    std::memcpy(buf_.data() + at, p, first);
    std::memcpy(buf_.data(), static_cast<const std::uint8_t*>(p) + first, n - first);
    used_ += n;
  }
  void get(void* p, std::size_t n) {
    const std::size_t cap = buf_.size(), first = std::min(n, cap - head_);
    std::memcpy(p, buf_.data() + head_, first);
    std::memcpy(static_cast<std::uint8_t*>(p) + first, buf_.data(), n - first);
    skip(n);
  }
  void skip(std::size_t n) {
    head_ = (head_ + n) % buf_.size();
    used_ -= n;
  }
  void discard() {
    std::uint32_t n = 0;
    get(&n, 4);
    skip(n);
    --frames_;
  }
  std::vector<std::uint8_t> buf_;
  std::size_t head_ = 0, used_ = 0, frames_ = 0;
};

struct Session : std::enable_shared_from_this<Session> {
  explicit Session(tcp::socket s) : ws(std::move(s)) { sub.fill(-1); }
  websocket::stream<tcp::socket> ws;
  beast::flat_buffer in;
  http::request<http::string_body> req;
  // Shared with the writer thread, under m.
  std::mutex m;
  FrameQueue queue;
  std::array<std::int64_t, kMaxTopics> sub;  // the client's subscription id per channel (-1: none)
  bool open = false;
  // The network thread's.
  std::deque<std::string> texts;  // JSON messages to send first
  std::vector<std::uint8_t> out;  // the frame being written
  bool writing = false, closed = false;
};

}  // namespace

bool parse_live_endpoint(const std::string& text, std::string* address, int* port, std::string* error) {
  const std::size_t colon = text.rfind(':');
  const std::string a = colon == std::string::npos ? "127.0.0.1" : text.substr(0, colon);
  const std::string p = colon == std::string::npos ? text : text.substr(colon + 1);
  char* end = nullptr;
  const long v = std::strtol(p.c_str(), &end, 10);
  if (p.empty() || *end != '\0' || v < 0 || v > 65535 || a.empty()) {
    *error = "--live wants [ADDR:]PORT (e.g. 8765 or 0.0.0.0:8765), got '" + text + "'";
    return false;
  }
  boost::system::error_code ec;
  asio::ip::make_address(a, ec);
  if (ec) {
    *error = "--live: '" + a + "' is not an IP address";
    return false;
  }
  *address = a;
  *port = static_cast<int>(v);
  return true;
}

struct LiveServer::Impl {
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  asio::steady_timer pump_timer{io};
  std::thread thread;
  LiveLimits limits;
  struct Topic {
    std::string topic, schema_name, schema;
  };
  std::vector<Topic> topics;
  std::string server_info, advertise;
  std::mutex sessions_m;
  std::vector<std::shared_ptr<Session>> sessions;  // handshake done
  std::vector<std::shared_ptr<Session>> ticking;   // the network thread's copy each tick (max_clients)
  int pending = 0;                                  // handshakes under way (network thread)
  std::atomic<std::uint64_t> clients{0}, refused{0}, sent{0}, dropped{0}, bytes{0}, allocations{0};
  std::uint64_t alloc_start = 0;

  void accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
      if (ec) return;  // closed at stop
      handshake(std::move(socket));
      accept();
    });
  }

  void handshake(tcp::socket socket) {
    std::size_t now = 0;
    {
      std::lock_guard<std::mutex> lock(sessions_m);
      now = sessions.size();
    }
    if (now + static_cast<std::size_t>(pending) >= static_cast<std::size_t>(limits.max_clients)) {
      ++refused;
      boost::system::error_code ignored;
      socket.close(ignored);
      return;
    }
    ++pending;
    auto s = std::make_shared<Session>(std::move(socket));
    http::async_read(s->ws.next_layer(), s->in, s->req, [this, s](boost::system::error_code ec, std::size_t) {
      const auto offered = s->req[http::field::sec_websocket_protocol];
      if (ec || !websocket::is_upgrade(s->req) ||
          std::string(offered.data(), offered.size()).find(kSubprotocol) == std::string::npos) {
        --pending;
        ++refused;
        boost::system::error_code ignored;
        s->ws.next_layer().close(ignored);
        return;
      }
      s->ws.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
        res.set(http::field::sec_websocket_protocol, kSubprotocol);
        res.set(http::field::server, "stereonav");
      }));
      s->ws.async_accept(s->req, [this, s](boost::system::error_code ec2) {
        --pending;
        if (ec2) {
          ++refused;
          return;
        }
        s->queue.init(limits.client_queue_bytes);
        s->out.assign(limits.largest_message + kFrameHead, 0);
        s->texts.push_back(server_info);
        s->texts.push_back(advertise);
        s->in.consume(s->in.size());
        {
          std::lock_guard<std::mutex> lock(s->m);
          s->open = true;
        }
        {
          std::lock_guard<std::mutex> lock(sessions_m);
          sessions.push_back(s);
        }
        ++clients;
        read(s);
        pump(s);
      });
    });
  }

  void close(const std::shared_ptr<Session>& s) {
    if (s->closed) return;
    s->closed = true;
    {
      std::lock_guard<std::mutex> lock(s->m);
      s->open = false;
    }
    {
      std::lock_guard<std::mutex> lock(sessions_m);
      for (std::size_t i = 0; i < sessions.size(); ++i) {
        if (sessions[i] == s) {
          sessions.erase(sessions.begin() + static_cast<std::ptrdiff_t>(i));
          break;
        }
      }
    }
    boost::system::error_code ignored;
    beast::get_lowest_layer(s->ws).close(ignored);
  }

  void read(const std::shared_ptr<Session>& s) {
    s->ws.async_read(s->in, [this, s](boost::system::error_code ec, std::size_t) {
      if (ec) {
        close(s);
        return;
      }
      if (s->ws.got_text()) command(s, beast::buffers_to_string(s->in.data()));
      s->in.consume(s->in.size());
      read(s);
    });
  }

  // subscribe / unsubscribe; anything else gets a status warning.
  void command(const std::shared_ptr<Session>& s, const std::string& text) {
    std::string problem;
    try {
      const io::json::Value v = io::json::parse(text);
      const std::string& op = v.at("op").string();
      if (op == "subscribe") {
        std::lock_guard<std::mutex> lock(s->m);
        for (const io::json::Value& e : v.at("subscriptions").array()) {
          const std::int64_t channel = e.at("channelId").int64(), id = e.at("id").int64();
          if (channel < 1 || channel > static_cast<std::int64_t>(topics.size()) || id < 0 || id > 0xffffffffLL) {
            problem = "no channel " + std::to_string(channel);
            continue;
          }
          s->sub[static_cast<std::size_t>(channel - 1)] = id;
        }
      } else if (op == "unsubscribe") {
        std::lock_guard<std::mutex> lock(s->m);
        for (const io::json::Value& id : v.at("subscriptionIds").array()) {
          for (std::int64_t& x : s->sub) {
            if (x == id.int64()) x = -1;
          }
        }
      } else {
        problem = "operation '" + op + "' is not supported";
      }
    } catch (const io::json::JsonError& e) {
      problem = e.what();
    }
    if (!problem.empty()) {
      s->texts.push_back("{\"op\":\"status\",\"level\":1,\"message\":\"" + json_escape(problem) + "\"}");
      pump(s);
    }
  }

  // One write at a time per client: its JSON messages first, then its queue, oldest first.
  void pump(const std::shared_ptr<Session>& s) {
    if (s->writing || s->closed) return;
    if (!s->texts.empty()) {
      s->writing = true;
      s->ws.text(true);
      s->ws.async_write(asio::buffer(s->texts.front()), [this, s](boost::system::error_code ec, std::size_t) {
        s->writing = false;
        s->texts.pop_front();
        if (ec) {
          close(s);
          return;
        }
        pump(s);
      });
      return;
    }
    std::size_t n = 0;
    {
      std::lock_guard<std::mutex> lock(s->m);
      n = s->queue.pop(s->out.data(), s->out.size());
    }
    if (n == 0) return;
    s->writing = true;
    s->ws.binary(true);
    s->ws.async_write(asio::buffer(s->out.data(), n), [this, s](boost::system::error_code ec, std::size_t k) {
      s->writing = false;
      if (ec) {
        close(s);
        return;
      }
      ++sent;
      bytes += k;
      pump(s);
    });
  }

  // The writer thread never signals this thread (no allocation there): it looks every 2 ms.
  void tick() {
    pump_timer.expires_after(std::chrono::milliseconds(2));
    pump_timer.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      {
        std::lock_guard<std::mutex> lock(sessions_m);
        ticking.assign(sessions.begin(), sessions.end());  // within its capacity: no allocation
      }
      for (const auto& s : ticking) pump(s);
      ticking.clear();
      allocations = hal::alloc_guard::outside_loop_allocations() - alloc_start;
      tick();
    });
  }
};

LiveServer::LiveServer() : impl_(std::make_unique<Impl>()) {}

LiveServer::~LiveServer() { stop(); }

bool LiveServer::open(const std::string& address, int port, const LiveLimits& limits, std::string* error) {
  Impl& m = *impl_;
  m.limits = limits;
  boost::system::error_code ec;
  const tcp::endpoint ep(asio::ip::make_address(address, ec), static_cast<unsigned short>(port));
  if (!ec) m.acceptor.open(ep.protocol(), ec);
  if (!ec) m.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) m.acceptor.bind(ep, ec);
  if (!ec) m.acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    *error = "--live " + address + ":" + std::to_string(port) + ": " + ec.message();
    return false;
  }
  port_ = m.acceptor.local_endpoint().port();
  return true;
}

void LiveServer::on_topic(int index, const std::string& topic, const std::string& schema_name,
                          const std::string& json_schema) {
  Impl& m = *impl_;
  if (index != static_cast<int>(m.topics.size()) || index >= kMaxTopics) return;
  m.topics.push_back(Impl::Topic{topic, schema_name, json_schema});
}

bool LiveServer::start() {
  Impl& m = *impl_;
  if (m.thread.joinable() || !m.acceptor.is_open()) return false;
  m.server_info = "{\"op\":\"serverInfo\",\"name\":\"stereonav\",\"capabilities\":[],\"metadata\":{},\"sessionId\":\"" +
                  std::to_string(std::chrono::system_clock::now().time_since_epoch().count()) + "\"}";
  JsonWriter w;
  w.begin_object();
  w.value("op", "advertise");
  w.begin_array("channels");
  for (std::size_t i = 0; i < m.topics.size(); ++i) {
    w.begin_object();
    w.value("id", static_cast<std::uint64_t>(i + 1));
    w.value("topic", m.topics[i].topic);
    w.value("encoding", "json");
    w.value("schemaName", m.topics[i].schema_name);
    w.value("schema", m.topics[i].schema);
    w.value("schemaEncoding", "jsonschema");
    w.end_object();
  }
  w.end_array();
  w.end_object();
  m.advertise = w.str();
  m.sessions.reserve(static_cast<std::size_t>(m.limits.max_clients));
  m.ticking.reserve(static_cast<std::size_t>(m.limits.max_clients));
  m.accept();
  m.tick();
  std::atomic<bool> running{false};
  m.thread = std::thread([&m, &running] {
    hal::alloc_guard::mark_thread_outside_loop();
    m.alloc_start = hal::alloc_guard::outside_loop_allocations();
    running = true;
    m.io.run();
  });
  while (!running) std::this_thread::yield();
  return true;
}

void LiveServer::stop() {
  Impl& m = *impl_;
  if (!m.thread.joinable()) return;
  // On the network thread: no new clients, every connection closed (clients see the end).
  std::atomic<bool> closed{false};
  asio::post(m.io, [&m, &closed] {
    boost::system::error_code ignored;
    m.acceptor.close(ignored);
    m.pump_timer.cancel();
    std::vector<std::shared_ptr<Session>> now;
    {
      std::lock_guard<std::mutex> lock(m.sessions_m);
      now = m.sessions;
    }
    for (const auto& s : now) m.close(s);
    closed = true;
  });
  for (int i = 0; i < 2000 && !closed; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  m.io.stop();
  m.thread.join();
  boost::system::error_code ignored;
  m.acceptor.close(ignored);
  std::lock_guard<std::mutex> lock(m.sessions_m);
  for (const auto& s : m.sessions) {
    std::lock_guard<std::mutex> l(s->m);
    s->open = false;
  }
}

LiveCounts LiveServer::counts() const {
  const Impl& m = *impl_;
  LiveCounts c;
  c.clients = m.clients;
  c.clients_refused = m.refused;
  c.messages_sent = m.sent;
  c.messages_dropped = m.dropped;
  c.bytes_sent = m.bytes;
  c.allocations = m.allocations;
  return c;
}

void LiveServer::on_message(int topic, std::uint64_t time_ns, const char* data, std::size_t size) {
  Impl& m = *impl_;
  if (topic < 0 || topic >= static_cast<int>(m.topics.size())) return;
  std::lock_guard<std::mutex> lock(m.sessions_m);
  for (const auto& s : m.sessions) {
    std::lock_guard<std::mutex> l(s->m);
    const std::int64_t id = s->sub[static_cast<std::size_t>(topic)];
    if (!s->open || id < 0) continue;
    std::uint8_t head[kFrameHead];
    head[0] = 0x01;
    for (int i = 0; i < 4; ++i) head[1 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(id) >> (8 * i));
    for (int i = 0; i < 8; ++i) head[5 + i] = static_cast<std::uint8_t>(time_ns >> (8 * i));
    std::uint64_t dropped = 0;
    if (size > m.limits.largest_message || !s->queue.push(head, kFrameHead, data, size, &dropped)) ++dropped;
    if (dropped != 0) m.dropped += dropped;
  }
}

}  // namespace stereonav::app
