// `stereonav grab` run as a child process: on a replay directory (written with app/io's PNG
// writer, so the replay decoder is checked against the project's encoder too) and on Aravis's
// fake GigE camera process when it is installed.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>

#include <vector>

#include "cli_harness.h"
#include "gige_loopback.h"
#include "shared_data.h"  // shared_data_required(): the CI rule
#include "stereonav/io/png.h"

extern char** environ;

namespace {

using namespace stereonav::test;

constexpr int kW = 40, kH = 24;

std::vector<std::uint8_t> picture(int shift) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(kW * kH));
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) px[static_cast<std::size_t>(y * kW + x)] = static_cast<std::uint8_t>(x * 5 + y + shift);
  return px;
}

class GrabCommand : public StereonavRun {
 protected:
  // Aravis's fake GigE camera as a separate process on loopback (one at a time: see the lock in
  // tests/unit/hal/aravis), serial number `serial`, grabbed through `uri`.
  RunResult grab_from_fake_process(const char* serial, const std::string& uri, bool* skipped) {
    const char* argv[] = {"arv-fake-gv-camera-0.8", "-i", "127.0.0.1", "-s", serial, nullptr};
    pid_t pid = 0;
    RunResult r;
    *skipped = posix_spawnp(&pid, argv[0], nullptr, nullptr, const_cast<char**>(argv), environ) != 0;
    if (*skipped) return r;
    for (int attempt = 0; attempt < 5; ++attempt) {  // until the process answers GVCP
      r = stereonav({"grab", "--camera", stereonav::test::gige_test_uri(uri), "--frames", "10", "--json"});
      if (r.exit_code == 0 || r.err.find("no GigE support") != std::string::npos) break;
    }
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
    return r;
  }

  // Three left/right pairs and a calibration file.
  std::string recording() {
    const std::string dir = path("rec");
    fs::create_directory(dir);
    for (int i = 0; i < 3; ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", i);
      stereonav::io::write_png(dir + "/left_" + name, kW, kH, 1, picture(i).data());
      stereonav::io::write_png(dir + "/right_" + name, kW, kH, 1, picture(i + 50).data());
    }
    write_file(dir + "/calibration.yaml", "%YAML:1.0\nimage_width: 40\n");
    return dir;
  }
};

TEST_F(GrabCommand, ReplayDirectoryCountsEveryGrab) {
  const std::string dir = recording();
  const Json j = stereonav_json({"grab", "--camera", "replay:" + dir, "--frames", "5", "--timeout-ms", "1", "--json"});
  EXPECT_EQ(u64(j, "frames_ok"), 3u);
  EXPECT_EQ(u64(j, "frames_timeout"), 2u);  // the recording ends after three
  EXPECT_EQ(u64(j, "frames_incomplete"), 0u);
  EXPECT_EQ(u64(j, "frames_disconnected"), 0u);
  EXPECT_EQ(u64(j, "packets_lost"), 0u);
  EXPECT_EQ(u64(j, "sequence_gaps"), 0u);
  EXPECT_EQ(u64(j, "width"), static_cast<std::uint64_t>(kW));
  EXPECT_EQ(u64(j, "height"), static_cast<std::uint64_t>(kH));
  EXPECT_EQ(at(j, "kind").text, "stereo_pair");
  EXPECT_EQ(at(j, "format").text, "mono8");
  EXPECT_EQ(at(j, "calibration_file").text, dir + "/calibration.yaml");
  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
  EXPECT_GT(num(j, "fps"), 0.0);
}

TEST_F(GrabCommand, LoopAtAFixedRateAndSaveFrames) {
  const std::string dir = recording();
  const std::string out = path("saved");
  fs::create_directory(out);
  const Json j = stereonav_json(
      {"grab", "--camera", "replay:" + dir, "--frames", "8", "--fps", "100", "--loop", "--save", out, "--json"});
  EXPECT_EQ(u64(j, "frames_ok"), 8u);
  // That --fps reaches the camera: frame k is due k periods of 10 ms after the start (exact pacing
  // is tested on a fake clock in hal/replay), so the 8th cannot come before 70 ms. A lower bound
  // only: load delays frames and makes the measured rate anything (a late first frame, then the
  // overdue ones at once), so no upper bound on fps is tested. Unpaced these tiny frames take a
  // few ms.
  EXPECT_GT(num(j, "fps"), 0.0);
  EXPECT_GE(num(j, "elapsed_s"), 0.070);
  const stereonav::io::PngImage l3 = stereonav::io::read_png(out + "/left_000003.png");  // the 4th grab: file 0 again
  const stereonav::io::PngImage r1 = stereonav::io::read_png(out + "/right_000001.png");
  ASSERT_EQ(l3.width, kW);
  ASSERT_EQ(l3.channels, 1);
  EXPECT_EQ(l3.pixels, picture(0));
  EXPECT_EQ(r1.pixels, picture(51));
}

// Disparity frames are saved as 16-bit PNGs of their raw values, which `replay:` reads back: the
// saved folder grabs again to the same frames, sample for sample.
TEST_F(GrabCommand, SavedDisparityReplaysAsTheSameFrames) {
  const std::string dir = path("disp");
  fs::create_directory(dir);
  std::vector<std::vector<std::uint16_t>> frames;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::uint16_t> d(static_cast<std::size_t>(kW) * kH);
    for (std::size_t k = 0; k < d.size(); ++k) d[k] = static_cast<std::uint16_t>((k * 977 + static_cast<std::size_t>(i) * 40009) % 65536);
    char name[40];
    std::snprintf(name, sizeof name, "/disparity_%06d.png", i);
    stereonav::io::write_png16(dir + name, kW, kH, d.data());
    frames.push_back(d);
  }
  const std::string out = path("saved");
  fs::create_directory(out);
  const Json a = stereonav_json({"grab", "--camera", "replay:" + dir + "?scale=16", "--frames", "3", "--save", out, "--json"});
  EXPECT_EQ(u64(a, "frames_ok"), 3u);
  EXPECT_EQ(at(a, "kind").text, "disparity");
  EXPECT_EQ(num(a, "disparity_scale"), 16.0);
  for (int i = 0; i < 3; ++i) {
    char name[40];
    std::snprintf(name, sizeof name, "/disparity_%06d.png", i);
    EXPECT_EQ(read_file(out + name), read_file(dir + name)) << "frame " << i << ": the same PNG bytes";
  }
  // And the saved folder is a camera again.
  const Json b = stereonav_json({"grab", "--camera", "replay:" + out + "?scale=16", "--frames", "3", "--json"});
  EXPECT_EQ(u64(b, "frames_ok"), 3u);
  EXPECT_EQ(u64(b, "frames_incomplete"), 0u);
  EXPECT_FALSE(fs::exists(out + "/disparity_000000.pgm"));
}

TEST_F(GrabCommand, CameraThatCannotBeOpenedIsAnError) {
  RunResult r = stereonav({"grab", "--camera", "replay:" + path("missing"), "--json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "cannot open camera replay:");
  EXPECT_CONTAINS(r.err, "is not a directory");
  expect_no_json(r);
  r = stereonav({"grab", "--camera", "webcam0", "--json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "has no scheme");
  r = stereonav({"grab", "--camera", "sim:room"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, "board/sim");
  r = stereonav({"grab", "--frames", "3"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "--camera URI is required");
}

void expect_ten_mono_frames(const RunResult& r) {
  if (r.err.find("no GigE support") != std::string::npos) GTEST_SKIP() << "built without Aravis";
  ASSERT_EQ(r.exit_code, 0) << r;
  const Json j = parse_json(r.out);
  EXPECT_EQ(at(j, "kind").text, "mono");
  EXPECT_EQ(u64(j, "width"), 64u);
  EXPECT_EQ(u64(j, "frames_ok") + u64(j, "frames_incomplete") + u64(j, "frames_timeout"), 10u);
  EXPECT_GE(u64(j, "frames_ok"), 9u) << r.out;  // loopback without packet loss
  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
}

TEST_F(GrabCommand, FakeGigeCameraProcessAsAMonoSource) {
  const stereonav::test::LoopbackLock lock;
  bool skipped = false;
  const RunResult r = grab_from_fake_process("SNGRAB01", "gige:127.0.0.1?width=64&height=16&fps=100", &skipped);
  if (skipped && stereonav::test::shared_data_required()) FAIL() << "CI installs aravis-tools: arv-fake-gv-camera-0.8 missing";
  if (skipped) GTEST_SKIP() << "arv-fake-gv-camera-0.8 not installed (Debian: aravis-tools)";
  expect_ten_mono_frames(r);
}

// By name, as users open cameras. On a host with another interface beside loopback (eth0 here)
// Aravis found the fake through eth0's broadcast and streamed to eth0's address, where nothing
// read it: every frame timed out. Opened through the address its discovery gives, it is routed.
TEST_F(GrabCommand, FakeGigeCameraOpenedByNameGetsItsFrames) {
  const stereonav::test::LoopbackLock lock;
  bool skipped = false;
  const RunResult r = grab_from_fake_process("SNGRAB02", "gige:Aravis-Fake-SNGRAB02?width=64&height=16&fps=100", &skipped);
  if (skipped && stereonav::test::shared_data_required()) FAIL() << "CI installs aravis-tools: arv-fake-gv-camera-0.8 missing";
  if (skipped) GTEST_SKIP() << "arv-fake-gv-camera-0.8 not installed (Debian: aravis-tools)";
  expect_ten_mono_frames(r);
}

}  // namespace
