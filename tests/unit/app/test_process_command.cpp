// End-to-end tests of the stereonav binary (process, synth, dispatch) run as a child process.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cloud_builders.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/io/pcd.h"

#ifndef STEREONAV_BIN
#error "STEREONAV_BIN must be the path of the stereonav executable"
#endif

namespace {

namespace fs = std::filesystem;
using stereonav::PointCloud;
using stereonav::io::PcdEncoding;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// A small JSON reader: enough of RFC 8259 to check the tools' output strictly (one value, no
// trailing text, no duplicate keys), with numbers kept as their literal for exact integers.

struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string text;  // a string's value, or a number's literal
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  const Json* find(const std::string& key) const {
    for (const auto& [k, v] : members) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}

  // Exactly one value, surrounded by whitespace only; throws std::runtime_error otherwise.
  Json document() {
    Json v = value();
    skip_ws();
    if (i_ != s_.size()) fail("text after the value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(i_) + " in: " + s_);
  }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool eat(char c) {
    skip_ws();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  bool literal(const char* word) {
    const std::size_t n = std::strlen(word);
    if (s_.compare(i_, n, word) != 0) return false;
    i_ += n;
    return true;
  }

  Json value() {
    skip_ws();
    if (i_ >= s_.size()) fail("unexpected end");
    Json v;
    const char c = s_[i_];
    if (c == '{') {
      v.type = Json::Type::kObject;
      ++i_;
      if (eat('}')) return v;
      do {
        skip_ws();
        if (i_ >= s_.size() || s_[i_] != '"') fail("expected a key");
        std::string key = string();
        if (v.find(key) != nullptr) fail("duplicate key \"" + key + "\"");
        expect(':');
        Json member = value();
        v.members.emplace_back(std::move(key), std::move(member));
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      v.type = Json::Type::kArray;
      ++i_;
      if (eat(']')) return v;
      do {
        v.items.push_back(value());
      } while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.type = Json::Type::kString;
      v.text = string();
    } else if (literal("true")) {
      v.type = Json::Type::kBool;
      v.boolean = true;
    } else if (literal("false")) {
      v.type = Json::Type::kBool;
    } else if (literal("null")) {
      v.type = Json::Type::kNull;
    } else {
      v.type = Json::Type::kNumber;
      v.text = number_literal();
      v.number = std::strtod(v.text.c_str(), nullptr);
    }
    return v;
  }

  // -?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?
  std::string number_literal() {
    const std::size_t start = i_;
    auto digit = [&] { return i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9'; };
    auto digits = [&] {
      if (!digit()) fail("expected a digit");
      while (digit()) ++i_;
    };
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    if (i_ < s_.size() && s_[i_] == '0') {
      ++i_;
    } else {
      digits();
    }
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      digits();
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      digits();
    }
    return s_.substr(start, i_ - start);
  }

  std::string string() {
    ++i_;  // the opening quote
    std::string out;
    for (;;) {
      if (i_ >= s_.size()) fail("unterminated string");
      const auto c = static_cast<unsigned char>(s_[i_++]);
      if (c == '"') return out;
      if (c < 0x20) fail("raw control character in a string");
      if (c != '\\') {
        out += static_cast<char>(c);
        continue;
      }
      if (i_ >= s_.size()) fail("unterminated escape");
      const char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          unsigned cp = 0;
          for (int k = 0; k < 4; ++k) {
            const char h = s_[i_++];
            cp <<= 4;
            if (h >= '0' && h <= '9') cp |= static_cast<unsigned>(h - '0');
            else if (h >= 'a' && h <= 'f') cp |= static_cast<unsigned>(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') cp |= static_cast<unsigned>(h - 'A' + 10);
            else fail("bad \\u escape");
          }
          if (cp >= 0x80) fail("non-ASCII \\u escape (not needed by these tests)");
          out += static_cast<char>(cp);
          break;
        }
        default: fail(std::string("bad escape \\") + e);
      }
    }
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

Json parse_json(const std::string& s) { return JsonParser(s).document(); }

// The value at a dotted path ("floor.normal"); throws (a test failure) when it is missing.
const Json& at(const Json& root, const std::string& path) {
  const Json* v = &root;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (v->type != Json::Type::kObject) throw std::runtime_error("JSON: '" + path + "': not an object above " + key);
    v = v->find(key);
    if (v == nullptr) throw std::runtime_error("JSON: no field '" + path + "'");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return *v;
}

double num(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kNumber) throw std::runtime_error("JSON: '" + path + "' is not a number");
  return v.number;
}

// An unsigned integer field, read exactly from its literal.
std::uint64_t u64(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kNumber || v.text.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("JSON: '" + path + "' is not an unsigned integer: " + v.text);
  }
  errno = 0;
  const unsigned long long u = std::strtoull(v.text.c_str(), nullptr, 10);
  if (errno == ERANGE) throw std::runtime_error("JSON: '" + path + "' does not fit 64 bits");
  return u;
}

bool boolean(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kBool) throw std::runtime_error("JSON: '" + path + "' is not a boolean");
  return v.boolean;
}

std::array<double, 3> vec3(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kArray || v.items.size() != 3) throw std::runtime_error("JSON: '" + path + "' is not [x,y,z]");
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (v.items[i].type != Json::Type::kNumber) throw std::runtime_error("JSON: '" + path + "' holds a non-number");
    out[i] = v.items[i].number;
  }
  return out;
}

double norm(const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

double angle_deg(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b));
  return std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / kPi;
}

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
// Running the binary.

struct RunResult {
  int exit_code = -1;  // 128 + signal when killed by one
  std::string out;
  std::string err;
};

std::ostream& operator<<(std::ostream& os, const RunResult& r) {
  return os << "exit " << r.exit_code << "\n--- stdout:\n" << r.out << "--- stderr:\n" << r.err;
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

class StereonavRun : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "stereonav_app_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr) << std::strerror(errno);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  // Runs `stereonav args...` with stdout and stderr captured through files in the temp dir.
  RunResult stereonav(const std::vector<std::string>& args) {
    const int n = runs_++;
    const std::string out_path = path("run" + std::to_string(n) + ".out");
    const std::string err_path = path("run" + std::to_string(n) + ".err");
    std::vector<std::string> strings = {STEREONAV_BIN};
    strings.insert(strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : strings) argv.push_back(s.data());
    argv.push_back(nullptr);

    RunResult r;
    const pid_t pid = fork();
    if (pid < 0) {
      ADD_FAILURE() << "fork: " << std::strerror(errno);
      return r;
    }
    if (pid == 0) {
      const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      const int in = open("/dev/null", O_RDONLY);
      if (out < 0 || err < 0 || in < 0 || dup2(out, 1) < 0 || dup2(err, 2) < 0 || dup2(in, 0) < 0) _exit(126);
      execv(argv[0], argv.data());
      _exit(127);
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
      if (errno != EINTR) {
        ADD_FAILURE() << "waitpid: " << std::strerror(errno);
        return r;
      }
    }
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_file(out_path);
    r.err = read_file(err_path);
    return r;
  }

  // Runs a command expected to print one JSON object on stdout and exit 0; returns the object.
  Json stereonav_json(const std::vector<std::string>& args) {
    const RunResult r = stereonav(args);
    EXPECT_EQ(r.exit_code, 0) << r;
    EXPECT_FALSE(r.out.empty() || r.out.back() != '\n') << "output is not one line: " << r;
    Json j = parse_json(r.out);
    if (j.type != Json::Type::kObject) throw std::runtime_error("JSON: output is not an object: " + r.out);
    return j;
  }

  // Writes a cloud as a PCD file in the temp dir and returns its path.
  std::string write_cloud(const std::string& name, const PointCloud& cloud, PcdEncoding enc = PcdEncoding::kBinary) {
    const std::string p = path(name);
    stereonav::io::write_pcd(p, cloud.view(), enc);
    return p;
  }

  std::string dir_;
  int runs_ = 0;
};

// Error output must be an error message only: nothing on stdout that could be read as a result.
void expect_no_json(const RunResult& r) { EXPECT_EQ(r.out.find('{'), std::string::npos) << r; }

#define EXPECT_CONTAINS(text, fragment)                                                              \
  EXPECT_NE(std::string(text).find(fragment), std::string::npos) << "'" << (text) << "' lacks '" << (fragment) \
                                                                 << "'"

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
  for (const char* stage : {"filter", "voxel", "ransac", "total"}) EXPECT_GE(num(j, std::string("timings_ms.") + stage), 0.0);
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
                                 "--max-voxels", "10", "--json"});
  EXPECT_TRUE(boolean(j, "degraded"));
  EXPECT_EQ(u64(j, "voxels"), 10u);
  EXPECT_GT(u64(j, "voxel_overflow_points"), 0u);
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
  const Json j = stereonav_json({"process", "--pcd", pcd, "--frame", "robot", "--json"});
  EXPECT_EQ(at(j, "frame").text, "robot");
  EXPECT_EQ(u64(j, "points_in"), pts.size());
  ASSERT_TRUE(boolean(j, "floor.found"));
  const auto n = vec3(j, "floor.normal");
  EXPECT_LT(angle_deg(n, {0.0, 0.0, 1.0}), 1.0) << "normal (" << n[0] << ", " << n[1] << ", " << n[2] << ")";
  EXPECT_NEAR(num(j, "floor.d"), 0.0, 0.01);
  EXPECT_GT(u64(j, "obstacle_points"), 0u);
  EXPECT_EQ(u64(j, "heap_allocations"), 0u);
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
    const std::string pcd = std::string(STEREONAV_SHARED_DATA) + "/pcl/" + c.file;
    if (!fs::exists(pcd)) GTEST_SKIP() << pcd << " is not available";
    const Json j = stereonav_json(
        {"process", "--pcd", pcd, "--camera-pitch", c.pitch_deg, "--max-floor-tilt", "20", "--voxel", "0.01", "--json"});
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
