// Strict schema reads over yaml_subset nodes.
#include "run/schema.h"

#include <cmath>
#include <sstream>

namespace stereonav::app {

std::string describe_key(const io::yaml::Node& n) {
  return n.source() + ":" + std::to_string(n.line()) + ": '" + n.path() + "'";
}

namespace {
std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

namespace {
thread_local ProblemCollector* active_collector = nullptr;
}  // namespace

ProblemCollector::ProblemCollector() : previous_(active_collector) { active_collector = this; }
ProblemCollector::~ProblemCollector() { active_collector = previous_; }
ProblemCollector* ProblemCollector::active() { return active_collector; }

void report_problem(const std::string& problem) {
  if (active_collector == nullptr) throw ConfigFileError(problem);
  active_collector->add(problem);
}

Section::Section(const io::yaml::Node* node, const std::string& path, const std::string& where)
    : node_(node), path_(path), where_(where) {
  if (node_ != nullptr && node_->is_null()) node_ = nullptr;
  if (node_ != nullptr && !node_->is_mapping()) {
    const io::yaml::Node* bad = node_;
    node_ = nullptr;  // collecting: the section reads as absent, its keys as their defaults
    report_problem(describe_key(*bad) + ": must be a mapping of keys (" + path_ + ")");
  }
  if (node_ != nullptr) where_ = node_->source() + ":" + std::to_string(node_->line());
}

bool Section::has(const std::string& key) const { return node_ != nullptr && node_->find(key) != nullptr; }

const io::yaml::Node* Section::child(const std::string& key) {
  known_.insert(key);
  if (node_ == nullptr) return nullptr;
  const io::yaml::Node* c = node_->find(key);
  return c != nullptr && c->is_null() ? nullptr : c;
}

void Section::fail(const std::string& key, const std::string& what) const {
  const io::yaml::Node* c = node_ != nullptr ? node_->find(key) : nullptr;
  if (c != nullptr) return report_problem(describe_key(*c) + ": " + what);
  report_problem((where_.empty() ? "" : where_ + ": ") + "'" + (path_.empty() ? key : path_ + "." + key) + "': " + what);
}

double Section::number(const std::string& key, double fallback, double min, double max) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return fallback;
  if (!c->is_scalar()) return fail(key, "must be a number"), fallback;
  double v = 0.0;
  try {
    v = c->as_double();
  } catch (const io::yaml::YamlError&) {
    return fail(key, "must be a number, got '" + c->text() + "'"), fallback;
  }
  if (!std::isfinite(v) || v < min || v > max) {
    return fail(key, "must be in [" + num(min) + ", " + num(max) + "], got " + c->text()), fallback;
  }
  return v;
}

int Section::integer(const std::string& key, int fallback, int min, int max) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return fallback;
  int v = 0;
  try {
    v = c->as_int();
  } catch (const io::yaml::YamlError&) {
    return fail(key, "must be a whole number, got '" + c->text() + "'"), fallback;
  }
  if (v < min || v > max) {
    return fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + c->text()), fallback;
  }
  return v;
}

bool Section::flag(const std::string& key, bool fallback) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return fallback;
  try {
    return c->as_bool();
  } catch (const io::yaml::YamlError&) {
    fail(key, "must be true or false, got '" + c->text() + "'");
  }
  return fallback;
}

std::string Section::text(const std::string& key, const std::string& fallback) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return fallback;
  if (!c->is_scalar()) return fail(key, "must be a text value"), fallback;
  return c->text();
}

std::string Section::choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed) {
  const std::string v = text(key, fallback);
  for (const std::string& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "must be one of " + list + ", got '" + v + "'");
  return fallback;
}

std::vector<double> Section::numbers(const std::string& key, std::size_t n, double min, double max) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return {};
  std::vector<double> v;
  try {
    v = c->as_doubles();
  } catch (const io::yaml::YamlError&) {
    return fail(key, "must be a list of numbers"), std::vector<double>{};
  }
  if ((n > 0 && v.size() != n) || v.empty()) {
    return fail(key, "must be a list of " + (n > 0 ? std::to_string(n) : std::string("one or more")) + " numbers"),
           std::vector<double>{};
  }
  for (double x : v) {
    if (!std::isfinite(x) || x < min || x > max) {
      return fail(key, "values must be in [" + num(min) + ", " + num(max) + "]"), std::vector<double>{};
    }
  }
  return v;
}

Section Section::sub(const std::string& key) {
  const io::yaml::Node* c = child(key);
  return Section(c, path_.empty() ? key : path_ + "." + key, where_);
}

void Section::finish() {
  if (node_ == nullptr) return;
  for (const io::yaml::Node& c : node_->children()) {
    if (known_.count(c.key()) == 0) {
      std::string list;
      for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
      report_problem(describe_key(c) + ": unknown key (known here: " + list + ")");
    }
  }
}

}  // namespace stereonav::app
