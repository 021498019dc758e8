// The YAML subset reader's scanner: the text is cut into Lines (indent, body) with comments and
// document markers removed, and single lines are read for keys, quoted scalars and the indicator
// characters the subset refuses. The tree is built from the Lines in yaml_tree.cpp.
#include <charconv>
#include <climits>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "yaml_parser.h"

namespace stereonav::io::yaml {

namespace {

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

std::string shown(std::string_view s) {
  constexpr std::size_t kShown = 40;  // keep messages readable when the value is long
  std::string r = "'";
  r.append(s.substr(0, kShown));
  if (s.size() > kShown) r += "...";
  return r + "'";
}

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

}  // namespace stereonav::io::yaml
