// The `?key=value&key=value` tail of a camera URI (gige:, replay:, uvc:), split one way for every
// scheme. Each backend keeps its own keys and rules; the splitting, the numbers and the unknown-key
// message are here, so `gige:a?fps=30` and `uvc:1:2?fps=30` read the same.
#pragma once

#include <string>
#include <vector>

namespace stereonav::hal {

struct UriParam {
  std::string item;   // as written, for messages: "fps=30", "resend", "right="
  std::string key;    // before the first '='
  std::string value;  // after it; "" when there is no '=' or nothing after it
};

// What follows the scheme: `<target>[?<query>]`.
struct UriQuery {
  std::string target;            // before the first '?': a directory, camera name or vid:pid
  std::vector<UriParam> params;  // the query's items in the order written; empty items skipped.
                                 // A repeated key comes twice: the scheme applies both, the last wins.
};
UriQuery split_uri_query(const std::string& spec);

// A whole decimal integer in [lo, hi]: digits only (no sign, space or base prefix). False otherwise,
// *out untouched.
bool parse_uri_int(const std::string& text, long lo, long hi, long* out);
bool parse_uri_int(const std::string& text, int lo, int hi, int* out);
// A whole finite decimal number (no leading space; "inf" and "nan" refused). False otherwise.
bool parse_uri_number(const std::string& text, double* out);

// `<where>unknown parameter '<key>' (known: <known>)`, the message of every scheme.
std::string unknown_uri_parameter(const std::string& where, const std::string& key, const char* known);

}  // namespace stereonav::hal
