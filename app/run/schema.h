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

class Section {
 public:
  // `node` null or a mapping (anything else is an error naming `path`).
  Section(const io::yaml::Node* node, const std::string& path);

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

  // Throws naming the first key that no read asked for: call it after reading every key.
  void finish();
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  const io::yaml::Node* node_;
  std::string path_;
  std::set<std::string> known_;
};

std::string describe_key(const io::yaml::Node& n);  // "file:line: 'a.b'"

}  // namespace stereonav::app
