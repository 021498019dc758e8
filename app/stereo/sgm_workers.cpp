// The semi-global matcher's thread pool: workers started at init wait for a job (a pass of
// sgm_paths.cpp or sgm_select.cpp), run their part of it and report back; a barrier for passes
// whose rows depend on their neighbours. No allocation after init.
#include <mutex>
#include <thread>

#include "stereonav/stereo/sgm_matcher.h"

namespace stereonav::stereo {

SgmMatcher::~SgmMatcher() { stop_workers(); }

void SgmMatcher::stop_workers() {
  if (workers_.empty()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  quit_ = false;
  started_ = 0;
}

namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// About 0.1 ms of pause instructions; true once ready() holds.
template <typename Ready>
bool poll(Ready ready) {
  for (int i = 0; i < 4096; ++i) {
    if (ready()) return true;
    cpu_relax();
  }
  return false;
}

}  // namespace

void SgmMatcher::worker_loop(int part) {
  std::uint64_t seen = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++started_;
  }
  changed_.notify_all();
  for (;;) {
    Job job = Job::kNone;
    poll([&] { return job_serial_.load(std::memory_order_acquire) != seen; });  // the frame's next job
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return quit_ || job_serial_ != seen; });
      if (quit_) return;
      seen = job_serial_;
      job = job_;
    }
    do_job(job, part);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --running_;
    }
    changed_.notify_all();
  }
}

void SgmMatcher::run(Job job) {
  if (threads_ > 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    running_ = threads_ - 1;
    ++job_serial_;
  }
  changed_.notify_all();
  do_job(job, 0);
  if (threads_ > 1) {
    if (poll([this] { return running_.load(std::memory_order_acquire) == 0; })) return;
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return running_ == 0; });
  }
}

void SgmMatcher::barrier() {
  if (threads_ == 1) return;
  std::unique_lock<std::mutex> lock(mutex_);
  const std::uint64_t gen = barrier_gen_;
  if (++barrier_count_ == threads_) {
    barrier_count_ = 0;
    ++barrier_gen_;
    lock.unlock();
    changed_.notify_all();
    return;
  }
  changed_.wait(lock, [&] { return barrier_gen_ != gen; });
}

// The block above is normally a few microseconds from done: poll (about 0.1 ms of pause
// instructions), then yield the core (others may run; a while of this covers a preempted
// neighbour); true once ready() holds. Only then do the callers sleep: waking a sleeping thread
// costs 0.1 ms or more per hand-off in a VM, and a frame has hundreds of hand-offs.
template <typename Ready>
static bool poll_then_yield(Ready ready) {
  if (poll(ready)) return true;
  for (int i = 0; i < 20000; ++i) {
    if (ready()) return true;
    std::this_thread::yield();
  }
  return false;
}

void SgmMatcher::wait_rows_down(int y0) {
  auto ready = [&] { return rows_down_.load(std::memory_order_acquire) >= y0; };
  if (poll_then_yield(ready)) return;
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, ready);
}

void SgmMatcher::publish_rows_down(int y1) {
  {
    std::lock_guard<std::mutex> lock(mutex_);  // a waiter between its check and its sleep holds it
    rows_down_.store(y1, std::memory_order_release);
  }
  changed_.notify_all();
}

void SgmMatcher::publish_down(int part, int y, int x) {
  down_progress_[static_cast<std::size_t>(part)].v.store(static_cast<long long>(y) * (width_ + 1) + x);  // seq_cst:
  if (down_sleepers_.load() > 0) {  // ordered before this load, so a sleeper either sees it or is counted
    { std::lock_guard<std::mutex> lock(mutex_); }
    changed_.notify_all();
  }
}

void SgmMatcher::wait_down(int y, int x) {
  const int part = (y / static_cast<int>(kBlock8)) % threads_;
  const long long need = static_cast<long long>(y) * (width_ + 1) + x;
  const std::atomic<long long>& v = down_progress_[static_cast<std::size_t>(part)].v;
  if (poll_then_yield([&] { return v.load(std::memory_order_acquire) >= need; })) return;
  std::unique_lock<std::mutex> lock(mutex_);
  down_sleepers_.fetch_add(1);
  changed_.wait(lock, [&] { return v.load() >= need; });
  down_sleepers_.fetch_sub(1);
}

void SgmMatcher::do_job(Job job, int part) {
  switch (job) {
    case Job::kCensus: census_rows(part); break;
    case Job::kUp: config_.paths != 8 ? up_pass_bytes(part) : up_pass(part); break;
    case Job::kRows: config_.paths != 8 ? row_pass_bytes(part) : row_pass(part); break;
    case Job::kMedian: median_rows(part); break;
    case Job::kNone: break;
  }
}

}  // namespace stereonav::stereo
