// The operator's inputs to a run: goals, re-arms and cancels as text, from a Unix datagram socket
// (goal.socket: each datagram one command) and a watched file (goal.file: its last non-empty line,
// re-read when its mtime changes). Both go through one dispatch to a GoalSink. No allocation after
// open() (stack buffers, strtod).
#pragma once

#include <time.h>

#include <cstdint>
#include <string>

namespace stereonav::app {

enum class GoalCommand : std::uint8_t { kNone, kGoal, kRearm, kCancel };

// "X Y" or "X,Y" (metres, map frame) -> kGoal with *x, *y; "rearm"; "cancel"; anything else kNone.
GoalCommand parse_goal_text(const char* text, float* x, float* y);

// What the loop does with a command; `source` names the input ("socket", "goal file").
class GoalSink {
 public:
  virtual ~GoalSink() = default;
  virtual void on_goal(float x_m, float y_m, const char* source) = 0;
  virtual void on_rearm(const char* source) = 0;
  virtual void on_cancel(const char* source) = 0;
  virtual void on_refused(const char* /*text*/, const char* /*source*/) {}  // text that is no command
};

// The one dispatch of both inputs: parses `text` and calls the sink. Returns what it was.
GoalCommand dispatch_goal_text(const char* text, const char* source, GoalSink& sink);

class GoalInputs {
 public:
  static constexpr std::int64_t kFileCheckPeriodNs = 200000000;  // 5 checks per second of loop time

  GoalInputs() = default;
  GoalInputs(const GoalInputs&) = delete;
  GoalInputs& operator=(const GoalInputs&) = delete;
  ~GoalInputs();  // closes and unlinks the socket

  // Init: binds `socket_path` ("" = none; an old socket file is replaced) and remembers
  // `file_path` ("" = none). Throws ConfigFileError naming goal.socket.
  void open(const std::string& socket_path, const std::string& file_path);
  // Every datagram waiting on the socket, then the file when due and changed.
  void poll(std::int64_t now_ns, GoalSink& sink);
  bool any() const { return socket_fd_ >= 0 || !file_path_.empty(); }

 private:
  int socket_fd_ = -1;
  std::string socket_path_, file_path_;
  struct timespec file_mtime_ = {0, 0};
  std::int64_t next_file_check_ns_ = 0;
};

}  // namespace stereonav::app
