// The control thread made real-time at the end of init (issue 20; docs/app.md "Real time"):
// memory locked (mlockall: no page fault stalls a cycle), SCHED_FIFO at a priority, pinned to a
// CPU. Each is the config's `realtime:` section; the kernel may refuse (no CAP_IPC_LOCK /
// CAP_SYS_NICE / RLIMIT_RTPRIO, a CPU that does not exist): a clear ConfigFileError naming what
// to grant, or with `optional: true` a logged warning and the loop as it was. The system calls
// are behind an interface so that the refusals are tested exactly.
#pragma once

#include <string>

namespace stereonav::app {

struct RealtimeConfig {
  bool lock_memory = false;
  int priority = 0;   // 0: SCHED_OTHER (unchanged); 1..99: SCHED_FIFO at this priority
  int cpu = -1;       // -1: any CPU; else pin the control thread to it
  bool optional = false;  // refused by the kernel: warn and go on instead of refusing to start
  bool any() const { return lock_memory || priority > 0 || cpu >= 0; }
};

// What the kernel is asked; 0 or an errno.
class RealtimeOs {
 public:
  virtual ~RealtimeOs() = default;
  virtual int lock_memory() = 0;                 // mlockall(MCL_CURRENT | MCL_FUTURE)
  virtual int set_fifo_priority(int priority) = 0;  // this thread: SCHED_FIFO
  virtual int pin_to_cpu(int cpu) = 0;           // this thread: affinity {cpu}
};
RealtimeOs& system_realtime_os();

struct RealtimeApplied {
  bool memory_locked = false;
  int priority = 0;  // SCHED_FIFO priority in effect (0: SCHED_OTHER)
  int cpu = -1;      // pinned to (-1: not pinned)
  std::string warnings;  // what was refused, when optional (one line each)
};

// Applies `cfg` to the calling thread; ConfigFileError on a refusal unless cfg.optional.
RealtimeApplied apply_realtime(const RealtimeConfig& cfg, RealtimeOs& os);

}  // namespace stereonav::app
