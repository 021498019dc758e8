// The closed-loop scenario suite: `stereonav run --board sim --scenario NAME --out DIR` as a child
// process, then summary.json and its state log. Every scenario: exit 0, no collision, no heap
// allocation after init, and either the goal reached or the documented reason.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <cstring>
#include <thread>

#include "cli_harness.h"

namespace stereonav::test {
namespace {

struct Change {
  std::string from, to, reason;
  double t_s;
};

class Scenario : public StereonavRun {
 protected:
  // Runs one scenario; returns summary.json parsed. `extra`: more options (--config ...).
  Json run_scenario(const std::string& name, const std::string& out, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"run", "--board", "sim", "--scenario", name, "--out", path(out)};
    args.insert(args.end(), extra.begin(), extra.end());
    last_ = stereonav(args);
    EXPECT_EQ(last_.exit_code, 0) << last_;
    const std::string text = read_file(path(out + "/summary.json"));
    if (text.empty()) throw std::runtime_error("no summary.json: " + last_.out + last_.err);
    Json j = parse_json(text);
    changes_.clear();
    for (const Json& c : at(j, "state_changes").items) {
      changes_.push_back({at(c, "from").text, at(c, "to").text, at(c, "reason").text, num(c, "t_s")});
    }
    return j;
  }

  // `stereonav run` in a child on a scenario without a goal (it would not end by itself), stdout to
  // `out_path`, with `cfg` as its --config and `dir` as --out. Returns once the loop holds for want of
  // a goal (a synchronisation on its log, not a timing), or -1 when the child could not start.
  pid_t start_idle_run(const std::string& cfg, const std::string& dir, const std::string& out_path) {
    write_file(path("idle.yaml"), "name: idle\nworld:\n  room: [0, -2, 6, 2]\nrobot:\n  start: [1, 0, 0]\n");
    const std::string scenario = path("idle.yaml");
    const pid_t pid = fork();
    if (pid == 0) {
      const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      if (out < 0 || dup2(out, 1) < 0) _exit(126);
      execl(STEREONAV_BIN, STEREONAV_BIN, "run", "--board", "sim", "--scenario", scenario.c_str(), "--config",
            cfg.c_str(), "--out", dir.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int k = 0; pid > 0 && k < 6000 && read_file(out_path).find("no goal") == std::string::npos; ++k) usleep(10000);
    return pid;
  }

  // What every scenario must satisfy.
  void expect_safe(const Json& s) {
    EXPECT_EQ(u64(s, "collisions"), 0u) << last_.out;
    EXPECT_GE(num(s, "min_clearance_m"), 0.0);
    EXPECT_EQ(u64(s, "heap_allocations_after_init"), 0u);
    EXPECT_GT(u64(s, "frames"), 10u);
    // Nearly every occupied cell lies near a true obstacle (docs/mapping.md, map_quality).
    EXPECT_GE(num(at(s, "map_quality"), "precision"), 0.95);
    // The start sequence, in order, before anything drives.
    ASSERT_GE(changes_.size(), 3u);
    EXPECT_EQ(changes_[0].from, "INIT");
    EXPECT_EQ(changes_[0].to, "WAIT_CAMERA");
    EXPECT_EQ(changes_[1].to, "WAIT_CONTROLLERS");
    EXPECT_TRUE(changes_[2].to == "HOLD" || changes_[2].to == "RUNNING") << changes_[2].to;
    for (const Change& c : changes_) EXPECT_FALSE(c.reason.empty()) << c.from << " -> " << c.to;
    for (const Change& c : changes_) EXPECT_NE(c.to, "FAULT") << c.reason;
  }

  // Index of the first change into `to` whose reason contains `fragment` at or after `from`; -1.
  int find_change(const std::string& to, const std::string& fragment, std::size_t from = 0) const {
    for (std::size_t k = from; k < changes_.size(); ++k) {
      if (changes_[k].to == to && changes_[k].reason.find(fragment) != std::string::npos) return static_cast<int>(k);
    }
    return -1;
  }

  void expect_reached(const Json& s) {
    EXPECT_TRUE(boolean(s, "reached")) << last_.out;
    EXPECT_LT(num(s, "distance_to_goal_m"), 0.35);
    EXPECT_GE(find_change("HOLD", "goal reached"), 0);
  }

  void expect_closest_reachable(const Json& s) {
    EXPECT_FALSE(boolean(s, "reached"));
    EXPECT_CONTAINS(at(s, "reason").text, "closest reachable point");
    EXPECT_FALSE(boolean(s, "goal_reachable"));
    EXPECT_CONTAINS(last_.out, "goal unreachable: stopped at the closest reachable point");
  }

  RunResult last_;
  std::vector<Change> changes_;
};

TEST_F(Scenario, DefaultReachesTheGoalAroundANewObstacleAndAPush) {
  const Json s = run_scenario("default", "out");
  expect_safe(s);
  expect_reached(s);
  EXPECT_GT(num(s, "path_length_m"), 8.0);  // at least the straight line
  // The map against the world's truth (docs/mapping.md): nearly every occupied cell near a box,
  // most of the box edges the camera saw found.
  const Json& q = at(s, "map_quality");
  EXPECT_GT(u64(q, "occupied_cells"), 100u);
  EXPECT_GE(num(q, "precision"), 0.95);
  EXPECT_GT(u64(q, "seen_cells"), 100u);
  EXPECT_GE(num(q, "recall"), 0.8);
  EXPECT_EQ(u64(q, "false_occupied_cells"),
            static_cast<std::uint64_t>(std::llround((1.0 - num(q, "precision")) * static_cast<double>(u64(q, "occupied_cells")))));
  for (const char* f : {"summary.json", "run.png", "map.yaml", "map.pgm"}) EXPECT_TRUE(fs::exists(path(std::string("out/") + f))) << f;
  // A human summary naming the files.
  EXPECT_CONTAINS(last_.out, "summary: ");
  EXPECT_CONTAINS(last_.out, "run.png");
  EXPECT_CONTAINS(last_.out, "progress t=");
}

TEST_F(Scenario, Corridor) {
  const Json s = run_scenario("corridor", "out");
  expect_safe(s);
  expect_reached(s);
}

TEST_F(Scenario, ClutteredRoom) {
  const Json s = run_scenario("cluttered", "out");
  expect_safe(s);
  expect_reached(s);
}

TEST_F(Scenario, NarrowGapStopsAtTheClosestReachablePointAndSaysSo) {
  const Json s = run_scenario("narrow_gap", "out");
  expect_safe(s);
  expect_closest_reachable(s);
  // Stopped on the start side of the dividing wall (x = 4), near the gap.
  const Json& pose = at(s, "final_pose");
  EXPECT_LT(pose.items[0].number, 4.0);
  EXPECT_GT(pose.items[0].number, 3.0);
  EXPECT_LT(std::fabs(pose.items[1].number), 0.5);
}

TEST_F(Scenario, MovingObstacleCrossing) {
  const Json s = run_scenario("moving_obstacle", "out");
  expect_safe(s);
  expect_reached(s);
  // The box crossing the path is an obstacle that comes into the way: its reaction is measured.
  EXPECT_GE(u64(at(s, "reaction"), "events"), 1u);
}

// Reaction time (summary.json `reaction`): a box appears across the corridor 1.2 m ahead at full
// speed; the robot stops short of it (the goal beyond is unreachable), and the reaction came
// within two control cycles of the frame that showed it (simulated time: exact, whatever the load).
TEST_F(Scenario, SuddenObstacleStopsShortOfItAndTheReactionIsMeasured) {
  const Json s = run_scenario("sudden_obstacle", "out");
  expect_safe(s);
  expect_closest_reachable(s);
  const Json& r = at(s, "reaction");
  EXPECT_EQ(u64(r, "appeared"), 1u);
  EXPECT_EQ(u64(r, "events"), 1u);
  EXPECT_EQ(u64(r, "unmapped"), 0u);
  EXPECT_EQ(u64(r, "unreacted"), 0u);
  EXPECT_LE(u64(r, "cycles_max"), 2u);
  // No duration asserted (it holds real compute): only that the reaction comes after the map held
  // the box, which the meter's sum guarantees whatever the load.
  EXPECT_GE(num(r, "max_ms"), num(r, "mapped_p50_ms"));
  EXPECT_DOUBLE_EQ(num(r, "p50_ms"), num(r, "max_ms"));  // one event
  EXPECT_CONTAINS(last_.out, "reaction: obstacle ");
  // Full speed when it appeared, stopped short of it (its near face 1.2 m ahead of where it was).
  const Json& pose = at(s, "final_pose");
  EXPECT_GT(num(s, "min_clearance_m"), 0.1);
  EXPECT_GT(pose.items[0].number, 3.0);
  // The goal and the camera period / loop rate the goal of the issue is checked against.
  EXPECT_NEAR(num(at(s, "camera"), "fps"), 10.0, 0.5);  // frames per second of simulated time: exact
  EXPECT_EQ(num(at(s, "loop"), "rate_hz"), 10.0);
}

// `stereonav soak` (docs/app.md "Soak"): 20k frames under the random mix of faults, per seed; every
// kind injected, the safety invariants held on every cycle (stale frames, e-stop, heartbeat loss,
// setpoint limits, no collision), nothing allocated after init, memory flat. Seeds 2 and 3 touched
// the unseen side of a box dropped by the goal until the map made such cells stale (docs/mapping.md).
class Soak : public Scenario, public ::testing::WithParamInterface<int> {};

TEST_P(Soak, TwentyThousandFramesUnderRandomFaultsHoldTheSafetyInvariants) {
  const int seed = GetParam();
  last_ = stereonav({"soak", "--frames", "20000", "--seed", std::to_string(seed), "--json", "--log", path("soak.log")});
  ASSERT_TRUE(last_.exit_code == 0 || last_.exit_code == 3) << last_;
  const Json j = parse_json(last_.out);
  EXPECT_EQ(u64(j, "frames"), 20000u);
  EXPECT_EQ(at(j, "ended").text, "");
  for (const char* kind : {"camera_dropout", "incomplete_frame", "perception_failure", "can_error_frames", "bus_off",
                           "heartbeat_loss", "heartbeat_late", "garbage_frames", "estop", "new_goal", "obstacle_ahead",
                           "clock_step"}) {
    EXPECT_GT(u64(at(j, "faults"), kind), 0u) << kind;
  }
  const Json& v = at(at(j, "violations"), "by_kind");
  for (const char* kind : {"stale_frame", "estop", "heartbeat", "limits", "collision"}) {
    EXPECT_EQ(u64(v, kind), 0u) << kind << ": " << last_.out;
  }
  EXPECT_EQ(u64(at(j, "violations"), "count"), 0u);
  EXPECT_EQ(u64(j, "allocations_after_init"), 0u);
  EXPECT_LT(num(j, "rss_growth_kb"), 1024.0);
  EXPECT_GT(u64(j, "moving_cycles"), 5000u);  // it drove, most of the time
  EXPECT_GT(u64(j, "goals_reached"), 5u);
  std::printf("soak seed %d: %llu goals reached, %llu restarts\n", seed, static_cast<unsigned long long>(u64(j, "goals_reached")),
              static_cast<unsigned long long>(u64(j, "restarts")));
}
INSTANTIATE_TEST_SUITE_P(Seeds, Soak, ::testing::Values(1, 2, 3));

// The same seed, the same run: faults, checks and outcome (the wall time aside).
TEST_F(Scenario, SoakWithTheSameSeedIsTheSameRun) {
  std::string first;
  for (int k = 0; k < 2; ++k) {
    last_ = stereonav({"soak", "--frames", "2000", "--seed", "7", "--json"});
    Json j = parse_json(last_.out);
    std::string key;
    for (const char* f : {"frames", "cycles", "setpoints_checked", "moving_cycles", "goals_reached", "restarts"}) {
      key += std::to_string(u64(j, f)) + ",";
    }
    for (const auto& [name, value] : at(j, "faults").members) key += name + "=" + value.text + ",";
    key += std::to_string(u64(at(j, "violations"), "count"));
    if (k == 0) first = key;
    else EXPECT_EQ(key, first);
  }
  EXPECT_FALSE(first.empty());
}

TEST_F(Scenario, CameraDropoutHoldsThenResumes) {
  const Json s = run_scenario("camera_dropout", "out");
  expect_safe(s);
  expect_reached(s);
  const int hold = find_change("HOLD", "stale input: newest camera frame");
  ASSERT_GE(hold, 0) << last_.out;
  // The dropout starts at 6 s: held within one control period after the 200 ms limit.
  EXPECT_GE(changes_[hold].t_s, 6.0);
  EXPECT_LE(changes_[hold].t_s, 6.0 + 0.2 + 0.1 + 1e-6);
  EXPECT_EQ(changes_[hold].from, "RUNNING");
  const int resume = find_change("RUNNING", "driving", static_cast<std::size_t>(hold));
  ASSERT_GT(resume, hold);
  EXPECT_GE(changes_[resume].t_s, 8.0);  // not before the camera is back (at 8 s)
}

TEST_F(Scenario, EstopHoldsLatchesAndResumesAfterRearm) {
  const Json s = run_scenario("estop", "out");
  expect_safe(s);
  expect_reached(s);
  const int pressed = find_change("HOLD", "e-stop asserted");
  ASSERT_GE(pressed, 0) << last_.out;
  EXPECT_NEAR(changes_[pressed].t_s, 5.0, 0.1 + 1e-6);  // the same cycle
  const int latched = find_change("HOLD", "latched until re-armed", static_cast<std::size_t>(pressed));
  ASSERT_GT(latched, pressed);
  const int resume = find_change("RUNNING", "driving", static_cast<std::size_t>(latched));
  ASSERT_GT(resume, latched);
  EXPECT_GE(changes_[resume].t_s, 7.5);  // released at 7 s, re-armed 0.5 s later
}

TEST_F(Scenario, StartInsideTheInflationEscapesAndReaches) {
  const Json s = run_scenario("start_in_inflation", "out");
  expect_safe(s);
  expect_reached(s);
}

TEST_F(Scenario, GoalInsideAnObstacleStopsAtTheClosestReachablePoint) {
  const Json s = run_scenario("goal_in_obstacle", "out");
  expect_safe(s);
  expect_closest_reachable(s);
  EXPECT_LT(num(s, "distance_to_goal_m"), 1.0);
}

TEST_F(Scenario, SecondRunUsesTheRecordedMapOfTheFirst) {
  const Json first = run_scenario("cluttered", "first");
  expect_reached(first);
  ASSERT_TRUE(fs::exists(path("first/map.yaml")));
  write_file(path("second.yaml"), "map:\n  load: first/map.yaml\n");
  const Json second = run_scenario("cluttered", "second", {"--config", path("second.yaml")});
  expect_safe(second);
  expect_reached(second);
  EXPECT_GT(u64(second, "prior_cells_loaded"), 1000u);
  EXPECT_CONTAINS(at(second, "map_loaded").text, "first/map.yaml");
  // Knowing the room, the first plan already goes around every box: fewer replans than the first
  // run, which discovered them one by one.
  EXPECT_LT(u64(second, "replans"), u64(first, "replans"));
}

// SIGHUP (a dropped ssh session), SIGINT, SIGQUIT, SIGTERM: the same controlled stop, each.
class StopSignal : public Scenario, public ::testing::WithParamInterface<int> {};

TEST_P(StopSignal, ZeroVelocityIdleOutputsWrittenExitZero) {
  const int sig = GetParam();
  write_file(path("long.yaml"), "run:\n  time_limit_s: 100000\n");
  const std::string out_path = path("sig.out");
  const pid_t pid = start_idle_run(path("long.yaml"), path("sig"), out_path);
  ASSERT_GT(pid, 0);
  ASSERT_EQ(kill(pid, sig), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  const std::string log = read_file(out_path);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << "\n" << log;
  EXPECT_EQ(WEXITSTATUS(status), 0) << log;
  EXPECT_CONTAINS(log, "stopped by signal " + std::to_string(sig));
  EXPECT_CONTAINS(log, "shutdown: zero velocity, then idle, sent to the controllers (drive was ready)");
  EXPECT_TRUE(fs::exists(path("sig/map.yaml")));
  const Json s = parse_json(read_file(path("sig/summary.json")));
  EXPECT_CONTAINS(at(s, "reason").text, "signal " + std::to_string(sig));
  EXPECT_EQ(u64(s, "heap_allocations_after_init"), 0u);
}

INSTANTIATE_TEST_SUITE_P(Each, StopSignal, ::testing::Values(SIGHUP, SIGINT, SIGQUIT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& i) {
                           switch (i.param) {
                             case SIGHUP: return std::string("SIGHUP");
                             case SIGINT: return std::string("SIGINT");
                             case SIGQUIT: return std::string("SIGQUIT");
                             default: return std::string("SIGTERM");
                           }
                         });

TEST_F(Scenario, AGoalWrittenToTheGoalFileAtRunTimeIsDrivenTo) {
  // No goal at start: the robot holds ("no goal") until the watched file names one.
  const std::string goal_file = path("goal");
  write_file(path("goal.yaml"), "run:\n  time_limit_s: 600\ngoal:\n  file: " + goal_file + "\n");
  const std::string out_path = path("goal.out");
  const pid_t pid = start_idle_run(path("goal.yaml"), path("g"), out_path);
  ASSERT_GT(pid, 0);
  write_file(path("goal.tmp"), "4.5 0.5\n");
  ASSERT_EQ(rename(path("goal.tmp").c_str(), goal_file.c_str()), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << read_file(out_path);
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_file(out_path);
  const std::string log = read_file(out_path);
  EXPECT_CONTAINS(log, "no goal");
  EXPECT_CONTAINS(log, "goal reached");
  const Json s = parse_json(read_file(path("g/summary.json")));
  EXPECT_TRUE(boolean(s, "reached")) << log;
  EXPECT_EQ(u64(s, "collisions"), 0u);
  EXPECT_EQ(u64(s, "heap_allocations_after_init"), 0u);  // reading the goal file allocates nothing
  const Json& g = at(s, "goal");
  ASSERT_EQ(g.items.size(), 2u);
  EXPECT_NEAR(g.items[0].number, 4.5, 1e-6);
  EXPECT_NEAR(g.items[1].number, 0.5, 1e-6);
}

TEST_F(Scenario, ComputeCudaWithoutAUsableDeviceFallsBackToTheCpuAndSaysWhy) {
  write_file(path("cuda.yaml"), "compute: cuda\n");
  const Json s = run_scenario("corridor", "out", {"--config", path("cuda.yaml")});
  expect_safe(s);
  expect_reached(s);
  if (last_.out.find("compute: cuda (the core pipeline on the GPU)") == std::string::npos) {
    EXPECT_CONTAINS(last_.out, "compute: cuda requested but not usable (");
    EXPECT_CONTAINS(last_.out, "): using the CPU");
  }
}

TEST_F(Scenario, UnderSystemdTheLoopSignalsReadyFeedsTheWatchdogAndSaysStopping) {
  // systemd's side of Type=notify + WatchdogSec: a datagram socket named by $NOTIFY_SOCKET.
  const std::string sock_path = path("notify.sock");
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  ASSERT_LT(sock_path.size(), sizeof addr.sun_path);
  std::memcpy(addr.sun_path, sock_path.c_str(), sock_path.size() + 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  setenv("NOTIFY_SOCKET", sock_path.c_str(), 1);
  setenv("WATCHDOG_USEC", "100000", 1);  // WatchdogSec=0.1 s: fed every 50 ms of wall time
  // Read while it runs: a datagram socket queues only net.unix.max_dgram_qlen (10) messages.
  std::vector<std::string> messages;
  std::atomic<bool> done{false};
  std::thread reader([&] {
    char buf[512];
    for (;;) {
      const ssize_t n = recv(fd, buf, sizeof buf, 0);
      if (n >= 0) {
        messages.emplace_back(buf, static_cast<std::size_t>(n));
      } else if (done.load()) {
        break;
      } else {
        usleep(1000);  // polling a non-blocking socket, not timing anything
      }
    }
  });
  const Json s = run_scenario("corridor", "out");
  done.store(true);
  reader.join();
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  close(fd);
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.front(), "READY=1");
  EXPECT_EQ(messages.back(), "STOPPING=1");
  std::size_t watchdogs = 0;
  std::vector<std::string> statuses;  // STATUS=STATE: reason at every state change
  for (const std::string& m : messages) {
    watchdogs += m == "WATCHDOG=1";
    if (m.rfind("STATUS=", 0) == 0) statuses.push_back(m);
  }
  EXPECT_GE(watchdogs, 1u);
  EXPECT_EQ(watchdogs + statuses.size() + 2, messages.size());
  ASSERT_GE(statuses.size(), 3u);
  EXPECT_EQ(statuses[0].rfind("STATUS=WAIT_CAMERA: camera started (", 0), 0u) << statuses[0];
  EXPECT_EQ(statuses[1].rfind("STATUS=WAIT_CONTROLLERS: ", 0), 0u) << statuses[1];
  bool running = false;
  for (const std::string& m : statuses) running = running || m.rfind("STATUS=RUNNING: ", 0) == 0;
  EXPECT_TRUE(running);
  EXPECT_EQ(u64(s, "heap_allocations_after_init"), 0u);  // feeding the watchdog allocates nothing
}

// --- Bad configs: a message naming the key, exit 78 (EX_CONFIG), nothing driven (no summary written). ---

class BadConfig : public StereonavRun {
 protected:
  void expect_refused(const std::string& yaml, const std::string& fragment) {
    write_file(path("bad.yaml"), yaml);
    const RunResult r = stereonav({"run", "--board", "sim", "--config", path("bad.yaml"), "--out", path("out")});
    EXPECT_EQ(r.exit_code, 78) << r;
    EXPECT_CONTAINS(r.err, fragment);
    EXPECT_CONTAINS(r.err, "nothing was driven");
    EXPECT_FALSE(fs::exists(path("out/summary.json")));
    EXPECT_EQ(r.out.find("state "), std::string::npos) << r;  // the state machine never started
  }
};

TEST_F(BadConfig, UnknownKeyIsNamed) { expect_refused("control:\n  rate_hzz: 10\n", "'control.rate_hzz': unknown key"); }
TEST_F(BadConfig, UnknownSectionIsNamed) { expect_refused("motors:\n  x: 1\n", "'motors': unknown key"); }
TEST_F(BadConfig, WrongTypeIsNamed) { expect_refused("control:\n  rate_hz: fast\n", "'control.rate_hz': must be a number"); }
TEST_F(BadConfig, OutOfRangeIsNamed) { expect_refused("control:\n  rate_hz: 5000\n", "'control.rate_hz': must be in [1, 200]"); }
TEST_F(BadConfig, BadChoiceIsNamed) { expect_refused("camera:\n  mode: mono\n", "'camera.mode': must be one of"); }
TEST_F(BadConfig, BadStereoMatcherIsNamed) {
  expect_refused("stereo:\n  matcher: census\n", "'stereo.matcher': must be one of bm, sgbm, fixed-bm, sgm");
  expect_refused("stereo:\n  sgm_paths: 6\n", "'stereo.sgm_paths': must be one of 4, 5, 8");
}
TEST_F(BadConfig, MissingMapFileIsNamed) { expect_refused("map:\n  load: nowhere.yaml\n", "'map.load': file not found"); }
// A name the OS refuses to check (a component longer than NAME_MAX) is the key's error, not a
// std::filesystem_error past the loader (found with tests/fuzz/config_files_fuzz).
TEST_F(BadConfig, MapFileNameTheOsRefusesIsNamed) {
  expect_refused("map:\n  load: " + std::string(300, 'm') + ".yaml\n", "'map.load': cannot check the file (");
}
TEST_F(BadConfig, BooleanTypeIsNamed) { expect_refused("map:\n  save: maybe\n", "'map.save': must be true or false"); }
TEST_F(BadConfig, YamlSyntaxErrorHasTheLine) { expect_refused("control:\n\trate_hz: 10\n", "bad.yaml:2"); }

TEST_F(BadConfig, MissingConfigFileIsRefused) {
  const RunResult r = stereonav({"run", "--board", "sim", "--config", path("absent.yaml")});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "--config: file not found");
}

TEST_F(BadConfig, UnknownBoardAndScenarioAreRefused) {
  RunResult r = stereonav({"run", "--board", "nosuch"});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "no board named 'nosuch'");
  r = stereonav({"run", "--board", "sim", "--scenario", "nosuch"});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "no bundled scenario named 'nosuch'");
  EXPECT_CONTAINS(r.err, "default");
}

TEST_F(BadConfig, BadScenarioFileNamesTheKey) {
  write_file(path("s.yaml"), "name: x\nrobot:\n  start: [0, 0, 0]\nworld:\n  walls:\n    - [0, 0, 1, 1]\n");
  const RunResult r = stereonav({"run", "--board", "sim", "--scenario", path("s.yaml")});
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "world.walls");
  EXPECT_CONTAINS(r.err, "axis-aligned");
}

}  // namespace
}  // namespace stereonav::test

namespace stereonav::test {
namespace {

// Every real board file compiled in parses (a schema error would name a key), and on this host
// its composition root refuses with a message instead of driving: no calibration / camera / CAN.
TEST_F(BadConfig, RealBoardsParseAndRefuseToStartWithoutTheirHardware) {
  for (const char* b : {"jetson-orin-nano", "jetson-agx-orin", "jetson-xavier-nx"}) {
    const RunResult r = stereonav({"run", "--board", b, "--out", path(b)});
    EXPECT_EQ(r.exit_code, 78) << r;
    EXPECT_CONTAINS(r.err, std::string("board ") + b + ": ");
    EXPECT_CONTAINS(r.err, "nothing was driven");
    EXPECT_EQ(r.out.find("state "), std::string::npos) << r;
    EXPECT_FALSE(fs::exists(path(std::string(b) + "/summary.json")));
  }
}

}  // namespace
}  // namespace stereonav::test

namespace stereonav::test {
namespace {

// Drive safety in the board file (issue 15): a real board needs an e-stop or an explicit
// `estop: none` (logged at every start); `watchdog: off` is logged at every start; the
// controllers' watchdog must outlast two control periods; --clear-errors is logged.
class BoardSafety : public StereonavRun {
 protected:
  RunResult run_board(const std::string& yaml, std::vector<std::string> extra = {}) {
    write_file(path("board.yaml"), yaml);
    std::vector<std::string> args = {"run", "--board", path("board.yaml")};
    args.insert(args.end(), extra.begin(), extra.end());
    return stereonav(args);
  }
  static constexpr const char* kRealBoard = "name: bare\ncamera:\n  uri: \"replay:/nonexistent\"\ncan:\n  interface: can9\n";
};

TEST_F(BoardSafety, RealBoardWithoutEstopIsAConfigError) {
  const RunResult r = run_board(kRealBoard);
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "board bare: a real board needs an e-stop");
  EXPECT_CONTAINS(r.err, "'estop: none'");
  EXPECT_CONTAINS(r.err, "nothing was driven");
}

TEST_F(BoardSafety, RealBoardWithEstopNoneStartsAndSaysSo) {
  const RunResult r = run_board(std::string(kRealBoard) + "gpio:\n  estop: none\n");
  EXPECT_EQ(r.exit_code, 78) << r;  // no calibration, camera or CAN here: refused later
  EXPECT_EQ(r.err.find("needs an e-stop"), std::string::npos) << r;
  EXPECT_CONTAINS(r.err, "WARNING board bare: gpio.estop none: this robot runs WITHOUT an e-stop");
  EXPECT_CONTAINS(r.err, "'camera.calibration' is required");
}

// A complete real board whose CAN interface is not there (this host has no AF_CAN, or no can9):
// not a config error but a device that may come, waited for (a try every second for the longer
// wait), then exit 69, which systemd restarts.
TEST_F(BoardSafety, ACanInterfaceNotThereIsWaitedForThenExit69) {
  write_file(path("stereo.yaml"),
             "%YAML:1.0\n---\nimage_width: 64\nimage_height: 48\n"
             "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 40., 0., 31.5, 0., 40., 23.5, 0., 0., 1. ]\n"
             "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
             "K2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 40., 0., 31.5, 0., 40., 23.5, 0., 0., 1. ]\n"
             "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\n"
             "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"
             "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.12, 0., 0. ]\n");
  write_file(path("wait.yaml"), "control:\n  wait_camera_s: 1.5\n  wait_controllers_s: 0.5\n");
  const RunResult r = run_board(
      "name: bare\ncamera:\n  uri: \"replay:/nonexistent\"\n  calibration: stereo.yaml\ncan:\n  interface: can9\n"
      "gpio:\n  estop: none\n",
      {"--config", path("wait.yaml")});
  EXPECT_EQ(r.exit_code, 69) << r;
  EXPECT_CONTAINS(r.out, "waiting for the board's devices: board bare: CAN: CAN interface 'can9'");
  EXPECT_CONTAINS(r.out, "(try 2)");
  EXPECT_CONTAINS(r.err, "(waited ");
  EXPECT_CONTAINS(r.err, "nothing was driven");
  EXPECT_EQ(r.out.find("state "), std::string::npos) << r;
}

TEST_F(BoardSafety, EstopNoneAndAnEstopLineContradict) {
  const RunResult r = run_board(std::string(kRealBoard) + "gpio:\n  estop: none\n  estop_chip: gpiochip0\n  estop_line: 3\n");
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "'gpio.estop'");
  EXPECT_CONTAINS(r.err, "contradict");
}

TEST_F(BoardSafety, EstopOtherThanNoneIsRefused) {
  const RunResult r = run_board(std::string(kRealBoard) + "gpio:\n  estop: later\n");
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "'gpio.estop': must be one of none");
}

TEST_F(BoardSafety, WatchdogShorterThanTwoControlPeriodsIsRefused) {
  const RunResult r = run_board("name: simx\ncan:\n  watchdog_timeout_ms: 150\n");
  EXPECT_EQ(r.exit_code, 78) << r;
  EXPECT_CONTAINS(r.err, "board simx: can.watchdog_timeout_ms 150 is not more than 2 control periods (200 ms at 10.0 Hz)");
}

TEST_F(BoardSafety, WatchdogOffAndClearErrorsAreLoggedAtStart) {
  write_file(path("short.yaml"), "run:\n  time_limit_s: 1\nmap:\n  save: false\n");
  RunResult r = run_board("name: simx\ncan:\n  watchdog: off\n", {"--config", path("short.yaml")});
  EXPECT_NE(r.exit_code, 1) << r;  // it ran
  EXPECT_CONTAINS(r.err, "WARNING board simx: can.watchdog off");
  EXPECT_EQ(r.err.find("--clear-errors"), std::string::npos) << r;
  r = stereonav({"run", "--board", "sim", "--clear-errors", "--config", path("short.yaml")});
  EXPECT_NE(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "--clear-errors: the controllers' errors are cleared at start");
  EXPECT_EQ(r.err.find("watchdog off"), std::string::npos) << r;
}

}  // namespace
}  // namespace stereonav::test
