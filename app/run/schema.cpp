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

Section::Section(const io::yaml::Node* node, const std::string& path) : node_(node), path_(path) {
  if (node_ != nullptr && node_->is_null()) node_ = nullptr;
  if (node_ != nullptr && !node_->is_mapping()) {
    throw ConfigFileError(describe_key(*node_) + ": must be a mapping of keys (" + path_ + ")");
  }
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
  if (c != nullptr) throw ConfigFileError(describe_key(*c) + ": " + what);
  throw ConfigFileError("'" + (path_.empty() ? key : path_ + "." + key) + "': " + what);
}

double Section::number(const std::string& key, double fallback, double min, double max) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return fallback;
  if (!c->is_scalar()) fail(key, "must be a number");
  double v = 0.0;
  try {
    v = c->as_double();
  } catch (const io::yaml::YamlError&) {
    fail(key, "must be a number, got '" + c->text() + "'");
  }
  if (!std::isfinite(v) || v < min || v > max) {
    fail(key, "must be in [" + num(min) + ", " + num(max) + "], got " + c->text());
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
    fail(key, "must be a whole number, got '" + c->text() + "'");
  }
  if (v < min || v > max) fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + c->text());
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
}

std::string Section::text(const std::string& key, const std::string& fallback) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return fallback;
  if (!c->is_scalar()) fail(key, "must be a text value");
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
}

std::vector<double> Section::numbers(const std::string& key, std::size_t n, double min, double max) {
  const io::yaml::Node* c = child(key);
  if (c == nullptr) return {};
  std::vector<double> v;
  try {
    v = c->as_doubles();
  } catch (const io::yaml::YamlError&) {
    fail(key, "must be a list of numbers");
  }
  if ((n > 0 && v.size() != n) || v.empty()) fail(key, "must be a list of " + (n > 0 ? std::to_string(n) : std::string("one or more")) + " numbers");
  for (double x : v) {
    if (!std::isfinite(x) || x < min || x > max) fail(key, "values must be in [" + num(min) + ", " + num(max) + "]");
  }
  return v;
}

Section Section::sub(const std::string& key) {
  const io::yaml::Node* c = child(key);
  return Section(c, path_.empty() ? key : path_ + "." + key);
}

void Section::finish() {
  if (node_ == nullptr) return;
  for (const io::yaml::Node& c : node_->children()) {
    if (known_.count(c.key()) == 0) {
      std::string list;
      for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
      throw ConfigFileError(describe_key(c) + ": unknown key (known here: " + list + ")");
    }
  }
}

}  // namespace stereonav::app
