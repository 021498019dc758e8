// `stereonav synth`: writes the synthetic stereo room (board/sim) as a PCD file, so the demo and
// benchmarks have a full-size camera cloud without a camera.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "stereonav/io/pcd.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav synth --out FILE.pcd [--width PX] [--height PX] [--camera-height M]\n"
    "         [--camera-pitch DEG] [--noise PX] [--holes FRACTION] [--seed N]\n"
    "         [--encoding ascii|binary|binary_compressed] [--json]\n"
    "  Renders the default synthetic room as an organized cloud in the camera optical frame\n"
    "  (1280x720, camera 0.8 m up, pitched 12 deg down by default) and writes it as PCD.\n";

}  // namespace

int cmd_synth(int argc, char** argv) {
  const CliArgs args(argc, argv, 2,
                     {{"help", false}, {"out", true}, {"width", true}, {"height", true}, {"camera-height", true},
                      {"camera-pitch", true}, {"noise", true}, {"holes", true}, {"seed", true}, {"encoding", true},
                      {"json", false}});
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto out = args.str("out");
  if (!out) throw UsageError("--out FILE.pcd is required");
  sim::SyntheticCloudConfig cfg;
  const auto width = static_cast<double>(args.integer_or("width", cfg.camera.width, 1, 8192));
  const auto height = static_cast<double>(args.integer_or("height", cfg.camera.height, 1, 8192));
  // Keep the 1280x720 horizontal field of view at other widths (fx = fy scale with the width).
  const double scale = width / 1280.0;
  cfg.camera.width = static_cast<std::uint32_t>(width);
  cfg.camera.height = static_cast<std::uint32_t>(height);
  cfg.camera.fx = cfg.camera.fy = static_cast<float>(700.0 * scale);
  cfg.camera.cx = static_cast<float>((width - 1.0) / 2.0);
  cfg.camera.cy = static_cast<float>((height - 1.0) / 2.0);
  cfg.extrinsics.height_m = static_cast<float>(args.number_or("camera-height", cfg.extrinsics.height_m, 0.05, 2.5));
  cfg.extrinsics.pitch_rad =
      deg_to_rad(static_cast<float>(args.number_or("camera-pitch", rad_to_deg(cfg.extrinsics.pitch_rad), -60, 80)));
  cfg.disparity_noise_px = static_cast<float>(args.number_or("noise", cfg.disparity_noise_px, 0, 10));
  cfg.hole_fraction = static_cast<float>(args.number_or("holes", cfg.hole_fraction, 0, 1));
  cfg.seed = static_cast<std::uint64_t>(args.integer_or("seed", static_cast<std::int64_t>(cfg.seed), 0,
                                                       std::int64_t{1} << 53));
  const std::string enc = args.str_or("encoding", "binary_compressed");
  io::PcdEncoding encoding;
  if (enc == "ascii") {
    encoding = io::PcdEncoding::kAscii;
  } else if (enc == "binary") {
    encoding = io::PcdEncoding::kBinary;
  } else if (enc == "binary_compressed") {
    encoding = io::PcdEncoding::kBinaryCompressed;
  } else {
    throw UsageError("--encoding must be ascii, binary or binary_compressed, not '" + enc + "'");
  }

  cloud::PointCloud cloud(static_cast<std::size_t>(cfg.camera.width) * cfg.camera.height);
  const sim::SyntheticCloudTruth truth = sim::render_room_cloud(cfg, cloud);
  if (!truth.ok) throw UsageError("the synthetic camera configuration is invalid");
  io::write_pcd(*out, cloud.view(), encoding);

  if (args.has("json")) {
    JsonWriter w;
    w.begin_object();
    w.value("out", *out);
    w.value("width", static_cast<std::uint64_t>(cfg.camera.width));
    w.value("height", static_cast<std::uint64_t>(cfg.camera.height));
    w.value("valid_points", static_cast<std::uint64_t>(truth.valid_points));
    w.value("floor_points", static_cast<std::uint64_t>(truth.floor_points));
    w.value("obstacle_points", static_cast<std::uint64_t>(truth.obstacle_points));
    w.begin_object("floor_optical");
    w.begin_array("normal");
    for (int i = 0; i < 3; ++i) w.value(nullptr, static_cast<double>(truth.floor_optical.n[i]));
    w.end_array();
    w.value("d", static_cast<double>(truth.floor_optical.d));
    w.end_object();
    w.end_object();
    std::printf("%s\n", w.str().c_str());
  } else {
    std::printf("wrote %s: %ux%u, %zu valid points (%zu floor, %zu obstacle); true floor n = (%.4f, %.4f, %.4f), "
                "d = %.4f m\n",
                out->c_str(), cfg.camera.width, cfg.camera.height, truth.valid_points, truth.floor_points,
                truth.obstacle_points, truth.floor_optical.n.x(), truth.floor_optical.n.y(),
                truth.floor_optical.n.z(), truth.floor_optical.d);
  }
  return 0;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("synth", "write a synthetic stereo-camera room cloud as a PCD file", stereonav::app::cmd_synth)
