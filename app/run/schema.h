// Strict reading of a YAML mapping against a schema: every key must be known, every value of the
// right type and in range; errors name the file, line and key path ("control.rate_hz"). Used for
// the run config, the board files and the scenario files (init time: allocates, throws).
#pragma once

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "stereonav/io/yaml_subset.h"

namespace stereonav::app {

// The one shape of app/run's validation: every invalid config/board/scenario value, and every
// combination the run's setup refuses, throws this; the message names the key or the section.
// (Not algo's ConfigError, which validate(CoreConfig) returns as a value.)
class ConfigFileError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

// check-config's mode: while one is alive on this thread, Section records each problem and goes
// on with the key's fallback instead of throwing at the first, so one pass lists them all.
class ProblemCollector {
 public:
  ProblemCollector();
  ~ProblemCollector();
  ProblemCollector(const ProblemCollector&) = delete;
  ProblemCollector& operator=(const ProblemCollector&) = delete;
  void add(const std::string& problem) { problems_.push_back(problem); }
  const std::vector<std::string>& problems() const { return problems_; }
  static ProblemCollector* active();  // this thread's innermost, or null (then problems throw)

 private:
  std::vector<std::string> problems_;
  ProblemCollector* previous_;
};

// A config problem: recorded when a ProblemCollector is active, else thrown (ConfigFileError).
void report_problem(const std::string& problem);

class Section {
 public:
  // `node` null or a mapping (anything else is an error naming `path`).
  Section(const io::yaml::Node* node, const std::string& path, const std::string& where = "");

  bool present() const { return node_ != nullptr; }
  bool has(const std::string& key) const;
  const io::yaml::Node* child(const std::string& key);  // marks it known; nullptr when absent

  double number(const std::string& key, double fallback, double min, double max);
  int integer(const std::string& key, int fallback, int min, int max);
  bool flag(const std::string& key, bool fallback);
  std::string text(const std::string& key, const std::string& fallback);
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed);
  // A flow or block sequence of exactly n numbers (n = 0: any count >= 1), each within [min, max].
  std::vector<double> numbers(const std::string& key, std::size_t n, double min, double max);
  Section sub(const std::string& key);  // a nested mapping (absent: an empty Section)

  // Reports every key that no read asked for: call it after reading every key.
  void finish();
  // Reports a problem with `key` (report_problem: throws unless collecting, then returns).
  void fail(const std::string& key, const std::string& what) const;

 private:
  const io::yaml::Node* node_;
  std::string path_;
  std::string where_;  // "file:line" of the nearest mapping that exists, for keys that do not
  std::set<std::string> known_;
};

std::string describe_key(const io::yaml::Node& n);  // "file:line: 'a.b'"

}  // namespace stereonav::app
