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

void SgmMatcher::worker_loop(int part) {
  std::uint64_t seen = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++started_;
  }
  changed_.notify_all();
  for (;;) {
    Job job = Job::kNone;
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

void SgmMatcher::do_job(Job job, int part) {
  switch (job) {
    case Job::kCensus: census_rows(part); break;
    case Job::kUp: up_pass(part); break;
    case Job::kRows: row_pass(part); break;
    case Job::kMedian: median_rows(part); break;
    case Job::kNone: break;
  }
}

}  // namespace stereonav::stereo
