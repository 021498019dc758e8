// Camera URI queries (see uri_query.h). Part of stereonav_hal, below every camera backend.
#include "stereonav/hal/uri_query.h"

#include <cctype>
#include <cmath>
#include <cstdlib>

namespace stereonav::hal {

UriQuery split_uri_query(const std::string& spec) {
  UriQuery q;
  const std::size_t mark = spec.find('?');
  q.target = spec.substr(0, mark);
  if (mark == std::string::npos) return q;
  std::size_t at = mark + 1;
  while (at <= spec.size()) {
    const std::size_t amp = spec.find('&', at);
    const std::size_t end = amp == std::string::npos ? spec.size() : amp;
    if (end > at) {
      UriParam p;
      p.item = spec.substr(at, end - at);
      const std::size_t eq = p.item.find('=');
      p.key = p.item.substr(0, eq);
      if (eq != std::string::npos) p.value = p.item.substr(eq + 1);
      q.params.push_back(std::move(p));
    }
    at = end + 1;
  }
  return q;
}

bool parse_uri_int(const std::string& text, long lo, long hi, long* out) {
  // 18 digits cannot overflow a long long; longer is out of any range a URI takes.
  if (text.empty() || text.size() > 18 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  const long long v = std::strtoll(text.c_str(), nullptr, 10);
  if (v < lo || v > hi) return false;
  *out = static_cast<long>(v);
  return true;
}

bool parse_uri_int(const std::string& text, int lo, int hi, int* out) {
  long v = 0;
  if (!parse_uri_int(text, static_cast<long>(lo), static_cast<long>(hi), &v)) return false;
  *out = static_cast<int>(v);
  return true;
}

bool parse_uri_number(const std::string& text, double* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0]))) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

std::string unknown_uri_parameter(const std::string& where, const std::string& key, const char* known) {
  return where + "unknown parameter '" + key + "' (known: " + known + ")";
}

}  // namespace stereonav::hal
