// The CAN bus as the drive sees it, with a tap for the recording (/can: every frame sent and
// received, with its direction). The composition puts it between the bus and the drive; the loop
// attaches the recorder when --record is given. Without one it only forwards.
#pragma once

#include "out/record_topics.h"
#include "stereonav/hal/can_bus.h"
#include "stereonav/hal/clock.h"

namespace stereonav::app {

class CanTap final : public hal::CanBus {
 public:
  explicit CanTap(hal::CanBus& inner) : inner_(inner) {}
  // The recorder and topic to copy frames to, stamped on `clock` (null recorder: none).
  void attach(Recorder* recorder, int topic, const hal::Clock* clock) {
    recorder_ = recorder;
    topic_ = topic;
    clock_ = clock;
  }
  hal::CanStatus send(const hal::CanFrame& frame) override {
    const hal::CanStatus s = inner_.send(frame);
    if (s == hal::CanStatus::kOk && recorder_ != nullptr) post_can(*recorder_, topic_, stamp(), frame, true);
    return s;
  }
  hal::CanStatus receive(hal::CanFrame& frame) override {
    const hal::CanStatus s = inner_.receive(frame);
    if (s == hal::CanStatus::kOk && recorder_ != nullptr) post_can(*recorder_, topic_, stamp(), frame, false);
    return s;
  }
  // The loop's cycle time: frames are stamped with the cycle that sent or received them (what
  // replay hands back per cycle), not with the clock's reading inside it.
  void set_time(std::int64_t cycle_ns) { cycle_ns_ = cycle_ns; }
  hal::CanBusState state() const override { return inner_.state(); }
  hal::CanCounters counters() const override { return inner_.counters(); }

 private:
  std::uint64_t stamp() const {
    const std::int64_t t = cycle_ns_ >= 0 ? cycle_ns_ : clock_ != nullptr ? clock_->now_ns() : 0;
    return t > 0 ? static_cast<std::uint64_t>(t) : 0u;
  }
  hal::CanBus& inner_;
  Recorder* recorder_ = nullptr;
  int topic_ = -1;
  const hal::Clock* clock_ = nullptr;
  std::int64_t cycle_ns_ = -1;  // < 0: not set, the clock's time
};

}  // namespace stereonav::app
