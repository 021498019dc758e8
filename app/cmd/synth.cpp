// `stereonav synth`: writes the synthetic stereo room (board/sim) as a PCD file, so the demo and
// benchmarks have a full-size camera cloud without a camera.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "stereonav/io/pcd.h"
#include "stereonav/io/png.h"
#include "stereonav/sim/synthetic_room.h"
#include "stereonav/stereo/calibration.h"
#include "stereonav/stereo/rectifier.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav synth --out FILE.pcd [--width PX] [--height PX] [--camera-height M]\n"
    "         [--camera-pitch DEG] [--noise PX] [--holes FRACTION] [--seed N]\n"
    "         [--encoding ascii|binary|binary_compressed] [--json]\n"
    "       stereonav synth --out-disparity D.png --out-calib C.yaml [the options above]\n"
    "  Renders the default synthetic room as an organized cloud in the camera optical frame\n"
    "  (1280x720, camera 0.8 m up, pitched 12 deg down by default) and writes it as PCD.\n"
    "  --out-disparity, --out-calib: the same room as a 16-bit PNG disparity (value / 16 pixels,\n"
    "      0 = no depth, as `grab --save` writes) in the rectified camera of the stereo\n"
    "      calibration written beside it (0.12 m baseline, no distortion): the input of\n"
    "      `stereonav process --disparity D.png --calib C.yaml`.\n";

}  // namespace

int cmd_synth(int argc, char** argv) {
  const CliArgs args(argc, argv, 2,
                     {{"help", false}, {"out", true}, {"width", true}, {"height", true}, {"camera-height", true},
                      {"camera-pitch", true}, {"noise", true}, {"holes", true}, {"seed", true}, {"encoding", true},
                      {"json", false}, {"out-disparity", true}, {"out-calib", true}});
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto out = args.str("out");
  const auto out_disparity = args.str("out-disparity"), out_calib = args.str("out-calib");
  if (out_disparity.has_value() != out_calib.has_value()) {
    throw UsageError("--out-disparity and --out-calib go together: a disparity image is read with its calibration");
  }
  if (!out && !out_disparity) throw UsageError("--out FILE.pcd (or --out-disparity D.png --out-calib C.yaml) is required");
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
  sim::SyntheticCloudTruth truth;
  if (out) {
    truth = sim::render_room_cloud(cfg, cloud);
    if (!truth.ok) throw UsageError("the synthetic camera configuration is invalid");
    io::write_pcd(*out, cloud.view(), encoding);
  }
  if (out_disparity) {
    // The calibration of an ideal pair (no distortion, parallel, the right camera B to the right),
    // and the room rendered in its rectified camera, so the disparity reprojects exactly.
    stereo::StereoCalibration calib;
    calib.image_width = static_cast<int>(cfg.camera.width);
    calib.image_height = static_cast<int>(cfg.camera.height);
    calib.K1 = {cfg.camera.fx, 0.0, cfg.camera.cx, 0.0, cfg.camera.fy, cfg.camera.cy, 0.0, 0.0, 1.0};
    calib.K2 = calib.K1;
    calib.D1.assign(5, 0.0);
    calib.D2.assign(5, 0.0);
    calib.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    calib.T = {-static_cast<double>(cfg.camera.baseline_m), 0.0, 0.0};
    stereo::save_calibration(calib, *out_calib);
    stereo::Rectifier rect;
    rect.init(calib);
    const stereo::RectifiedGeometry& g = rect.geometry();
    sim::SyntheticCloudConfig rc = cfg;
    rc.camera.fx = rc.camera.fy = static_cast<float>(g.f_px);
    rc.camera.cx = static_cast<float>(g.cx_px);
    rc.camera.cy = static_cast<float>(g.cy_px);
    rc.camera.baseline_m = static_cast<float>(g.baseline_m);
    truth = sim::render_room_cloud(rc, cloud);
    if (!truth.ok) throw UsageError("the synthetic camera configuration is invalid");
    std::vector<std::uint16_t> disp(cloud.size(), 0);
    const double fb = g.f_px * g.baseline_m;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const double z = cloud.z()[i];
      const double units = std::isfinite(z) && z > 0.0 ? std::round(16.0 * fb / z) : 0.0;
      disp[i] = static_cast<std::uint16_t>(units > 65535.0 ? 65535.0 : units);
    }
    io::write_png16(*out_disparity, calib.image_width, calib.image_height, disp.data());
  }

  if (args.has("json")) {
    JsonWriter w;
    w.begin_object();
    if (out) w.value("out", *out);
    if (out_disparity) {
      w.value("out_disparity", *out_disparity);
      w.value("out_calib", *out_calib);
      w.value("disparity_scale", 16.0);
    }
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
                out ? out->c_str() : (*out_disparity + " and " + *out_calib).c_str(), cfg.camera.width, cfg.camera.height, truth.valid_points, truth.floor_points,
                truth.obstacle_points, truth.floor_optical.n.x(), truth.floor_optical.n.y(),
                truth.floor_optical.n.z(), truth.floor_optical.d);
  }
  return 0;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("synth", "write a synthetic stereo-camera room as a PCD cloud or a disparity PNG with its calibration", stereonav::app::cmd_synth)
