// libFuzzer entry point: arbitrary bytes as a stereo calibration file through load_calibration (the
// size and nesting pre-check, OpenCV's FileStorage, the checks of docs/calibration.md) and as both
// files of load_calibration_pair. Each must return a calibration that validates or throw
// CalibrationError (the loader converts cv::Exception); anything else is a bug.
// Run: ./calibration_fuzz -max_len=65536 corpus/ (seeds: both forms, YAML and XML).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "stereonav/stereo/calibration.h"

namespace {

namespace fs = std::filesystem;
using stereonav::stereo::CalibrationError;
using stereonav::stereo::StereoCalibration;

// The loaders take a path only (the pre-check reads the file itself), so each input is written to
// one file in a private temporary directory, removed at exit.
std::string g_dir, g_path;

void remove_dir() {
  std::error_code ec;
  fs::remove_all(g_dir, ec);
}

const std::string& input_path() {
  if (g_path.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "stereonav_calibration_fuzz_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) std::abort();
    g_dir = tmpl;
    g_path = g_dir + "/calibration.yaml";
    std::atexit(remove_dir);
  }
  return g_path;
}

// A calibration that came back must pass validate() again: the loader returned it as checked.
void check(const StereoCalibration& c) {
  try {
    stereonav::stereo::validate(c, "fuzz");
  } catch (const CalibrationError&) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = input_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  if (std::fclose(f) != 0) std::abort();
  try {
    check(stereonav::stereo::load_calibration(path));
  } catch (const CalibrationError&) {
  }
  try {
    check(stereonav::stereo::load_calibration_pair(path, path, 640, 480));
  } catch (const CalibrationError&) {
  }
  return 0;
}
