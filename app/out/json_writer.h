// A minimal streaming JSON writer for the tools' --json output (one object, no dependencies).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stereonav::app {

class JsonWriter {
 public:
  JsonWriter& begin_object(const char* key = nullptr);
  JsonWriter& end_object();
  JsonWriter& begin_array(const char* key = nullptr);
  JsonWriter& end_array();
  JsonWriter& value(const char* key, double v);  // non-finite → null
  JsonWriter& value(const char* key, std::uint64_t v);
  JsonWriter& value(const char* key, std::int64_t v);
  JsonWriter& value(const char* key, bool v);
  JsonWriter& value(const char* key, const std::string& v);
  // Without this, a string literal would convert to bool and print `true`.
  JsonWriter& value(const char* key, const char* v) { return value(key, std::string(v)); }
  JsonWriter& null(const char* key);
  const std::string& str() const { return out_; }

 private:
  void prefix(const char* key);
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
};

std::string json_escape(const std::string& s);

}  // namespace stereonav::app
