// The YAML subset reader: lines are cut into (indent, text) with comments removed, then block
// mappings and sequences are built by indentation; flow sequences and scalars are parsed per line.
// Format notes and the list of refused features are in docs/formats-map.md.
#include "stereonav/io/yaml_subset.h"

#include <cerrno>
#include <charconv>
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <algorithm>
#include <system_error>
#include <utility>

namespace stereonav::io::yaml {

namespace {

struct Line {
  int number = 0;    // 1-based
  int indent = 0;    // leading spaces, plus the width of the "- " entries already consumed
  std::string body;  // after the indent, comment removed, right-trimmed; never empty
  std::size_t start = 0;  // the unparsed rest begins here ("- - x" moves it on, copying nothing)
  std::string_view text() const { return std::string_view(body).substr(start); }
};

std::string too_large(const std::string& source, std::uintmax_t bytes) {
  return source + ": " + std::to_string(bytes) + " bytes is too large for a YAML file (limit " +
         std::to_string(kMaxInputBytes) + ")";
}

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

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string shown(std::string_view s) {
  constexpr std::size_t kShown = 40;  // keep messages readable when the value is long
  std::string r = "'";
  r.append(s.substr(0, kShown));
  if (s.size() > kShown) r += "...";
  return r + "'";
}

// Index just past the quoted scalar opening at t[start] (' or "), or npos when it does not close on
// this line. Single quotes escape themselves as ''; double quotes use backslash escapes.
std::size_t quoted_end(std::string_view t, std::size_t start) {
  const char q = t[start];
  for (std::size_t i = start + 1; i < t.size(); ++i) {
    if (q == '"' && t[i] == '\\') {
      ++i;
    } else if (t[i] == q) {
      if (q == '\'' && i + 1 < t.size() && t[i + 1] == '\'') {
        ++i;
      } else {
        return i + 1;
      }
    }
  }
  return std::string_view::npos;
}

// A quote starts a quoted scalar only where a scalar can start: at the start of the text, or after
// '[' / ',' (flow sequence) or an indicator ':' / '-' followed by blanks. Elsewhere it is a plain
// character ("don't").
bool quote_opens(std::string_view t, std::size_t i) {
  std::size_t k = i;
  while (k > 0 && is_blank(t[k - 1])) --k;
  if (k == 0) return true;
  const char p = t[k - 1];
  if (p == '[' || p == ',') return true;
  return (p == ':' || p == '-') && k < i;
}

bool is_seq_entry(std::string_view t) { return t == "-" || (t.size() >= 2 && t[0] == '-' && t[1] == ' '); }

std::string utf8(std::uint32_t cp) {
  std::string s;
  if (cp < 0x80) {
    s += static_cast<char>(cp);
  } else if (cp < 0x800) {
    s += static_cast<char>(0xC0 | (cp >> 6));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    s += static_cast<char>(0xE0 | (cp >> 12));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    s += static_cast<char>(0xF0 | (cp >> 18));
    s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    s += static_cast<char>(0x80 | (cp & 0x3F));
  }
  return s;
}

}  // namespace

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

std::string Parser::strip_comment(std::string_view t, int number) const {
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if ((c == '\'' || c == '"') && quote_opens(t, i)) {
      const std::size_t e = quoted_end(t, i);
      if (e == std::string_view::npos) {
        fail(number, "unterminated quoted scalar (quoted scalars must close on the same line)");
      }
      i = e - 1;
    } else if (c == '#' && (i == 0 || is_blank(t[i - 1]))) {
      t = t.substr(0, i);
      break;
    }
  }
  while (!t.empty() && is_blank(t.back())) t.remove_suffix(1);
  return std::string(t);
}

void Parser::split_lines(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM
  bool started = false, had_marker = false;
  int number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view raw = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++number;
    if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);

    std::size_t indent = 0;
    while (indent < raw.size() && raw[indent] == ' ') ++indent;
    std::string body = strip_comment(raw.substr(indent), number);
    if (body.empty() || body.find_first_not_of(" \t") == std::string::npos) continue;
    if (body[0] == '\t') fail(number, "tab in indentation (YAML indents with spaces only)");
    if (indent > static_cast<std::size_t>(INT_MAX / 2)) fail(number, "line indented too far");

    if (indent == 0 && (body == "---" || body.rfind("--- ", 0) == 0)) {
      if (started || had_marker) fail(number, "multiple documents are not supported (second '---')");
      if (body != "---") fail(number, "content on the '---' line is not supported; start it on the next line");
      had_marker = true;
      continue;
    }
    if (indent == 0 && (body == "..." || body.rfind("... ", 0) == 0)) {
      fail(number, "document end marker '...' is not supported (one document per file)");
    }
    if (indent == 0 && body[0] == '%') fail(number, "directives (" + shown(body) + ") are not supported");
    if (body.size() >= 2 && body[0] == '-' && body[1] == '\t') {
      fail(number, "tab after '-' (use a space)");
    }
    started = true;
    lines_.push_back(Line{number, static_cast<int>(indent), std::move(body), 0});
  }
}

std::size_t Parser::key_colon(std::string_view t, int number) const {
  if (t.empty()) return std::string_view::npos;
  if (t[0] == '[' || t[0] == '{') return std::string_view::npos;  // a flow node, never a key here
  std::size_t i = 0;
  if (t[0] == '\'' || t[0] == '"') {
    i = quoted_end(t, 0);
    if (i == std::string_view::npos) fail(number, "unterminated quoted scalar");
    while (i < t.size() && is_blank(t[i])) ++i;
    if (i < t.size() && t[i] == ':' && (i + 1 == t.size() || is_blank(t[i + 1]))) return i;
    return std::string_view::npos;
  }
  for (; i < t.size(); ++i) {
    if (t[i] == ':' && (i + 1 == t.size() || is_blank(t[i + 1]))) return i;
  }
  return std::string_view::npos;
}

std::string Parser::parse_key(std::string_view k, int number) const {
  while (!k.empty() && is_blank(k.back())) k.remove_suffix(1);
  if (k.empty()) fail(number, "empty mapping key");
  if (k[0] == '\'' || k[0] == '"') {
    std::size_t end = 0;
    std::string s = unquote(k, 0, &end, number);
    if (end != k.size()) fail(number, "unexpected text after quoted key");
    return s;
  }
  if (k[0] == '?' && (k.size() == 1 || is_blank(k[1]))) fail(number, "complex keys ('?') are not supported");
  check_indicator(k, number);
  return std::string(k);
}

// Characters that YAML reserves at the start of a plain scalar, each naming a feature we refuse.
void Parser::check_indicator(std::string_view t, int number) const {
  switch (t[0]) {
    case '{': fail(number, "flow mappings ('{ ... }') are not supported");
    case '&': fail(number, "anchors ('&') are not supported");
    case '*': fail(number, "aliases ('*') are not supported");
    case '!': fail(number, "tags ('!') are not supported");
    case '|':
    case '>': fail(number, "block scalars ('|', '>') are not supported");
    case '@':
    case '`': fail(number, std::string("'") + t[0] + "' is reserved in YAML and cannot start a plain scalar");
    case '%': fail(number, "'%' cannot start a plain scalar (directives are not supported)");
    case ']':
    case '}':
    case ',': fail(number, std::string("unexpected '") + t[0] + "'");
    default: break;
  }
  if (t[0] == '?' && (t.size() == 1 || is_blank(t[1]))) fail(number, "complex keys ('?') are not supported");
}

std::string Parser::unquote(std::string_view t, std::size_t start, std::size_t* end, int number) const {
  const std::size_t e = quoted_end(t, start);
  if (e == std::string_view::npos) fail(number, "unterminated quoted scalar");
  *end = e;
  const std::string_view body = t.substr(start + 1, e - start - 2);
  std::string s;
  if (t[start] == '\'') {
    for (std::size_t i = 0; i < body.size(); ++i) {
      s += body[i];
      if (body[i] == '\'') ++i;  // '' -> '
    }
    return s;
  }
  for (std::size_t i = 0; i < body.size(); ++i) {
    if (body[i] != '\\') {
      s += body[i];
      continue;
    }
    const char c = body[++i];  // the closing quote guarantees a character after a backslash
    int hex = 0;
    switch (c) {
      case '0': s += '\0'; break;
      case 'a': s += '\a'; break;
      case 'b': s += '\b'; break;
      case 't':
      case '\t': s += '\t'; break;
      case 'n': s += '\n'; break;
      case 'v': s += '\v'; break;
      case 'f': s += '\f'; break;
      case 'r': s += '\r'; break;
      case 'e': s += '\x1b'; break;
      case ' ': s += ' '; break;
      case '"': s += '"'; break;
      case '/': s += '/'; break;
      case '\\': s += '\\'; break;
      case 'x': hex = 2; break;
      case 'u': hex = 4; break;
      case 'U': hex = 8; break;
      default: fail(number, std::string("unknown escape '\\") + c + "' in double-quoted scalar");
    }
    if (hex == 0) continue;
    if (i + static_cast<std::size_t>(hex) >= body.size()) fail(number, "truncated escape in double-quoted scalar");
    std::uint32_t cp = 0;
    const char* first = body.data() + i + 1;
    const auto r = std::from_chars(first, first + hex, cp, 16);
    if (r.ec != std::errc() || r.ptr != first + hex) {
      fail(number, "bad hexadecimal escape in double-quoted scalar");
    }
    if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) fail(number, "escape is not a Unicode code point");
    s += utf8(cp);
    i += static_cast<std::size_t>(hex);
  }
  return s;
}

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

// ---- Node ---------------------------------------------------------------------------------------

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

// ---- entry points -------------------------------------------------------------------------------

Node parse(std::string_view text, const std::string& source) {
  if (text.size() > kMaxInputBytes) throw YamlError(too_large(source, text.size()));
  return Parser(text, source).run();
}

Node read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw YamlError(path + ": is a directory, not a YAML file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw YamlError(path + ": cannot open: " + std::strerror(errno));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxInputBytes) throw YamlError(too_large(path, size));
  // Read at most one byte over the limit: a FIFO or device with no size cannot feed us forever.
  std::string text(kMaxInputBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw YamlError(path + ": read error");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxInputBytes) throw YamlError(path + ": more than " + std::to_string(kMaxInputBytes) +
                                                    " bytes is too large for a YAML file");
  return parse(text, path);
}

}  // namespace stereonav::io::yaml
