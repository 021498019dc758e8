// End-to-end tests of the stereonav binary (process, synth, dispatch) run as a child process.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "shared_data.h"
#include "cli_harness.h"
#include "cloud_builders.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/io/pcd.h"

namespace {

using namespace stereonav::test;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The reader is what the checks below stand on: it must refuse what a strict JSON parser refuses.
TEST(ProcessCommandJsonReader, ReadsNestedValuesExactly) {
  const Json j = parse_json(R"( {"a":18446744073709551615,"b":{"c":[1.5e-3,-2,null]},"s":"q\"\\\n\u0001","t":true} )");
  EXPECT_EQ(u64(j, "a"), 18446744073709551615ull);
  const auto v = at(j, "b.c");
  ASSERT_EQ(v.items.size(), 3u);
  EXPECT_DOUBLE_EQ(v.items[0].number, 1.5e-3);
  EXPECT_DOUBLE_EQ(v.items[1].number, -2.0);
  EXPECT_EQ(v.items[2].type, Json::Type::kNull);
  EXPECT_EQ(at(j, "s").text, "q\"\\\n\x01");
  EXPECT_TRUE(boolean(j, "t"));
  EXPECT_THROW(at(j, "b.missing"), std::runtime_error);
  EXPECT_THROW(u64(j, "b.c"), std::runtime_error);
}

TEST(ProcessCommandJsonReader, RefusesMalformedText) {
  for (const char* bad : {"", "{", "{}{}", "{} x", R"({"a":1,})", R"({"a":1 "b":2})", "[1,]", R"({"a":1,"a":2})",
                          R"({"a":01})", R"({"a":.5})", R"({"a":nan})", R"({"a":Infinity})", "{\"a\":\"x\ny\"}",
                          R"({'a':1})", R"({"a":"\x"})"}) {
    EXPECT_THROW(parse_json(bad), std::runtime_error) << bad;
  }
}

// ---------------------------------------------------------------------------------------------
// The synthetic room: `synth` output fed to `process`.

constexpr std::uint32_t kSynthWidth = 320;
constexpr std::uint32_t kSynthHeight = 180;

class ProcessCommand : public StereonavRun {
 protected:
  void SetUp() override {
    StereonavRun::SetUp();
    if (HasFatalFailure()) return;
    synth_pcd_ = path("room.pcd");
    truth_ = stereonav_json({"synth", "--out", synth_pcd_, "--width", std::to_string(kSynthWidth), "--height",
                             std::to_string(kSynthHeight), "--json"});
  }

  std::string synth_pcd_;
  Json truth_;
};

TEST_F(ProcessCommand, SynthJsonDescribesTheFileItWrote) {
  EXPECT_TRUE(fs::exists(synth_pcd_));
  EXPECT_EQ(at(truth_, "out").text, synth_pcd_);
  EXPECT_EQ(u64(truth_, "width"), kSynthWidth);
  EXPECT_EQ(u64(truth_, "height"), kSynthHeight);
  EXPECT_GT(u64(truth_, "valid_points"), 0u);
  EXPECT_LE(u64(truth_, "valid_points"), std::uint64_t{kSynthWidth} * kSynthHeight);
  EXPECT_NEAR(norm(vec3(truth_, "floor_optical.normal")), 1.0, 1e-5);
  EXPECT_GT(num(truth_, "floor_optical.d"), 0.0);
}

TEST_F(ProcessCommand, JsonOutputHasTheContractFieldsAndFindsTheTrueFloor) {
  const RunResult r = stereonav({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                 "--repeat", "5", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  // One JSON object on one line, nothing else on stdout.
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.back(), '\n');
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << r;
  const Json j = parse_json(r.out);
  ASSERT_EQ(j.type, Json::Type::kObject) << r.out;

  for (const char* field : {"points_in", "points_valid", "points_kept", "voxels", "floor.inliers", "obstacle_points",
                            "heap_allocations"}) {
    SCOPED_TRACE(field);
    EXPECT_NO_THROW(u64(j, field));
  }
  for (const char* field : {"floor.d", "timings_ms.filter", "timings_ms.voxel", "timings_ms.ransac", "timings_ms.total"}) {
    SCOPED_TRACE(field);
    ASSERT_NO_THROW(num(j, field));
    EXPECT_TRUE(std::isfinite(num(j, field)));
  }
  // Fused mode (the default) times the filter as part of the voxel stage: filter is exactly 0, the
  // stages that do work take time.
  EXPECT_EQ(num(j, "timings_ms.filter"), 0.0);
  for (const char* stage : {"voxel", "ransac", "total"}) EXPECT_GT(num(j, std::string("timings_ms.") + stage), 0.0) << stage;
  ASSERT_NO_THROW(vec3(j, "floor.normal"));
  ASSERT_TRUE(boolean(j, "floor.found"));

  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
  EXPECT_EQ(u64(j, "points_in"), std::uint64_t{kSynthWidth} * kSynthHeight);
  EXPECT_LE(u64(j, "points_valid"), u64(j, "points_in"));
  EXPECT_LE(u64(j, "points_kept"), u64(j, "points_valid"));
  EXPECT_GT(u64(j, "voxels"), 0u);
  EXPECT_GT(u64(j, "obstacle_points"), 0u);
  EXPECT_GT(u64(j, "floor.inliers"), 0u);

  const auto n = vec3(j, "floor.normal");
  const auto n_true = vec3(truth_, "floor_optical.normal");
  EXPECT_NEAR(norm(n), 1.0, 1e-4);
  EXPECT_LT(angle_deg(n, n_true), 1.0) << "normal (" << n[0] << ", " << n[1] << ", " << n[2] << ")";
  EXPECT_NEAR(num(j, "floor.d"), num(truth_, "floor_optical.d"), 0.01);
}

// --out-pcd: the voxels with a label per point (1 floor, 2 obstacle, 0 other), PCL's XYZL layout.
TEST_F(ProcessCommand, OutPcdWritesTheLabelledCloudTheJsonCounts) {
  const Json j = stereonav_json({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                 "--out-pcd", path("labelled.pcd"), "--json"});
  const std::string bytes = read_file(path("labelled.pcd"));
  const std::size_t data = bytes.find("DATA binary\n");
  ASSERT_NE(data, std::string::npos);
  const std::string header = bytes.substr(0, data);
  EXPECT_CONTAINS(header, "FIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n");
  const std::uint64_t voxels = u64(j, "voxels");
  EXPECT_CONTAINS(header, "POINTS " + std::to_string(voxels) + "\n");
  const std::size_t body = data + std::string("DATA binary\n").size();
  ASSERT_EQ(bytes.size() - body, voxels * 16);
  std::uint64_t count[3] = {0, 0, 0};
  double floor_z = 0.0, obstacle_z = 0.0;
  for (std::uint64_t i = 0; i < voxels; ++i) {
    std::uint32_t label = 0;
    float z = 0.f;
    std::memcpy(&z, bytes.data() + body + i * 16 + 8, 4);
    std::memcpy(&label, bytes.data() + body + i * 16 + 12, 4);
    ASSERT_LT(label, 3u);
    ++count[label];
    if (label == 1) floor_z = std::max(floor_z, std::fabs(static_cast<double>(z)));
    if (label == 2) obstacle_z = std::max(obstacle_z, static_cast<double>(z));
  }
  EXPECT_EQ(count[1], u64(j, "floor_points"));
  EXPECT_EQ(count[2], u64(j, "obstacle_points"));
  EXPECT_GT(count[1], 100u);
  EXPECT_GT(count[2], 10u);
  EXPECT_LT(floor_z, 0.1);     // robot frame: the floor at z = 0
  EXPECT_GT(obstacle_z, 0.1);  // obstacles stand above it
}

TEST_F(ProcessCommand, TextOutputReportsTheFloor) {
  const RunResult r = stereonav({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "floor: n = (");
  EXPECT_CONTAINS(r.out, std::to_string(kSynthWidth * kSynthHeight) + " points");
}

TEST_F(ProcessCommand, WithoutCameraHeightNoPassthroughDropsPoints) {
  const Json without = stereonav_json({"process", "--pcd", synth_pcd_, "--camera-pitch", "12", "--json"});
  EXPECT_EQ(u64(without, "points_kept"), u64(without, "points_valid"));
  EXPECT_GT(u64(without, "points_valid"), 0u);
  // With the height known, the band above the floor does drop points of this room (its ceiling/upper walls).
  const Json with = stereonav_json(
      {"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12", "--json"});
  EXPECT_LT(u64(with, "points_kept"), u64(with, "points_valid"));
  EXPECT_EQ(u64(with, "points_valid"), u64(without, "points_valid"));
}

TEST_F(ProcessCommand, MaxVoxelsBelowTheSceneMarksTheFrameDegraded) {
  const Json j = stereonav_json({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                 "--max-voxels", "10", "--allow-degraded", "--json"});
  EXPECT_TRUE(boolean(j, "degraded"));
  EXPECT_EQ(u64(j, "voxels"), 10u);
  EXPECT_GT(u64(j, "voxel_overflow_points"), 0u);
}

TEST_F(ProcessCommand, DegradedFrameExitsFourUnlessAllowed) {
  // A partial result must not pass for a good one in a script: exit 4 (docs/cli.md), with the
  // output still printed so the caller can see why.
  for (const bool json : {true, false}) {
    std::vector<std::string> args = {"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                     "--max-voxels", "10"};
    if (json) args.push_back("--json");
    const RunResult r = stereonav(args);
    EXPECT_EQ(r.exit_code, 4) << r;
    EXPECT_CONTAINS(r.err, "degraded frame (capacity_exceeded)");
    if (json) {
      const Json j = parse_json(r.out);
      EXPECT_TRUE(boolean(j, "degraded"));
      EXPECT_EQ(at(j, "status").text, "capacity_exceeded");
    } else {
      EXPECT_CONTAINS(r.out, "DEGRADED");
    }
    args.push_back("--allow-degraded");
    const RunResult allowed = stereonav(args);
    EXPECT_EQ(allowed.exit_code, 0) << allowed;
  }
}

TEST_F(ProcessCommand, OneFrameReportsAllocationsAsNotMeasured) {
  // Only frames after the first are counted: with one frame there is nothing to count, and a 0
  // there would read as "measured, none".
  const RunResult r = stereonav({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                 "--json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_EQ(at(parse_json(r.out), "heap_allocations").type, Json::Type::kNull);
  const RunResult text = stereonav({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12"});
  EXPECT_CONTAINS(text.out, "heap allocations after the first frame: not measured (--repeat 1)");
  const Json two = stereonav_json({"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                   "--repeat", "2", "--json"});
  EXPECT_EQ(u64(two, "heap_allocations"), 0u);
}

TEST_F(ProcessCommand, FullCapacityFrameIsNotDegraded) {
  const Json j = stereonav_json(
      {"process", "--pcd", synth_pcd_, "--camera-height", "0.8", "--camera-pitch", "12", "--json"});
  EXPECT_FALSE(boolean(j, "degraded"));
  EXPECT_EQ(u64(j, "voxel_overflow_points"), 0u);
}

// ---------------------------------------------------------------------------------------------
// Clouds built in code.

class ProcessCommandClouds : public StereonavRun {};

TEST_F(ProcessCommandClouds, RobotFrameFloorIsZEqualsZero) {
  // A floor at z = 0 (x forward 0.3..3 m, y -1.5..1.5 m) and a 0.4 x 0.4 x 0.5 m box standing on it.
  std::vector<Eigen::Vector3f> pts;
  for (float x = 0.3f; x <= 3.0f; x += 0.02f) {
    for (float y = -1.5f; y <= 1.5f; y += 0.02f) pts.emplace_back(x, y, 0.0f);
  }
  for (float a = 0.0f; a <= 0.4f; a += 0.01f) {
    for (float z = 0.0f; z <= 0.5f; z += 0.01f) {
      pts.emplace_back(1.3f, 0.1f + a, z);  // front face
      pts.emplace_back(1.7f, 0.1f + a, z);  // back face
      pts.emplace_back(1.3f + a, 0.1f, z);  // right face
      pts.emplace_back(1.3f + a, 0.5f, z);  // left face
    }
    for (float b = 0.0f; b <= 0.4f; b += 0.01f) pts.emplace_back(1.3f + a, 0.1f + b, 0.5f);  // top
  }
  const std::string pcd = write_cloud("robot.pcd", stereonav::test::cloud_of(pts));
  const Json j = stereonav_json({"process", "--pcd", pcd, "--frame", "robot", "--repeat", "2", "--json"});
  EXPECT_EQ(at(j, "frame").text, "robot");
  EXPECT_EQ(u64(j, "points_in"), pts.size());
  ASSERT_TRUE(boolean(j, "floor.found"));
  const auto n = vec3(j, "floor.normal");
  EXPECT_LT(angle_deg(n, {0.0, 0.0, 1.0}), 1.0) << "normal (" << n[0] << ", " << n[1] << ", " << n[2] << ")";
  EXPECT_NEAR(num(j, "floor.d"), 0.0, 0.01);
  EXPECT_GT(u64(j, "obstacle_points"), 0u);
  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
}

TEST_F(ProcessCommandClouds, UniformNoiseHasNoFloor) {
  // 20k points uniform in front of the camera: the best plane holds ~1 % of the voxels.
  stereonav::test::TestRng rng(21);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 20000; ++i) pts.emplace_back(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.5f, 4));
  const std::string pcd = write_cloud("noise.pcd", stereonav::test::cloud_of(pts));
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{}, {"--camera-height", "1.0"}, {"--camera-height", "0.5", "--camera-pitch", "20"}}) {
    std::vector<std::string> args = {"process", "--pcd", pcd, "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Json j = stereonav_json(args);
    EXPECT_FALSE(boolean(j, "floor.found")) << "inliers " << u64(j, "floor.candidate_inliers") << " of " << u64(j, "voxels");
    EXPECT_EQ(u64(j, "floor.inliers"), 0u);
    EXPECT_GT(u64(j, "floor.candidate_inliers"), 0u);
    EXPECT_LT(u64(j, "floor.candidate_inliers"), u64(j, "voxels") / 20);
    EXPECT_EQ(at(j, "floor.rejected").text, "inlier_fraction");
    EXPECT_EQ(at(j, "status").text, "no_floor");
  }
}

TEST_F(ProcessCommandClouds, FloorAtAHeightTheExtrinsicsRuleOutIsRejected) {
  // A clean plane 0.5 m above where the robot frame puts the floor: a table top, not the floor.
  std::vector<Eigen::Vector3f> pts;
  for (float x = 0.3f; x <= 3.0f; x += 0.02f) {
    for (float y = -1.5f; y <= 1.5f; y += 0.02f) pts.emplace_back(x, y, 0.5f);
  }
  const std::string pcd = write_cloud("table.pcd", stereonav::test::cloud_of(pts));
  const Json j = stereonav_json({"process", "--pcd", pcd, "--frame", "robot", "--json"});
  EXPECT_FALSE(boolean(j, "floor.found"));
  EXPECT_EQ(at(j, "floor.rejected").text, "height");
  // The bound is an option: 0.6 m lets it through.
  const Json wide = stereonav_json({"process", "--pcd", pcd, "--frame", "robot", "--max-floor-offset", "0.6", "--json"});
  ASSERT_TRUE(boolean(wide, "floor.found"));
  EXPECT_NEAR(num(wide, "floor.d"), -0.5, 0.01);
  EXPECT_EQ(at(wide, "floor.rejected").text, "none");
}

TEST_F(ProcessCommandClouds, AllNanCloudHasNoFloor) {
  PointCloud c(64 * 48);
  ASSERT_EQ(c.resize(64 * 48, 64, 48), stereonav::Status::kOk);
  for (std::size_t i = 0; i < c.size(); ++i) c.x()[i] = c.y()[i] = c.z()[i] = kNaN;
  const std::string pcd = write_cloud("nan.pcd", c);
  const Json j = stereonav_json({"process", "--pcd", pcd, "--camera-height", "0.8", "--json"});
  EXPECT_EQ(u64(j, "points_in"), 64u * 48u);
  EXPECT_EQ(u64(j, "points_valid"), 0u);
  EXPECT_EQ(u64(j, "voxels"), 0u);
  EXPECT_FALSE(boolean(j, "floor.found"));
  EXPECT_EQ(at(j, "floor.normal").type, Json::Type::kNull);
  EXPECT_EQ(at(j, "floor.d").type, Json::Type::kNull);
}

TEST_F(ProcessCommandClouds, WallOnlyCloudHasNoFloor) {
  // A wall 2 m in front of a level camera, in the optical frame (z forward, y down).
  std::vector<Eigen::Vector3f> pts;
  for (float x = -1.0f; x <= 1.0f; x += 0.01f) {
    for (float y = -0.6f; y <= 0.6f; y += 0.01f) pts.emplace_back(x, y, 2.0f);
  }
  const std::string pcd = write_cloud("wall.pcd", stereonav::test::cloud_of(pts));
  const Json j = stereonav_json({"process", "--pcd", pcd, "--json"});
  EXPECT_EQ(u64(j, "points_valid"), pts.size());
  EXPECT_GT(u64(j, "voxels"), 0u);
  EXPECT_FALSE(boolean(j, "floor.found"));
  EXPECT_EQ(at(j, "floor.normal").type, Json::Type::kNull);
}

// ---------------------------------------------------------------------------------------------
// Errors: exit 2 for a bad command line, 1 for a bad file; a message on stderr, no JSON on stdout.

class ProcessCommandErrors : public StereonavRun {
 protected:
  void SetUp() override {
    StereonavRun::SetUp();
    if (HasFatalFailure()) return;
    good_pcd_ = path("good.pcd");
    const RunResult r = stereonav({"synth", "--out", good_pcd_, "--width", "64", "--height", "36"});
    ASSERT_EQ(r.exit_code, 0) << r;
  }
  // Runs `args`; expects exit code `code`, stderr naming `named`, and no JSON on stdout.
  void expect_refused(const std::vector<std::string>& args, int code, const std::string& named) {
    const RunResult r = stereonav(args);
    EXPECT_EQ(r.exit_code, code) << r;
    EXPECT_CONTAINS(r.err, named);
    expect_no_json(r);
  }
  std::string good_pcd_;
};

TEST_F(ProcessCommandErrors, MissingPcdIsAUsageError) {
  expect_refused({"process", "--json"}, 2, "--pcd");
}

TEST_F(ProcessCommandErrors, PcdWithoutItsValueIsAUsageError) {
  expect_refused({"process", "--json", "--pcd"}, 2, "--pcd");
}

TEST_F(ProcessCommandErrors, UnknownOptionIsAUsageErrorNamingIt) {
  expect_refused({"process", "--pcd", good_pcd_, "--json", "--fast-please"}, 2, "--fast-please");
}

TEST_F(ProcessCommandErrors, AbortOnAllocationRunsCleanlyBecauseTheLoopDoesNotAllocate) {
  const RunResult r = stereonav({"process", "--pcd", good_pcd_, "--camera-height", "0.8", "--camera-pitch", "12",
                                 "--repeat", "5", "--abort-on-allocation", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "\"heap_allocations\":0");
}

TEST_F(ProcessCommandErrors, CameraOptionsWithRobotFrameAreRefused) {
  expect_refused({"process", "--pcd", good_pcd_, "--frame", "robot", "--camera-pitch", "10", "--json"}, 2, "--camera-pitch");
}

TEST_F(ProcessCommandErrors, FractionalRepeatIsAUsageErrorNamingIt) {
  expect_refused({"process", "--pcd", good_pcd_, "--repeat", "2.5", "--json"}, 2, "--repeat");
}

TEST_F(ProcessCommandErrors, NonNumericVoxelIsAUsageErrorNamingIt) {
  expect_refused({"process", "--pcd", good_pcd_, "--json", "--voxel", "abc"}, 2, "--voxel");
}

TEST_F(ProcessCommandErrors, ZeroVoxelIsRefusedNamingIt) {
  const RunResult r = stereonav({"process", "--pcd", good_pcd_, "--json", "--voxel", "0"});
  EXPECT_NE(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.err, "--voxel");
  expect_no_json(r);
}

TEST_F(ProcessCommandErrors, BadFrameIsAUsageErrorNamingIt) {
  expect_refused({"process", "--pcd", good_pcd_, "--json", "--frame", "world"}, 2, "--frame");
}

TEST_F(ProcessCommandErrors, NonexistentFileFailsNamingIt) {
  const std::string missing = path("no_such_cloud.pcd");
  const RunResult r = stereonav({"process", "--pcd", missing, "--json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, missing);
  expect_no_json(r);
}

TEST_F(ProcessCommandErrors, EmptyFileFailsNamingIt) {
  const std::string empty = path("empty.pcd");
  write_file(empty, "");
  const RunResult r = stereonav({"process", "--pcd", empty, "--json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, empty);
  expect_no_json(r);
}

TEST_F(ProcessCommandErrors, TruncatedFileFailsInEveryEncoding) {
  PointCloud c(40 * 30);
  ASSERT_EQ(c.resize(40 * 30, 40, 30), stereonav::Status::kOk);
  stereonav::test::TestRng rng(7);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.x()[i] = rng.uniform(-2.0f, 2.0f);
    c.y()[i] = rng.uniform(-1.0f, 1.0f);
    c.z()[i] = rng.uniform(0.5f, 5.0f);
  }
  for (const PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    SCOPED_TRACE(stereonav::io::to_string(enc));
    const std::string bytes = stereonav::io::format_pcd(c.view(), enc);
    const std::string whole = path(std::string("whole_") + stereonav::io::to_string(enc) + ".pcd");
    const std::string half = path(std::string("half_") + stereonav::io::to_string(enc) + ".pcd");
    write_file(whole, bytes);
    write_file(half, bytes.substr(0, bytes.size() / 2));
    const RunResult ok = stereonav({"process", "--pcd", whole, "--json"});
    EXPECT_EQ(ok.exit_code, 0) << ok;  // the uncut file is fine: the cut is what fails
    const RunResult r = stereonav({"process", "--pcd", half, "--json"});
    EXPECT_EQ(r.exit_code, 1) << r;
    EXPECT_CONTAINS(r.err, half);
    EXPECT_GT(r.err.size(), half.size() + 4) << "no message beyond the file name: " << r;
    expect_no_json(r);
  }
}

// Reading a directory as a PCD reports "std::bad_alloc" (fseek/ftell give a bogus size) instead
// of a message naming the path; enable once read_pcd refuses non-regular files.
TEST_F(ProcessCommandErrors, DirectoryAsPcdFailsNamingIt) {
  const RunResult r = stereonav({"process", "--pcd", dir_, "--json"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_CONTAINS(r.err, dir_);
  expect_no_json(r);
}

TEST_F(ProcessCommandErrors, SynthWithoutOutIsAUsageError) {
  expect_refused({"synth", "--json"}, 2, "--out");
}

TEST_F(ProcessCommandErrors, SynthBadEncodingIsAUsageErrorNamingIt) {
  expect_refused({"synth", "--out", path("x.pcd"), "--encoding", "zip", "--json"}, 2, "--encoding");
}

// ---------------------------------------------------------------------------------------------
// Top-level dispatch.

class StereonavCliDispatch : public StereonavRun {};

TEST_F(StereonavCliDispatch, HelpPrintsUsageAndSucceeds) {
  const RunResult r = stereonav({"--help"});
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_CONTAINS(r.out, "usage: stereonav");
  EXPECT_CONTAINS(r.out, "process");
  EXPECT_CONTAINS(r.out, "synth");
}

TEST_F(StereonavCliDispatch, SubcommandHelpSucceeds) {
  for (const char* cmd : {"process", "synth"}) {
    const RunResult r = stereonav({cmd, "--help"});
    EXPECT_EQ(r.exit_code, 0) << r;
    EXPECT_CONTAINS(r.out, std::string("usage: stereonav ") + cmd);
  }
}

TEST_F(StereonavCliDispatch, NoCommandIsAUsageError) {
  const RunResult r = stereonav({});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "usage: stereonav");
  EXPECT_TRUE(r.out.empty()) << r;
}

TEST_F(StereonavCliDispatch, UnknownCommandIsAUsageErrorNamingIt) {
  const RunResult r = stereonav({"bogus"});
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_CONTAINS(r.err, "bogus");
  EXPECT_TRUE(r.out.empty()) << r;
}

// ---------------------------------------------------------------------------------------------
// PCL's real clouds: the floor (here, the table) must match PCL's own fit from the data README.

struct RealCloud {
  const char* file;
  const char* pitch_deg;
  std::array<double, 3> normal;  // PCL's fit, not normalised
  double d;
};

class ProcessCommandRealClouds : public StereonavRun {
 protected:
  void check(const RealCloud& c) {
    const std::string pcd = shared_data(std::string("pcl/") + c.file);
    STEREONAV_REQUIRE_SHARED_DATA(pcd);
    const Json j = stereonav_json(
        {"process", "--pcd", pcd, "--camera-pitch", c.pitch_deg, "--max-floor-tilt", "20", "--voxel", "0.01", "--repeat",
         "2", "--json"});
    ASSERT_TRUE(boolean(j, "floor.found")) << c.file;
    const auto n = vec3(j, "floor.normal");
    const double d = num(j, "floor.d");
    std::printf("%s: normal (%.5f, %.5f, %.5f), d %.5f m, %.3f deg from PCL, inliers %llu, voxels %llu\n", c.file,
                n[0], n[1], n[2], d, angle_deg(n, c.normal), static_cast<unsigned long long>(u64(j, "floor.inliers")),
                static_cast<unsigned long long>(u64(j, "voxels")));
    EXPECT_NEAR(norm(n), 1.0, 1e-4);
    EXPECT_LT(angle_deg(n, c.normal), 1.0) << "normal (" << n[0] << ", " << n[1] << ", " << n[2] << ")";
    EXPECT_NEAR(d, c.d, 0.01);
    EXPECT_EQ(u64(j, "heap_allocations"), 0u);
  }
};

TEST_F(ProcessCommandRealClouds, TableSceneMugFloorMatchesPcl) {
  check({"table_scene_mug_stereo_textured.pcd", "33", {0.015, -0.838, -0.545}, 0.528});
}

TEST_F(ProcessCommandRealClouds, MilkCartoonFloorMatchesPcl) {
  check({"milk_cartoon_all_small_clorox.pcd", "35", {0.004, -0.819, -0.573}, 0.468});
}

}  // namespace
