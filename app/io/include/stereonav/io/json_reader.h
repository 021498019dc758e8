// A strict JSON reader (RFC 8259) for what stereonav reads back: the messages of its own MCAP
// recordings (`stereonav replay`). A document tree; numbers keep their text, so 64-bit integers
// (nanosecond stamps) and doubles printed with 17 digits come back exactly. Strict: one value, no
// trailing text, no duplicate keys (also the tests' reader of the tools' --json output). Allocates: init-time
// and tool use only. Bad input is a JsonError with the offset.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace stereonav::io::json {

struct JsonError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Value {
  enum class Kind : std::uint8_t { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  std::string text;  // a string's value, or a number's text
  std::vector<Value> items;
  std::vector<std::pair<std::string, Value>> members;

  bool is_null() const { return kind == Kind::kNull; }
  // A member (null: none, or not an object).
  const Value* find(std::string_view key) const;
  // Typed access; JsonError naming the key when missing or of another kind.
  const Value& at(std::string_view key) const;
  double number() const;
  std::int64_t int64() const;  // a whole number within int64
  std::uint64_t uint64() const;
  const std::string& string() const;
  bool flag() const;
  const std::vector<Value>& array() const;
};

Value parse(std::string_view text);

// Standard base64 (RFC 4648, padding required) into `out` of `cap` bytes; the decoded size, or -1
// when the text is not base64 or does not fit.
long long decode_base64(std::string_view text, std::uint8_t* out, std::size_t cap);

}  // namespace stereonav::io::json
