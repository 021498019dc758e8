// A fixed ring of preallocated frame slots between libuvc's streaming thread (producer) and
// StereoCamera::grab (consumer). All memory is allocated in the constructor; push/pop never
// allocate. When the consumer falls behind, the oldest unread frame is overwritten (the consumer
// sees the gap in the sequence numbers).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>

#include "stereonav/hal/clock.h"

namespace stereonav::hal::uvc {

class FrameRing {
 public:
  FrameRing(std::size_t slots, std::size_t slot_bytes);

  // Producer: copies `bytes` (<= slot_bytes, else refused: false) into the next slot.
  bool push(const std::uint8_t* data, std::size_t bytes, std::int64_t timestamp_ns, std::uint64_t sequence);

  // Consumer: waits until a frame is ready or `clock` passes `deadline_ns` (checked at least every
  // `poll_ns` of real time, so a FakeClock deadline is honoured too). Returns false on timeout or
  // when interrupt() was called.
  bool wait(const Clock& clock, std::int64_t deadline_ns, std::int64_t poll_ns = 5'000'000);
  // Consumer: hands the oldest ready frame to `use(data, bytes, timestamp_ns, sequence)` under the
  // ring's lock, then frees its slot. false when none is ready.
  template <typename F>
  bool pop(F&& use) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_ == 0) return false;
    const Slot& s = slots_[tail_];
    use(static_cast<const std::uint8_t*>(s.data.get()), s.bytes, s.timestamp_ns, s.sequence);
    tail_ = (tail_ + 1) % n_;
    --count_;
    return true;
  }
  // Wakes a waiting consumer (device lost, stop()).
  void interrupt();
  void clear();
  std::uint64_t overwritten() const;

 private:
  struct Slot {
    std::unique_ptr<std::uint8_t[]> data;
    std::size_t bytes = 0;
    std::int64_t timestamp_ns = 0;
    std::uint64_t sequence = 0;
  };
  std::size_t n_;
  std::size_t slot_bytes_;
  std::unique_ptr<Slot[]> slots_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::size_t head_ = 0;  // next slot to write
  std::size_t tail_ = 0;  // oldest unread
  std::size_t count_ = 0;
  std::uint64_t overwritten_ = 0;
  bool interrupted_ = false;
};

}  // namespace stereonav::hal::uvc
