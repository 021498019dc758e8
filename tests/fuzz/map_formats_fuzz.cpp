// libFuzzer entry point: arbitrary bytes through the map-file readers (YAML subset, PGM, PNG).
// Each must return a consistent result or throw its own error type; anything else is a bug.
// Run: ./map_formats_fuzz -max_len=65536 corpus/ (seed with small .yaml, .pgm and .png files).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "stereonav/io/pgm.h"
#include "stereonav/io/png.h"
#include "stereonav/io/yaml_subset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)stereonav::io::yaml::parse(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const stereonav::io::yaml::YamlError&) {
  }
  try {
    const stereonav::io::PgmImage img = stereonav::io::parse_pgm(data, size);
    if (img.pixels.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height)) std::abort();
  } catch (const stereonav::io::PgmError&) {
  }
  try {
    const stereonav::io::PngImage img = stereonav::io::parse_png(data, size);
    if (img.pixels.size() != static_cast<std::size_t>(img.width) * img.height * img.channels) std::abort();
  } catch (const stereonav::io::PngError&) {
  }
  return 0;
}
