#include "uvc_frame_ring.h"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace stereonav::hal::uvc {

FrameRing::FrameRing(std::size_t slots, std::size_t slot_bytes)
    : n_(std::max<std::size_t>(1, slots)), slot_bytes_(slot_bytes), slots_(new Slot[std::max<std::size_t>(1, slots)]) {
  for (std::size_t i = 0; i < n_; ++i) slots_[i].data.reset(new std::uint8_t[std::max<std::size_t>(1, slot_bytes)]);
}

bool FrameRing::push(const std::uint8_t* data, std::size_t bytes, std::int64_t timestamp_ns, std::uint64_t sequence) {
  if (bytes > slot_bytes_) return false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_ == n_) {  // full: drop the oldest unread frame
      tail_ = (tail_ + 1) % n_;
      --count_;
      ++overwritten_;
    }
    Slot& s = slots_[head_];
    std::memcpy(s.data.get(), data, bytes);
    s.bytes = bytes;
    s.timestamp_ns = timestamp_ns;
    s.sequence = sequence;
    head_ = (head_ + 1) % n_;
    ++count_;
  }
  ready_.notify_one();
  return true;
}

bool FrameRing::wait(const Clock& clock, std::int64_t deadline_ns, std::int64_t poll_ns) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (count_ > 0) return true;
    if (interrupted_) {
      interrupted_ = false;
      return false;
    }
    const std::int64_t left = deadline_ns - clock.now_ns();
    if (left <= 0) return false;
    ready_.wait_for(lock, std::chrono::nanoseconds(std::min(left, poll_ns)));
  }
}

void FrameRing::interrupt() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    interrupted_ = true;
  }
  ready_.notify_all();
}

void FrameRing::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  head_ = tail_ = count_ = 0;
  interrupted_ = false;
}

std::uint64_t FrameRing::overwritten() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return overwritten_;
}

}  // namespace stereonav::hal::uvc
