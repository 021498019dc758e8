// The YAML subset reader's tree builder: block mappings and sequences nested by the indentation of
// the scanned Lines (yaml_scanner.cpp), one-line flow sequences, and plain and quoted scalars; each
// node gets its key, path and line for messages.
#include <algorithm>
#include <string>
#include <string_view>
#include <utility>

#include "yaml_parser.h"

namespace stereonav::io::yaml {

namespace {

// `path` + `suffix`, cut to its last kMaxPathChars characters behind "..." when longer.
std::string child_path(const std::string& path, std::string_view sep, std::string_view suffix) {
  std::string p;
  p.reserve(std::min(path.size() + sep.size() + suffix.size(), kMaxPathChars + 3));
  if (path.size() + sep.size() + suffix.size() <= kMaxPathChars) {
    p.append(path).append(sep).append(suffix);
    return p;
  }
  std::string whole = path;
  whole.append(sep).append(suffix);
  p = "...";
  p.append(whole, whole.size() - kMaxPathChars, kMaxPathChars);
  return p;
}

bool is_seq_entry(std::string_view t) { return t == "-" || (t.size() >= 2 && t[0] == '-' && t[1] == ' '); }

}  // namespace

Node Parser::plain_scalar(std::string_view t, int number, const std::string& key, const std::string& path) const {
  check_indicator(t, number);
  if (t == "~" || t == "null" || t == "Null" || t == "NULL") return make(Node::Kind::kNull, number, key, path);
  Node n = make(Node::Kind::kScalar, number, key, path);
  n.text_ = std::string(t);
  return n;
}

Node Parser::parse_inline(std::string_view t, int number, const std::string& key, const std::string& path) const {
  if (t[0] == '[') {
    // A flow sequence is one more level (its items are scalars: nested flows are refused).
    if (depth_ + 1 > kMaxDepth) {
      fail(number, "nesting deeper than " + std::to_string(kMaxDepth) + " levels of sequences and mappings");
    }
    return parse_flow_sequence(t, number, key, path);
  }
  if (t[0] == '\'' || t[0] == '"') {
    std::size_t end = 0;
    Node n = make(Node::Kind::kScalar, number, key, path);
    n.text_ = unquote(t, 0, &end, number);
    n.quoted_ = true;
    if (end != t.size()) fail(number, "unexpected text " + shown(t.substr(end)) + " after quoted scalar");
    return n;
  }
  if (key_colon(t, number) != std::string_view::npos) {
    fail(number, "a mapping cannot start on the same line as its key (put it on the next line, indented)");
  }
  return plain_scalar(t, number, key, path);
}

Node Parser::parse_flow_sequence(std::string_view t, int number, const std::string& key,
                                 const std::string& path) const {
  Node seq = make(Node::Kind::kSequence, number, key, path);
  std::size_t i = 1;
  auto skip = [&] {
    while (i < t.size() && is_blank(t[i])) ++i;
  };
  skip();
  if (i < t.size() && t[i] == ']') {
    ++i;
  } else {
    for (;;) {
      skip();
      if (i >= t.size()) fail(number, "flow sequence not closed on this line (multi-line '[ ... ]' is not supported)");
      const std::string item_path = child_path(path, "", "[" + std::to_string(seq.children_.size()) + "]");
      const char c = t[i];
      if (c == ',' || c == ']') fail(number, "empty entry in flow sequence");
      if (c == '[') fail(number, "nested flow sequences are not supported");
      if (c == '\'' || c == '"') {
        std::size_t end = 0;
        Node n = make(Node::Kind::kScalar, number, "", item_path);
        n.text_ = unquote(t, i, &end, number);
        n.quoted_ = true;
        seq.children_.push_back(std::move(n));
        i = end;
      } else {
        const std::size_t start = i;
        while (i < t.size() && t[i] != ',' && t[i] != ']' && t[i] != '[' && t[i] != '{' && t[i] != '}') ++i;
        if (i < t.size() && (t[i] == '[' || t[i] == '{' || t[i] == '}')) {
          fail(number, std::string("unexpected '") + t[i] + "' inside a flow sequence");
        }
        std::string_view item = t.substr(start, i - start);
        while (!item.empty() && is_blank(item.back())) item.remove_suffix(1);
        if (key_colon(item, number) != std::string_view::npos) {
          fail(number, "flow mappings ('key: value' inside '[ ... ]') are not supported");
        }
        seq.children_.push_back(plain_scalar(item, number, "", item_path));
      }
      skip();
      if (i >= t.size()) fail(number, "flow sequence not closed on this line (multi-line '[ ... ]' is not supported)");
      if (t[i] == ']') {
        ++i;
        break;
      }
      if (t[i] != ',') fail(number, "expected ',' or ']' in flow sequence, found " + shown(t.substr(i)));
      ++i;
      skip();
      if (i < t.size() && t[i] == ']') {  // a trailing comma is allowed
        ++i;
        break;
      }
    }
  }
  skip();
  if (i != t.size()) fail(number, "unexpected text " + shown(t.substr(i)) + " after flow sequence");
  return seq;
}

Node Parser::parse_node(const std::string& key, const std::string& path) {
  const Line& l = lines_[pos_];
  if (is_seq_entry(l.text())) return parse_sequence(l.indent, key, path);
  if (key_colon(l.text(), l.number) != std::string_view::npos) return parse_mapping(l.indent, key, path);
  Node n = parse_inline(l.text(), l.number, key, path);
  ++pos_;
  return n;
}

Node Parser::parse_mapping(int indent, const std::string& key, const std::string& path) {
  const Level level(*this, lines_[pos_].number);
  Node map = make(Node::Kind::kMapping, lines_[pos_].number, key, path);
  while (pos_ < lines_.size() && lines_[pos_].indent == indent) {
    const Line& l = lines_[pos_];
    const int number = l.number;
    const std::string_view text = l.text();
    if (is_seq_entry(text)) fail(number, "sequence entry where a mapping key was expected");
    const std::size_t colon = key_colon(text, number);
    if (colon == std::string_view::npos) fail(number, "expected 'key: value', found " + shown(text));
    const std::string k = parse_key(text.substr(0, colon), number);
    for (const Node& c : map.children_) {
      if (c.key_ == k) fail(number, "duplicate key " + shown(k) + " (first on line " + std::to_string(c.line_) + ")");
    }
    const std::string value_path = child_path(path, path.empty() ? "" : ".", k);
    std::string_view rest = text.substr(colon + 1);
    while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
    if (!rest.empty()) {
      map.children_.push_back(parse_inline(rest, number, k, value_path));
      ++pos_;
      if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
        fail(lines_[pos_].number, "unexpected indentation: " + shown(k) + " already has a value on line " +
                                      std::to_string(number) + " (multi-line scalars are not supported)");
      }
      continue;
    }
    ++pos_;
    if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
      map.children_.push_back(parse_node(k, value_path));
    } else if (pos_ < lines_.size() && lines_[pos_].indent == indent && is_seq_entry(lines_[pos_].text())) {
      map.children_.push_back(parse_sequence(indent, k, value_path));  // "key:\n- item": same indent
    } else {
      map.children_.push_back(make(Node::Kind::kNull, number, k, value_path));
    }
  }
  if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
    fail(lines_[pos_].number, "bad indentation (" + std::to_string(lines_[pos_].indent) +
                                  " spaces, but the enclosing mapping's keys are at " + std::to_string(indent) + ")");
  }
  return map;
}

Node Parser::parse_sequence(int indent, const std::string& key, const std::string& path) {
  const Level level(*this, lines_[pos_].number);
  Node seq = make(Node::Kind::kSequence, lines_[pos_].number, key, path);
  while (pos_ < lines_.size() && lines_[pos_].indent == indent && is_seq_entry(lines_[pos_].text())) {
    Line& l = lines_[pos_];
    const int number = l.number;
    const std::string item_path = child_path(path, "", "[" + std::to_string(seq.children_.size()) + "]");
    const std::string_view text = l.text();
    std::size_t off = 1;
    while (off < text.size() && text[off] == ' ') ++off;
    if (off == text.size()) {
      ++pos_;
      if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
        seq.children_.push_back(parse_node("", item_path));
      } else {
        seq.children_.push_back(make(Node::Kind::kNull, number, "", item_path));
      }
      continue;
    }
    const std::string_view rest = text.substr(off);
    if (is_seq_entry(rest) || key_colon(rest, number) != std::string_view::npos) {
      // "- key: v" / "- - x": the item is a block node whose first line starts at the item's column;
      // its further lines sit at that column.
      l.indent += static_cast<int>(off);
      l.start += off;
      seq.children_.push_back(parse_node("", item_path));
      continue;
    }
    seq.children_.push_back(parse_inline(rest, number, "", item_path));
    ++pos_;
    if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
      fail(lines_[pos_].number, "unexpected indentation after sequence item on line " + std::to_string(number) +
                                    " (multi-line scalars are not supported)");
    }
  }
  if (pos_ < lines_.size() && lines_[pos_].indent > indent) {
    fail(lines_[pos_].number, "bad indentation (" + std::to_string(lines_[pos_].indent) +
                                  " spaces, but the enclosing sequence's items are at " + std::to_string(indent) + ")");
  }
  return seq;
}

}  // namespace stereonav::io::yaml
