// yaml::Node's lookups and typed reads (as_double, as_int, as_bool, ...), each failing with the
// node's source, line and path.
#include <charconv>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "yaml_parser.h"

namespace stereonav::io::yaml {

const std::string& Node::source() const {
  static const std::string kDefault = "yaml";
  return source_ != nullptr ? *source_ : kDefault;
}

std::string Node::describe() const { return path_.empty() ? "the document" : "'" + path_ + "'"; }

void Node::fail(const std::string& what) const {
  throw YamlError(source() + ":" + std::to_string(line_) + ": " + describe() + ": " + what);
}

namespace {
const char* kind_name(Node::Kind k) {
  switch (k) {
    case Node::Kind::kNull: return "no value";
    case Node::Kind::kScalar: return "a scalar";
    case Node::Kind::kSequence: return "a sequence";
    case Node::Kind::kMapping: return "a mapping";
  }
  return "?";
}
}  // namespace

const Node& Node::operator[](std::size_t i) const {
  if (kind_ != Kind::kSequence) fail(std::string("expected a sequence, found ") + kind_name(kind_));
  if (i >= children_.size()) {
    fail("index " + std::to_string(i) + " out of range (" + std::to_string(children_.size()) + " items)");
  }
  return children_[i];
}

const Node* Node::find(std::string_view key) const {
  if (kind_ != Kind::kMapping) return nullptr;
  for (const Node& c : children_) {
    if (c.key_ == key) return &c;
  }
  return nullptr;
}

const Node& Node::at(std::string_view key) const {
  const std::string full = path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  if (kind_ != Kind::kMapping) {
    fail("expected a mapping holding '" + full + "', found " + kind_name(kind_));
  }
  const Node* c = find(key);
  if (c == nullptr) throw YamlError(source() + ":" + std::to_string(line_) + ": missing key '" + full + "'");
  return *c;
}

std::string Node::as_string() const {
  if (kind_ != Kind::kScalar) fail(std::string("expected a string, found ") + kind_name(kind_));
  return text_;
}

double Node::as_double() const {
  if (kind_ != Kind::kScalar) fail(std::string("expected a number, found ") + kind_name(kind_));
  std::string_view t = text_;
  bool negative = false;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
    negative = t[0] == '-';
    t.remove_prefix(1);
  }
  if (t == ".inf" || t == ".Inf" || t == ".INF") {
    return negative ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
  }
  if (t == ".nan" || t == ".NaN" || t == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  // from_chars also takes "inf" and "nan", which YAML reads as strings: require a digit or '.'.
  const bool numeric_start = !t.empty() && ((t[0] >= '0' && t[0] <= '9') || t[0] == '.');
  double v = 0;
  if (numeric_start) {
    const char* end = t.data() + t.size();
    const auto r = std::from_chars(t.data(), end, v, std::chars_format::general);
    if (r.ec == std::errc::result_out_of_range && r.ptr == end) fail("number " + shown(text_) + " is out of range");
    if (r.ec == std::errc() && r.ptr == end) return negative ? -v : v;
  }
  fail("expected a number, found " + shown(text_));
}

int Node::as_int() const {
  if (kind_ != Kind::kScalar) fail(std::string("expected an integer, found ") + kind_name(kind_));
  std::string_view t = text_;
  if (!t.empty() && t[0] == '+') t.remove_prefix(1);
  int v = 0;
  const char* end = t.data() + t.size();
  const auto r = std::from_chars(t.data(), end, v);
  if (r.ec == std::errc::result_out_of_range && r.ptr == end) fail("integer " + shown(text_) + " is out of range");
  if (t.empty() || r.ec != std::errc() || r.ptr != end) fail("expected an integer, found " + shown(text_));
  return v;
}

bool Node::as_bool() const {
  if (kind_ != Kind::kScalar) fail(std::string("expected true or false, found ") + kind_name(kind_));
  const std::string& t = text_;
  if (t == "true" || t == "True" || t == "TRUE" || t == "yes" || t == "Yes" || t == "YES" || t == "on" ||
      t == "On" || t == "ON") {
    return true;
  }
  if (t == "false" || t == "False" || t == "FALSE" || t == "no" || t == "No" || t == "NO" || t == "off" ||
      t == "Off" || t == "OFF") {
    return false;
  }
  fail("expected true or false, found " + shown(t));
}

std::vector<double> Node::as_doubles() const {
  if (kind_ != Kind::kSequence) fail(std::string("expected a sequence of numbers, found ") + kind_name(kind_));
  std::vector<double> v;
  v.reserve(children_.size());
  for (const Node& c : children_) v.push_back(c.as_double());
  return v;
}

}  // namespace stereonav::io::yaml
