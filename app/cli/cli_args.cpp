#include "cli/cli_args.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace stereonav::app {
namespace {

std::string format_bound(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.16g", v);
  return buf;
}

}  // namespace

CliArgs::CliArgs(int argc, char** argv, int first, const std::vector<OptionSpec>& specs) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h") arg = "--help";  // the short form every command's --help also answers to
    if (arg.rfind("--", 0) != 0 || arg.size() < 3) throw UsageError("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (spec == nullptr) throw UsageError("unknown option --" + name);
    if (values_.count(name) != 0) throw UsageError("option --" + name + " given twice");
    if (!spec->takes_value) {
      if (inline_value) throw UsageError("option --" + name + " takes no value");
      values_[name] = "";
    } else if (inline_value) {
      values_[name] = *inline_value;
    } else {
      if (i + 1 >= argc) throw UsageError("option --" + name + " needs a value");
      values_[name] = argv[++i];
    }
  }
}

std::optional<std::string> CliArgs::str(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string CliArgs::str_or(const std::string& name, const std::string& fallback) const {
  return str(name).value_or(fallback);
}

std::optional<double> CliArgs::number(const std::string& name, double min, double max) const {
  const auto s = str(name);
  if (!s) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const bool starts_ok = !s->empty() && std::isspace(static_cast<unsigned char>((*s)[0])) == 0;
  const double v = starts_ok ? std::strtod(s->c_str(), &end) : 0.0;
  if (!starts_ok || end != s->c_str() + s->size() || !std::isfinite(v)) {
    throw UsageError("option --" + name + ": '" + *s + "' is not a number");
  }
  if (errno == ERANGE) throw UsageError("option --" + name + ": '" + *s + "' is out of the representable range");
  if (v < min || v > max) {
    throw UsageError("option --" + name + ": " + *s + " is outside [" + format_bound(min) + ", " + format_bound(max) + "]");
  }
  return v;
}

std::optional<std::int64_t> CliArgs::integer(const std::string& name, std::int64_t min, std::int64_t max) const {
  const auto v = number(name, static_cast<double>(min), static_cast<double>(max));
  if (!v) return std::nullopt;
  if (std::floor(*v) != *v) throw UsageError("option --" + name + ": '" + *str(name) + "' is not a whole number");
  return static_cast<std::int64_t>(*v);
}

std::int64_t CliArgs::integer_or(const std::string& name, std::int64_t fallback, std::int64_t min,
                                 std::int64_t max) const {
  return integer(name, min, max).value_or(fallback);
}

double CliArgs::number_or(const std::string& name, double fallback, double min, double max) const {
  return number(name, min, max).value_or(fallback);
}

}  // namespace stereonav::app
