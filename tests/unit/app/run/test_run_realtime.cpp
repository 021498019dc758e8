// The control thread's real-time settings (run/realtime.h) and the loop's period statistics
// (run/period_stats.h, summary.json `loop`): each refusal by the kernel is a start error that says
// what to grant, or with `optional` a warning and the loop as it was; what was applied is in the
// summary; the real system calls either take effect (checked in a child with sched_getscheduler)
// or are refused with the errno's text; the period quantiles are exact to a bin.
#include <gtest/gtest.h>
#include <sched.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "in_child.h"
#include "run/period_stats.h"
#include "run/realtime.h"
#include "run_rig.h"

namespace stereonav::app::test {
namespace {

class FakeOs final : public RealtimeOs {
 public:
  int lock_memory() override {
    ++calls;
    return lock_error;
  }
  int set_fifo_priority(int p) override {
    ++calls;
    priority = p;
    return fifo_error;
  }
  int pin_to_cpu(int c) override {
    ++calls;
    cpu = c;
    return cpu_error;
  }
  int lock_error = 0, fifo_error = 0, cpu_error = 0, calls = 0, priority = 0, cpu = -1;
};

TEST(Realtime, NothingAskedNothingDone) {
  FakeOs os;
  const RealtimeApplied a = apply_realtime(RealtimeConfig{}, os);
  EXPECT_EQ(os.calls, 0);
  EXPECT_FALSE(a.memory_locked);
  EXPECT_EQ(a.priority, 0);
  EXPECT_EQ(a.cpu, -1);
}

TEST(Realtime, AppliedSettingsAreReported) {
  FakeOs os;
  RealtimeConfig c;
  c.lock_memory = true;
  c.priority = 70;
  c.cpu = 3;
  const RealtimeApplied a = apply_realtime(c, os);
  EXPECT_TRUE(a.memory_locked);
  EXPECT_EQ(a.priority, 70);
  EXPECT_EQ(os.priority, 70);
  EXPECT_EQ(a.cpu, 3);
  EXPECT_EQ(os.cpu, 3);
  EXPECT_TRUE(a.warnings.empty());
}

TEST(Realtime, EachRefusalIsAStartErrorThatSaysWhatToGrant) {
  RealtimeConfig c;
  c.lock_memory = true;
  c.priority = 50;
  c.cpu = 1;
  struct Case {
    int FakeOs::*error;
    const char* key;
    const char* grant;
  };
  for (const Case k : {Case{&FakeOs::lock_error, "realtime.lock_memory", "CAP_IPC_LOCK"},
                       Case{&FakeOs::fifo_error, "realtime.priority", "CAP_SYS_NICE"},
                       Case{&FakeOs::cpu_error, "realtime.cpu", "CPUAffinity"}}) {
    FakeOs os;
    os.*k.error = EPERM;
    try {
      apply_realtime(c, os);
      ADD_FAILURE() << k.key << " refused but no error";
    } catch (const ConfigFileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(k.key), std::string::npos) << what;
      EXPECT_NE(what.find(k.grant), std::string::npos) << what;
      EXPECT_NE(what.find(std::strerror(EPERM)), std::string::npos) << what;
      EXPECT_NE(what.find("realtime.optional"), std::string::npos) << what;
    }
  }
}

TEST(Realtime, OptionalRefusalsAreWarningsAndTheRestIsApplied) {
  FakeOs os;
  os.fifo_error = EPERM;
  RealtimeConfig c;
  c.lock_memory = true;
  c.priority = 50;
  c.cpu = 0;
  c.optional = true;
  const RealtimeApplied a = apply_realtime(c, os);
  EXPECT_TRUE(a.memory_locked);
  EXPECT_EQ(a.priority, 0);
  EXPECT_EQ(a.cpu, 0);
  EXPECT_NE(a.warnings.find("WARNING: realtime.priority"), std::string::npos) << a.warnings;
}

// The real kernel, in a child (the settings would stay with the test process): SCHED_FIFO takes
// effect, or the refusal names the errno (an unprivileged machine).
TEST(Realtime, TheSystemCallsTakeEffectOrAreRefusedClearly) {
  const stereonav::test::ChildOutcome r = stereonav::test::in_child([] {
    RealtimeConfig c;
    c.priority = 10;
    c.cpu = 0;
    try {
      const RealtimeApplied a = apply_realtime(c, system_realtime_os());
      cpu_set_t set;
      CPU_ZERO(&set);
      sched_getaffinity(0, sizeof set, &set);
      const bool fifo = sched_getscheduler(0) == SCHED_FIFO;
      return std::string(a.priority == 10 && fifo && CPU_COUNT(&set) == 1 && CPU_ISSET(0, &set) ? "applied" : "not in effect");
    } catch (const ConfigFileError& e) {
      return std::string("refused: ") + e.what();
    }
  });
  ASSERT_TRUE(r.exited);
  if (r.text.rfind("refused: ", 0) == 0) {
    EXPECT_NE(r.text.find("refused by the kernel ("), std::string::npos) << r.text;
    std::printf("the kernel refused here: %s\n", r.text.c_str());
  } else {
    EXPECT_EQ(r.text, "applied");
  }
}

TEST(PeriodStats, QuantilesToABinAndTheExactMaximum) {
  PeriodStats s;
  s.init();
  for (int i = 0; i < 98; ++i) s.add(100000000);  // 100 ms
  s.add(150000000);
  s.add(412345678);
  EXPECT_EQ(s.count(), 100u);
  EXPECT_NEAR(s.quantile_ms(0.5), 100.0, 0.05 + 1e-9);
  EXPECT_NEAR(s.quantile_ms(0.99), 150.0, 0.05 + 1e-9);
  EXPECT_DOUBLE_EQ(s.max_ms(), 412.345678);
  s.add(5000000000);  // past the last bin: the maximum still exact
  EXPECT_DOUBLE_EQ(s.max_ms(), 5000.0);
  EXPECT_NEAR(s.quantile_ms(1.0), 5000.0, 1e-9);
}

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// In the loop: a refusal stops the start (nothing driven), optional runs on; the summary says
// what was applied and how the period went.
TEST(RunRealtime, ARefusedPriorityStopsTheStartUnlessOptional) {
  FakeOs os;
  os.fifo_error = EPERM;
  {
    RunRig rig;
    rig.config.realtime.priority = 60;
    rig.ports.realtime_os = &os;
    EXPECT_THROW(rig.start(), ConfigFileError);
  }
  RunRig rig;
  rig.config.realtime.priority = 60;
  rig.config.realtime.lock_memory = true;
  rig.config.realtime.optional = true;
  rig.ports.realtime_os = &os;
  rig.out_dir = ::testing::TempDir() + "/stereonav_run_realtime";
  std::filesystem::create_directories(rig.out_dir);
  rig.start();
  for (int i = 0; i < 30 && rig.step(); ++i) {
  }
  rig.loop->end();
  const std::string s = slurp(rig.out_dir + "/summary.json");
  EXPECT_NE(s.find("\"loop\":{"), std::string::npos) << s;
  EXPECT_NE(s.find("\"memory_locked\":true"), std::string::npos) << s;
  EXPECT_NE(s.find("\"priority\":0"), std::string::npos) << s;
  EXPECT_NE(s.find("\"period_ms_p99\":"), std::string::npos) << s;
  EXPECT_NE(s.find("\"rate_hz\":10"), std::string::npos) << s;
}

}  // namespace
}  // namespace stereonav::app::test
