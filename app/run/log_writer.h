// The run's log: severity levels, journald's `<N>` priority prefixes when stdout is the journal
// ($JOURNAL_STREAM names it, sd-daemon(3)), and the writes off the control thread: log_line()
// copies the line into a fixed ring and a writer thread started at init writes it, so a slow
// terminal or a full pipe never stalls a cycle. A full ring drops the line and counts it; the
// writer then says how many were lost. Before start() and after stop() lines are written at once.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <thread>

namespace stereonav::app {

// syslog(3) priorities, as journald reads them from a "<N>" line prefix.
enum class Severity : std::uint8_t { kError = 3, kWarning = 4, kNotice = 5, kInfo = 6, kDebug = 7 };

class LogWriter {
 public:
  static constexpr std::size_t kLines = 256;
  static constexpr std::size_t kLineBytes = 768;  // the counters line is the longest (~640)

  explicit LogWriter(std::FILE* out = stdout) : out_(out) {}
  ~LogWriter() { stop(); }
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // The `<N>` prefix on or off; from_environment(): on when $JOURNAL_STREAM's device:inode is
  // this writer's output (systemd sets it for a unit whose stdout is the journal).
  void set_journal(bool on) { journal_ = on; }
  bool journal() const { return journal_; }
  bool journal_from_environment() const;

  void start();  // the writer thread (init time)
  void stop();   // drains the ring, then joins the thread; idempotent
  // Never blocks on the output and never allocates: the line (truncated to kLineBytes - 1) goes
  // into the ring, or is dropped and counted when it is full.
  void write(Severity s, const char* line);
  // Waits until every line queued so far is written (tests; the end of a run).
  void flush();
  std::uint64_t dropped() const { return dropped_.load(); }
  std::uint64_t written() const { return written_.load(); }

 private:
  struct Line {
    Severity severity;
    char text[kLineBytes];
  };
  void emit(Severity s, const char* text);  // to out_, with the prefix
  void run();

  std::FILE* out_;
  bool journal_ = false;
  std::mutex mu_;
  std::condition_variable wake_, drained_;
  Line ring_[kLines];
  std::size_t head_ = 0, count_ = 0;
  bool running_ = false, stopping_ = false, busy_ = false;
  std::uint64_t dropped_reported_ = 0;
  std::atomic<std::uint64_t> dropped_{0}, written_{0};
  std::thread thread_;
};

// The process's run log (log_line() writes here, at kInfo unless told).
LogWriter& run_log();

}  // namespace stereonav::app
