// The YAML subset reader's entry points: size limits, then the file read whole and handed to the
// Parser (yaml_parser.h: lines are scanned in yaml_scanner.cpp, the tree built by indentation in
// yaml_tree.cpp, typed reads in yaml_node.cpp). Format notes and the list of refused features are
// in docs/formats-map.md.
#include "stereonav/io/yaml_subset.h"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "yaml_parser.h"

namespace stereonav::io::yaml {

namespace {

std::string too_large(const std::string& source, std::uintmax_t bytes) {
  return source + ": " + std::to_string(bytes) + " bytes is too large for a YAML file (limit " +
         std::to_string(kMaxInputBytes) + ")";
}

}  // namespace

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
