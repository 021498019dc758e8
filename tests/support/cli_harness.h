// Test harness for the stereonav binary: a strict JSON reader for its --json output and a
// fixture that runs it as a child process in a temporary directory.
#pragma once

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

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/common/angle.h"
#include "stereonav/io/json_reader.h"
#include "stereonav/io/pcd.h"

#ifndef STEREONAV_BIN
#error "STEREONAV_BIN must be the path of the stereonav executable"
#endif

namespace stereonav::test {

namespace fs = std::filesystem;
using stereonav::cloud::PointCloud;
using stereonav::io::PcdEncoding;

// ---------------------------------------------------------------------------------------------
// The tools' JSON output as a plain tree, read strictly (one value, no trailing text, no duplicate
// keys) by the product's reader, with numbers kept as their literal for exact integers.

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

// The product's strict reader (stereonav/io/json_reader.h), into the harness's plain tree.
inline Json to_json(const stereonav::io::json::Value& v) {
  using K = stereonav::io::json::Value::Kind;
  Json j;
  j.boolean = v.boolean;
  j.text = v.text;
  switch (v.kind) {
    case K::kNull: j.type = Json::Type::kNull; break;
    case K::kBool: j.type = Json::Type::kBool; break;
    case K::kNumber:
      j.type = Json::Type::kNumber;
      j.number = std::strtod(v.text.c_str(), nullptr);
      break;
    case K::kString: j.type = Json::Type::kString; break;
    case K::kArray: j.type = Json::Type::kArray; break;
    case K::kObject: j.type = Json::Type::kObject; break;
  }
  for (const auto& item : v.items) j.items.push_back(to_json(item));
  for (const auto& [k, m] : v.members) j.members.emplace_back(k, to_json(m));
  return j;
}

// Exactly one value, surrounded by whitespace only; throws std::runtime_error otherwise.
inline Json parse_json(const std::string& s) {
  try {
    return to_json(stereonav::io::json::parse(s));
  } catch (const stereonav::io::json::JsonError& e) {
    throw std::runtime_error(std::string("JSON: ") + e.what() + " in: " + s);
  }
}

// The value at a dotted path ("floor.normal"); throws (a test failure) when it is missing.
inline const Json& at(const Json& root, const std::string& path) {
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

inline double num(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kNumber) throw std::runtime_error("JSON: '" + path + "' is not a number");
  return v.number;
}

// An unsigned integer field, read exactly from its literal.
inline std::uint64_t u64(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kNumber || v.text.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("JSON: '" + path + "' is not an unsigned integer: " + v.text);
  }
  errno = 0;
  const unsigned long long u = std::strtoull(v.text.c_str(), nullptr, 10);
  if (errno == ERANGE) throw std::runtime_error("JSON: '" + path + "' does not fit 64 bits");
  return u;
}

inline bool boolean(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kBool) throw std::runtime_error("JSON: '" + path + "' is not a boolean");
  return v.boolean;
}

inline std::array<double, 3> vec3(const Json& root, const std::string& path) {
  const Json& v = at(root, path);
  if (v.type != Json::Type::kArray || v.items.size() != 3) throw std::runtime_error("JSON: '" + path + "' is not [x,y,z]");
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    if (v.items[i].type != Json::Type::kNumber) throw std::runtime_error("JSON: '" + path + "' holds a non-number");
    out[i] = v.items[i].number;
  }
  return out;
}

inline double norm(const std::array<double, 3>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

inline double angle_deg(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  const double c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b));
  return std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / kPi;
}

// ---------------------------------------------------------------------------------------------
// Running the binary.

struct RunResult {
  int exit_code = -1;  // 128 + signal when killed by one
  std::string out;
  std::string err;
};

inline std::ostream& operator<<(std::ostream& os, const RunResult& r) {
  return os << "exit " << r.exit_code << "\n--- stdout:\n" << r.out << "--- stderr:\n" << r.err;
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

inline void write_file(const std::string& path, const std::string& bytes) {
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
inline void expect_no_json(const RunResult& r) { EXPECT_EQ(r.out.find('{'), std::string::npos) << r; }

#define EXPECT_CONTAINS(text, fragment)                                                              \
  EXPECT_NE(std::string(text).find(fragment), std::string::npos) << "'" << (text) << "' lacks '" << (fragment) \
                                                                 << "'"


}  // namespace stereonav::test
