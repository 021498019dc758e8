// `stereonav calibration import`: a stereo calibration written by another tool (ROS
// camera_calibration, a ZED factory file, OpenCV's stereo_calib pair) into the single-file OpenCV
// YAML that camera.calibration names (docs/calibration.md "Importing a calibration").
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "stereonav/stereo/calibration.h"
#include "stereonav/stereo/calibration_import.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav calibration import (--ros LEFT.yaml RIGHT.yaml | --zed SN.conf --resolution R |\n"
    "                                     --opencv INTRINSICS.yml EXTRINSICS.yml [--width W --height H])\n"
    "                                    --out stereo.yaml\n"
    "  --ros: the two camera_info files ROS camera_calibration writes (left.yaml, right.yaml)\n"
    "  --zed: a ZED factory calibration file (SN<serial>.conf); R: 2K, FHD, HD or VGA (per-eye size)\n"
    "  --opencv: OpenCV's stereo_calib sample pair (M1 D1 M2 D2 / R T); --width/--height when the\n"
    "      intrinsics file has no image size\n"
    "  --out: the single-file calibration to write (camera.calibration in the board file)\n"
    "Exit status: 0 written; 1 the input refused (the file and key named), nothing written; 2 usage.\n";

}  // namespace

int cmd_calibration(int argc, char** argv) {
  if (argc >= 3 && (std::strcmp(argv[2], "--help") == 0 || std::strcmp(argv[2], "-h") == 0)) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (argc < 3 || std::strcmp(argv[2], "import") != 0) throw UsageError("the only subcommand is `import`");
  std::string format, out, resolution;
  std::vector<std::string> inputs;
  int width = 0, height = 0;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw UsageError(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  auto whole = [&](int& i) {
    const std::string v = value(i);
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (end == v.c_str() || *end != '\0' || n < 1 || n > 65535) throw UsageError(std::string(argv[i - 1]) + " wants 1..65535, got '" + v + "'");
    return static_cast<int>(n);
  };
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (a == "--ros" || a == "--opencv" || a == "--zed") {
      if (!format.empty()) throw UsageError("give one of --ros, --zed, --opencv");
      format = a.substr(2);
      inputs.push_back(value(i));
      if (format != "zed") inputs.push_back(value(i));
    } else if (a == "--resolution") {
      resolution = value(i);
    } else if (a == "--out") {
      out = value(i);
    } else if (a == "--width") {
      width = whole(i);
    } else if (a == "--height") {
      height = whole(i);
    } else {
      throw UsageError("unexpected argument '" + a + "'");
    }
  }
  if (format.empty()) throw UsageError("give one of --ros LEFT RIGHT, --zed FILE --resolution R, --opencv INTRINSICS EXTRINSICS");
  if (out.empty()) throw UsageError("--out FILE is required");
  if (format == "zed" && resolution.empty()) throw UsageError("--zed needs --resolution 2K|FHD|HD|VGA");
  if (format != "zed" && !resolution.empty()) throw UsageError("--resolution is for --zed");
  if (format != "opencv" && (width > 0 || height > 0)) throw UsageError("--width/--height are for --opencv");
  try {
    stereo::StereoCalibration c;
    if (format == "ros") c = stereo::import_ros(inputs[0], inputs[1]);
    if (format == "zed") c = stereo::import_zed(inputs[0], resolution);
    if (format == "opencv") c = stereo::load_calibration_pair(inputs[0], inputs[1], width, height);
    stereo::save_calibration(c, out);
    std::printf("calibration import: %s from %s: %dx%d per eye, fx %.2f px, baseline %.4f m\n", out.c_str(),
                format.c_str(), c.image_width, c.image_height, c.K1[0], c.baseline_m());
    return 0;
  } catch (const stereo::CalibrationError& e) {
    std::fprintf(stderr, "stereonav calibration import: %s\nnothing was written.\n", e.what());
    return 1;
  }
}

}  // namespace stereonav::app

STEREONAV_COMMAND("calibration",
                  "import a stereo calibration from ROS camera_calibration, a ZED factory file or OpenCV's pair",
                  stereonav::app::cmd_calibration)
