// The run's log writer (log_writer.h).
#include "run/log_writer.h"

#include <sys/stat.h>

#include <cstdlib>
#include <cstring>

namespace stereonav::app {

bool LogWriter::journal_from_environment() const {
  const char* js = std::getenv("JOURNAL_STREAM");  // "<device>:<inode>" of the journal's stream
  if (js == nullptr || out_ == nullptr) return false;
  unsigned long long dev = 0, ino = 0;
  if (std::sscanf(js, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (::fstat(::fileno(out_), &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

void LogWriter::emit(Severity s, const char* text) {
  if (journal_) std::fprintf(out_, "<%d>", static_cast<int>(s));
  std::fputs(text, out_);
  std::fputc('\n', out_);
  std::fflush(out_);
  written_.fetch_add(1);
}

void LogWriter::start() {
  std::lock_guard<std::mutex> lock(mu_);
  if (running_) return;
  running_ = true;
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void LogWriter::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!running_) return;
    stopping_ = true;
  }
  wake_.notify_one();
  thread_.join();
  std::lock_guard<std::mutex> lock(mu_);
  running_ = false;
}

void LogWriter::write(Severity s, const char* line) {
  std::unique_lock<std::mutex> lock(mu_);
  if (!running_) {  // before start / after stop: at once, in the caller's thread
    emit(s, line);
    return;
  }
  if (count_ == kLines) {
    dropped_.fetch_add(1);
    return;
  }
  Line& slot = ring_[(head_ + count_) % kLines];
  slot.severity = s;
  std::size_t n = 0;
  while (line[n] != '\0' && n + 1 < kLineBytes) {
    slot.text[n] = line[n];
    ++n;
  }
  slot.text[n] = '\0';
  ++count_;
  lock.unlock();
  wake_.notify_one();
}

void LogWriter::flush() {
  std::unique_lock<std::mutex> lock(mu_);
  if (!running_) {
    std::fflush(out_);
    return;
  }
  drained_.wait(lock, [this] { return count_ == 0 && !busy_; });
}

void LogWriter::run() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    wake_.wait(lock, [this] { return count_ > 0 || stopping_; });
    while (count_ > 0) {
      Line line = ring_[head_];  // copied out: the producer may refill the slot meanwhile
      head_ = (head_ + 1) % kLines;
      --count_;
      busy_ = true;
      lock.unlock();
      emit(line.severity, line.text);
      const std::uint64_t lost = dropped_.load();
      if (lost > dropped_reported_) {
        char note[96];
        std::snprintf(note, sizeof note, "log: %llu line(s) dropped (the log ring was full)",
                      static_cast<unsigned long long>(lost - dropped_reported_));
        dropped_reported_ = lost;
        emit(Severity::kWarning, note);
      }
      lock.lock();
      busy_ = false;
    }
    drained_.notify_all();
    if (stopping_) return;
  }
}

LogWriter& run_log() {
  static LogWriter log(stdout);
  return log;
}

}  // namespace stereonav::app
