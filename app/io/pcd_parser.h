// The PCD reader's internals, shared by its pieces (not part of the public stereonav/io/pcd.h):
// the Parser, whose header parsing and checks are in pcd_header.cpp and whose ascii, binary and
// binary_compressed body readers are in pcd_body.cpp, and the tokenising helpers both use.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "stereonav/io/pcd.h"

namespace stereonav::io::pcd {

struct Field {
  std::string name;
  unsigned size = 0;
  char type = 'F';
  std::uint64_t count = 1;
  std::uint64_t bytes() const { return size * count; }
};

class Parser {
 public:
  Parser(std::string name, const std::uint8_t* data, std::size_t size)
      : name_(std::move(name)), data_(data), size_(size) {}

  PcdInfo run(cloud::PointCloud& out);

 private:
  [[noreturn]] void fail(const std::string& what) const { throw PcdError(name_ + ": " + what); }

  void parse_header();
  void check_header();
  void read_ascii(cloud::PointCloud& out);
  void read_binary(cloud::PointCloud& out);
  void read_compressed(cloud::PointCloud& out);

  std::uint64_t parse_uint(std::string_view key, std::string_view tok) const;
  std::size_t field_index(const char* name) const;
  // The line starting at `pos` (without its '\n'); moves `pos` past it.
  std::string_view next_line(std::size_t& pos) const {
    const void* nl = std::memchr(data_ + pos, '\n', size_ - pos);
    const std::size_t end =
        nl != nullptr ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(nl) - data_) : size_;
    const std::string_view line(reinterpret_cast<const char*>(data_ + pos), end - pos);
    pos = end < size_ ? end + 1 : size_;
    return line;
  }

  std::string name_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t data_off_ = 0;  // first byte after the DATA line
  std::size_t header_lines_ = 0;

  PcdInfo info_;
  std::vector<Field> fields_;
  bool have_fields_ = false, have_size_ = false, have_type_ = false, have_count_ = false;
  bool have_width_ = false, have_height_ = false, have_points_ = false, have_viewpoint_ = false;
  bool have_version_ = false;
  std::vector<unsigned> sizes_;
  std::vector<char> types_;
  std::vector<std::uint64_t> counts_;
  std::uint64_t width_ = 0, height_ = 1, points_ = 0;
  std::size_t xyz_[3] = {0, 0, 0};  // indices into fields_
  std::uint64_t record_bytes_ = 0;  // one point in binary: sum of size * count over all fields
};

// Splits one line on blanks (no allocation beyond the vector).
void split(std::string_view line, std::vector<std::string_view>& toks);

// `s` in quotes for a message, cut after 40 characters.
std::string quoted(std::string_view s);

// Parses a whole token as a float/double (accepting a leading '+', "nan", "inf"). False if the
// token is not entirely a number or is out of range for T.
template <typename T>
bool parse_real(std::string_view tok, T& v) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == end;
}

}  // namespace stereonav::io::pcd
