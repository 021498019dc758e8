// The control thread's real-time settings (realtime.h).
#include "run/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

#include "run/config.h"

namespace stereonav::app {
namespace {

class SystemRealtimeOs final : public RealtimeOs {
 public:
  int lock_memory() override { return mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno; }
  int set_fifo_priority(int priority) override {
    sched_param p{};
    p.sched_priority = priority;
    return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  }
  int pin_to_cpu(int cpu) override {
    if (cpu >= CPU_SETSIZE) return EINVAL;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
};

// The refusal, with what would grant it.
std::string refusal(const char* what, int err, const char* grant) {
  return std::string("realtime.") + what + ": refused by the kernel (" + std::strerror(err) + "); " + grant;
}

}  // namespace

RealtimeOs& system_realtime_os() {
  static SystemRealtimeOs os;
  return os;
}

RealtimeApplied apply_realtime(const RealtimeConfig& cfg, RealtimeOs& os) {
  RealtimeApplied a;
  auto refused = [&](const std::string& why) {
    if (!cfg.optional) throw ConfigFileError(why + " (or set realtime.optional: true to run without it)");
    a.warnings += "WARNING: " + why + "; running without it (realtime.optional)\n";
  };
  if (cfg.lock_memory) {
    const int e = os.lock_memory();
    if (e == 0) {
      a.memory_locked = true;
    } else {
      refused(refusal("lock_memory", e, "needs CAP_IPC_LOCK or a large enough RLIMIT_MEMLOCK (systemd: LimitMEMLOCK=infinity)"));
    }
  }
  if (cfg.priority > 0) {
    const int e = os.set_fifo_priority(cfg.priority);
    if (e == 0) {
      a.priority = cfg.priority;
    } else {
      refused(refusal("priority", e, "SCHED_FIFO needs CAP_SYS_NICE or RLIMIT_RTPRIO >= the priority (systemd: LimitRTPRIO=, or CPUSchedulingPolicy=fifo)"));
    }
  }
  if (cfg.cpu >= 0) {
    const int e = os.pin_to_cpu(cfg.cpu);
    if (e == 0) {
      a.cpu = cfg.cpu;
    } else {
      refused(refusal("cpu", e, "the CPU must exist and be in the process's allowed set (taskset, systemd CPUAffinity=)"));
    }
  }
  return a;
}

}  // namespace stereonav::app
