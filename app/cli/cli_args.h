// Command-line options of one subcommand: `--name value` and `--flag`, checked against the
// options the subcommand declares, with errors that name the option.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace stereonav::app {

class UsageError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;  // without the leading dashes
  bool takes_value;
};

class CliArgs {
 public:
  // Throws UsageError on an unknown option, a missing value or a repeated option.
  CliArgs(int argc, char** argv, int first, const std::vector<OptionSpec>& specs);

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  std::optional<std::string> str(const std::string& name) const;
  std::string str_or(const std::string& name, const std::string& fallback) const;
  // Numbers must parse completely and be finite; `min`/`max` bound them (UsageError otherwise).
  std::optional<double> number(const std::string& name, double min, double max) const;
  double number_or(const std::string& name, double fallback, double min, double max) const;
  // Whole numbers: a fraction ("2.5") is an error, not truncated.
  std::optional<std::int64_t> integer(const std::string& name, std::int64_t min, std::int64_t max) const;
  std::int64_t integer_or(const std::string& name, std::int64_t fallback, std::int64_t min, std::int64_t max) const;

 private:
  std::map<std::string, std::string> values_;
};

}  // namespace stereonav::app
