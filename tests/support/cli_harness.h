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
#include "stereonav/io/pcd.h"

#ifndef STEREONAV_BIN
#error "STEREONAV_BIN must be the path of the stereonav executable"
#endif

namespace stereonav::test {

namespace fs = std::filesystem;
using stereonav::cloud::PointCloud;
using stereonav::io::PcdEncoding;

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

inline Json parse_json(const std::string& s) { return JsonParser(s).document(); }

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
