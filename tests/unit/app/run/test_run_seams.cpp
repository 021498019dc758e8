// The run's seams on their own: odometry into the map frame, the twist-to-axis conversion (a
// twist it cannot convert is never driven), the persisted e-stop latch, the systemd watchdog.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstring>

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include "run/latch_store.h"
#include "run/robot_motion.h"
#include "run/schema.h"
#include "run/signals.h"

namespace stereonav::app::test {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / (std::string("stereonav-") + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

TEST(OdomToMap, RotatesByTheStartYawThenMovesToTheStart) {
  const float half_pi = static_cast<float>(M_PI / 2);
  const Pose2 p = odom_to_map({1.f, 0.f, 0.f}, {2.f, 3.f, half_pi});
  EXPECT_NEAR(p.x_m, 2.f, 1e-6);  // 1 m forward of a start facing +y
  EXPECT_NEAR(p.y_m, 4.f, 1e-6);
  EXPECT_NEAR(p.yaw_rad, half_pi, 1e-6);
  const Pose2 w = odom_to_map({0.f, 0.f, 3.f}, {0.f, 0.f, 1.f});
  EXPECT_NEAR(w.yaw_rad, 4.0 - 2.0 * M_PI, 1e-5);  // wrapped into [-pi, pi]
  const Pose2 o = odom_to_map({0.f, 0.f, 0.f}, {-1.f, 5.f, 0.f});
  EXPECT_FLOAT_EQ(o.x_m, -1.f);
  EXPECT_FLOAT_EQ(o.y_m, 5.f);
}

control::DiffDriveKinematics kinematics() {
  control::DiffDriveConfig c;
  c.wheel_radius_m = 0.1;
  c.track_width_m = 0.4;
  c.max_axis_turns_s = 2.0;
  c.direction[0] = c.direction[1] = 1;
  return control::DiffDriveKinematics(c);
}

TEST(AxisSetpoint, ATwistThatCannotBeConvertedSendsZero) {
  const control::DiffDriveKinematics kin = kinematics();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Twist2d t : {Twist2d{nan, 0.0}, Twist2d{0.2, nan},
                                     Twist2d{std::numeric_limits<double>::infinity(), 0.0}}) {
    double axis[2] = {5.0, 5.0};
    EXPECT_EQ(axis_setpoint(kin, t, axis), SetpointOutcome::kRefused);
    EXPECT_EQ(axis[0], 0.0);
    EXPECT_EQ(axis[1], 0.0);
  }
}

TEST(AxisSetpoint, ConvertsAndSaysWhenItScaled) {
  const control::DiffDriveKinematics kin = kinematics();
  double axis[2] = {0.0, 0.0};
  EXPECT_EQ(axis_setpoint(kin, {0.2 * M_PI, 0.0}, axis), SetpointOutcome::kOk);  // 0.1 m wheels: 1 turn/s
  EXPECT_NEAR(axis[0], 1.0, 1e-9);
  EXPECT_NEAR(axis[1], 1.0, 1e-9);
  EXPECT_EQ(axis_setpoint(kin, {2.0 * M_PI, 0.0}, axis), SetpointOutcome::kScaled);  // 10 turns/s asked
  EXPECT_NEAR(axis[0], 2.0, 1e-9);
}

TEST(LatchStore, AStartAfterAnUncleanEndOrALatchBeginsLatched) {
  const std::string dir = temp_dir("latch") + "/state";
  bool unclean = true;
  {
    LatchStore s;
    s.open(dir);  // created
    ASSERT_TRUE(s.persisted());
    EXPECT_FALSE(s.start_latched(&unclean));
    s.mark_running();
  }
  {
    LatchStore s;  // the run above never ended cleanly
    s.open(dir);
    EXPECT_TRUE(s.start_latched(&unclean));
    EXPECT_TRUE(unclean);
    s.end_clean();
    EXPECT_FALSE(s.start_latched(&unclean));
    EXPECT_TRUE(s.persist(true));
    EXPECT_TRUE(s.on_disk());
  }
  {
    LatchStore s;  // ended cleanly but latched
    s.open(dir);
    EXPECT_TRUE(s.start_latched(&unclean));
    EXPECT_FALSE(unclean);
    EXPECT_TRUE(s.persist(false));
    EXPECT_FALSE(s.start_latched(&unclean));
  }
  LatchStore none;
  none.open("");
  EXPECT_FALSE(none.persisted());
  EXPECT_FALSE(none.start_latched(&unclean));
  EXPECT_TRUE(none.persist(true));
  fs::remove_all(fs::path(dir).parent_path());
}

TEST(LatchStore, AStateDirThatCannotBeCreatedNamesTheKey) {
  LatchStore s;
  try {
    s.open("/proc/stereonav-cannot-be-here");
    FAIL();
  } catch (const ConfigFileError& e) {
    EXPECT_NE(std::string(e.what()).find("run.state_dir"), std::string::npos) << e.what();
  }
}

TEST(SystemdWatchdog, ReadyThenWatchdogEveryInterval) {
  const std::string path = temp_dir("watchdog") + "/notify";
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  ASSERT_NE(fd, -1) << std::strerror(errno);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  auto next = [&] {
    char buf[64] = {};
    const ssize_t n = ::recv(fd, buf, sizeof buf - 1, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  };

  SystemdWatchdog w;
  // WatchdogSec=1 s: fed every 0.5 s.
  w.start(hal::SystemdNotifier::from_values(path.c_str(), "1000000", nullptr, ::getpid()), 0);
  EXPECT_EQ(w.interval_ns(), 500000000);
  EXPECT_EQ(next(), "READY=1");
  EXPECT_TRUE(w.feed(0));
  EXPECT_EQ(next(), "WATCHDOG=1");
  EXPECT_FALSE(w.feed(499999999));
  EXPECT_EQ(next(), "");
  EXPECT_TRUE(w.feed(500000000));
  EXPECT_EQ(next(), "WATCHDOG=1");

  SystemdWatchdog off;  // not under systemd: never due
  off.start(hal::SystemdNotifier::from_values(nullptr, nullptr, nullptr, ::getpid()), 0);
  EXPECT_FALSE(off.feed(0));
  ::close(fd);
  fs::remove_all(fs::path(path).parent_path());
}

}  // namespace
}  // namespace stereonav::app::test
