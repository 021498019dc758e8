// The YAML subset reader's internals, shared by its pieces (not part of the public
// stereonav/io/yaml_subset.h): the scanned Line, the text helpers both halves use, and the Parser.
// Its members are defined in yaml_scanner.cpp (lines, comments, quotes, keys, indicators) and
// yaml_tree.cpp (the tree built by indentation, flow sequences, scalars).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "stereonav/io/yaml_subset.h"

namespace stereonav::io::yaml {

struct Line {
  int number = 0;    // 1-based
  int indent = 0;    // leading spaces, plus the width of the "- " entries already consumed
  std::string body;  // after the indent, comment removed, right-trimmed; never empty
  std::size_t start = 0;  // the unparsed rest begins here ("- - x" moves it on, copying nothing)
  std::string_view text() const { return std::string_view(body).substr(start); }
};

inline bool is_blank(char c) { return c == ' ' || c == '\t'; }

// `s` in quotes for a message, cut after 40 characters.
std::string shown(std::string_view s);

class Parser {
 public:
  Parser(std::string_view text, const std::string& source)
      : src_(std::make_shared<const std::string>(source)) {
    split_lines(text);
  }

  Node run() {
    if (lines_.empty()) {
      Node root = make(Node::Kind::kNull, 1, "", "");
      return root;
    }
    Node root = parse_node("", "");
    if (pos_ < lines_.size()) {
      const Line& l = lines_[pos_];
      fail(l.number, l.indent > 0 ? "bad indentation (" + std::to_string(l.indent) + " spaces, expected " +
                                        std::to_string(lines_[0].indent) + ")"
                                  : "unexpected " + shown(l.text()) + " after the document's top-level node");
    }
    return root;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw YamlError(*src_ + ":" + std::to_string(line) + ": " + what);
  }

  Node make(Node::Kind kind, int line, const std::string& key, const std::string& path) const {
    Node n;
    n.kind_ = kind;
    n.line_ = line;
    n.key_ = key;
    n.path_ = path;
    n.source_ = src_;
    return n;
  }

  void split_lines(std::string_view text);
  std::string strip_comment(std::string_view t, int number) const;
  // Position of the ':' that makes `t` a "key: value" entry, or npos.
  std::size_t key_colon(std::string_view t, int number) const;
  std::string parse_key(std::string_view k, int number) const;

  Node parse_node(const std::string& key, const std::string& path);
  Node parse_mapping(int indent, const std::string& key, const std::string& path);
  Node parse_sequence(int indent, const std::string& key, const std::string& path);
  Node parse_inline(std::string_view t, int number, const std::string& key, const std::string& path) const;
  Node parse_flow_sequence(std::string_view t, int number, const std::string& key, const std::string& path) const;
  // A quoted scalar starting at t[start]; sets *end past its closing quote.
  std::string unquote(std::string_view t, std::size_t start, std::size_t* end, int number) const;
  Node plain_scalar(std::string_view t, int number, const std::string& key, const std::string& path) const;
  void check_indicator(std::string_view t, int number) const;

  // Entered once per sequence or mapping being parsed; refuses nesting beyond kMaxDepth before
  // recursing further, so the stack use is bounded whatever the input.
  class Level {
   public:
    Level(Parser& p, int number) : p_(p) {
      if (++p_.depth_ > kMaxDepth) {
        p_.fail(number, "nesting deeper than " + std::to_string(kMaxDepth) + " levels of sequences and mappings");
      }
    }
    ~Level() { --p_.depth_; }
    Level(const Level&) = delete;
    Level& operator=(const Level&) = delete;

   private:
    Parser& p_;
  };

  std::shared_ptr<const std::string> src_;
  std::vector<Line> lines_;
  std::size_t pos_ = 0;
  int depth_ = 0;
};

}  // namespace stereonav::io::yaml
