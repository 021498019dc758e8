// A small YAML reader we own, for map metadata and the robot's config files: block mappings nested by
// indentation, block sequences, one-line flow sequences of scalars, plain / single- / double-quoted
// scalars, comments and a leading `---`. Everything else is refused with the line number.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace stereonav::io::yaml {

// Limits that keep a hostile or mistaken file from exhausting the stack or the heap (a config file
// is a few KiB; one line of "- - - ..." used to recurse once per level). Over either: YamlError.
// Sequences and mappings (block or flow) nested deeper than this are refused, with the line.
inline constexpr int kMaxDepth = 64;
// Documents longer than this are refused before parsing (parse() and read_file() alike). A node
// costs ~230 bytes however short its text, so this also bounds the tree (60 MB measured for 1 MiB
// of "- 1" lines, the worst case).
inline constexpr std::size_t kMaxInputBytes = std::size_t{1} << 20;
// Paths longer than this are kept as "..." and their last kMaxPathChars characters: a path is for
// messages only, and copying a long key's path into every node below it would grow quadratically.
inline constexpr std::size_t kMaxPathChars = 256;

// Every message starts "<source>:<line>: " (source: the file name, or the name given to parse()).
class YamlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One node of the tree. Mappings keep their keys in file order; each child knows its key, its path
// from the root (`robot.wheels[1].radius`) and its line, so every error can point at the file.
class Node {
 public:
  // kNull: an empty value (`key:` with nothing under it), `~` or a plain `null`.
  enum class Kind { kNull, kScalar, kSequence, kMapping };

  Kind kind() const { return kind_; }
  bool is_null() const { return kind_ == Kind::kNull; }
  bool is_scalar() const { return kind_ == Kind::kScalar; }
  bool is_sequence() const { return kind_ == Kind::kSequence; }
  bool is_mapping() const { return kind_ == Kind::kMapping; }

  int line() const { return line_; }                    // 1-based line where the node starts
  const std::string& key() const { return key_; }       // key in the parent mapping ("" otherwise)
  const std::string& path() const { return path_; }     // "" for the root
  const std::string& source() const;  // "yaml" for a default-constructed node
  // The scalar's text after unquoting (empty for other kinds).
  const std::string& text() const { return text_; }
  bool quoted() const { return quoted_; }

  // Sequence items, or mapping values in key order (their key() gives the key); empty otherwise.
  const std::vector<Node>& children() const { return children_; }
  std::size_t size() const { return children_.size(); }
  // Sequence item i; throws naming the path when this is not a sequence or i is out of range.
  const Node& operator[](std::size_t i) const;

  // Mapping lookups. find: nullptr when absent (or when this is not a mapping).
  const Node* find(std::string_view key) const;
  bool has(std::string_view key) const { return find(key) != nullptr; }
  // Throws "missing key 'a.b'" (with this mapping's line) when absent, or when this is not a mapping.
  const Node& at(std::string_view key) const;

  // Typed reads of a scalar. Each throws YamlError naming the path and line on a wrong kind or
  // a value that does not convert. Quoted scalars convert too (as yaml-cpp, which ROS uses, does).
  std::string as_string() const;
  // Decimal or exponent notation, with YAML's .inf / -.inf / .nan; out-of-range values are refused.
  double as_double() const;
  // Decimal integers with optional sign, within int.
  int as_int() const;
  // true/false (also True/TRUE/False/FALSE, and YAML 1.1's yes/no/on/off).
  bool as_bool() const;
  // A sequence (flow or block) whose items are all numbers.
  std::vector<double> as_doubles() const;

  // Throws YamlError("<source>:<line>: '<path>': <what>") — for callers validating values.
  [[noreturn]] void fail(const std::string& what) const;

 private:
  friend class Parser;
  std::string describe() const;  // "'path'" or "the document"

  Kind kind_ = Kind::kNull;
  int line_ = 0;
  bool quoted_ = false;
  std::string key_;
  std::string path_;
  std::string text_;
  std::vector<Node> children_;
  std::shared_ptr<const std::string> source_;  // shared by every node of one document
};

// Parses one document. `source` names it in messages. An empty document is a null root.
Node parse(std::string_view text, const std::string& source);

// Reads and parses a file; a missing or unreadable file throws YamlError naming it.
Node read_file(const std::string& path);

}  // namespace stereonav::io::yaml
