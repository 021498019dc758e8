// `stereonav process`: the core pipeline on a PCD file, with per-stage timings measured inside
// the process and the heap allocations counted after the first frame (not measured with one).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "out/stage_timing.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "stereonav/io/pcd.h"
#include "stereonav/io/png.h"
#include "stereonav/stereo/calibration.h"
#include "stereonav/stereo/rectifier.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav process --pcd FILE [--frame optical|robot] [--camera-height M]\n"
    "       stereonav process --disparity D.png --calib C.yaml [--disparity-scale S] [--two-step] ...\n"
    "         [--camera-pitch DEG] [--camera-roll DEG] [--camera-yaw DEG] [--ceiling M]\n"
    "         [--floor-tolerance M] [--voxel M] [--max-voxels N] [--max-floor-tilt DEG]\n"
    "         [--distance-threshold M] [--min-obstacle-height M] [--min-range M] [--max-range M]\n"
    "         [--seed N] [--min-floor-fraction F] [--max-floor-offset M] [--unfused] [--repeat N]\n"
    "         [--abort-on-allocation] [--allow-degraded] [--out-pcd FILE] [--json]\n"
    "  --frame optical (default): points in the camera optical frame (x right, y down, z forward),\n"
    "      converted to the robot frame with the camera extrinsics; without --camera-height no\n"
    "      passthrough is applied.\n"
    "  --frame robot: points already in the robot frame (x forward, y left, z up, floor at z = 0).\n"
    "  The floor is printed as n.p + d = 0 in the input file's own frame, n pointing up.\n"
    "  --disparity D.png: a rectified disparity image (8- or 16-bit gray PNG, value / S pixels,\n"
    "      0 = no match; S = --disparity-scale, default 16: what `grab --save` and OpenCV write)\n"
    "      in the rectified left camera of --calib C.yaml (a stereo calibration, docs/calibration.md),\n"
    "      through the fused disparity -> voxel pass (no intermediate cloud); the camera options as\n"
    "      for --frame optical. --two-step: reproject into a cloud first, then the cloud core (the\n"
    "      same voxels; timed as stage `cloud` + the rest, for comparison).\n"
    "  --abort-on-allocation: abort the process on any heap allocation in frames after the first\n"
    "      (the firmware policy; heap_allocations counts them otherwise; null with --repeat 1).\n"
    "  --max-floor-offset M: a floor farther than M from z = 0 in the robot frame is rejected\n"
    "      (default 0.15 with --camera-height or --frame robot; unchecked otherwise).\n"
    "  --out-pcd FILE: the processed cloud (the voxels, robot frame) with a `label` field per point:\n"
    "      1 floor, 2 obstacle, 0 other (neither: below the obstacle height or above the ceiling);\n"
    "      pcl_viewer colours it by label. Binary PCD, PCL's pcl::PointXYZL layout.\n"
    "  Exit 4 when the frame is degraded (capacity_exceeded), unless --allow-degraded.\n";

// Exit code of a run whose last frame was degraded (docs/cli.md): the output is printed, but a
// script must not take a partial result for a good one.
constexpr int kExitDegraded = 4;

// The option that sets each validated config field, and the rule it broke, for error messages.
std::string explain(const ConfigError& e) {
  struct Rule {
    const char* section;
    const char* field;
    const char* message;
  };
  static const Rule kRules[] = {
      {"filter", "min_range_m", "--min-range must be >= 0 m"},
      {"filter", "max_range_m", "--max-range must exceed --min-range and be below 1e6 m"},
      {"filter", "ceiling_m", "--ceiling must be in (0, 1000) m"},
      {"filter", "floor_tolerance_m", "--floor-tolerance must be in [0, 1000) m"},
      {"voxel", "leaf_m", "--voxel must be in [0.0001, 100] m"},
      {"voxel", "max_voxels", "--max-voxels must be in [1, 67108864]"},
      {"ransac", "distance_threshold_m", "--distance-threshold must be in (0, 10) m"},
      {"ransac", "max_tilt_rad", "--max-floor-tilt must be in [0, 90) degrees"},
      {"ransac", "min_inlier_fraction", "--min-floor-fraction must be in [0, 1)"},
      {"ransac", "max_floor_offset_m", "--max-floor-offset must be above 0 m"},
      {"obstacle", "min_obstacle_height_m", "--min-obstacle-height must be in [0, 10) m"},
      {"obstacle", "ceiling_m", "--ceiling must exceed --min-obstacle-height"}};
  for (const Rule& r : kRules) {
    if (std::string(e.section) == r.section && std::string(e.field) == r.field) return r.message;
  }
  return std::string("configuration field ") + e.section + "." + e.field + " is out of range";
}

// The voxels with their class: the split keeps the voxels' order in its floor and obstacle
// outputs, so one merge walk labels each voxel exactly (every voxel is in one of them, or neither).
void write_labeled_cloud(const std::string& path, const pipeline::CoreFrame& f) {
  const cloud::CloudView v = f.voxels.view(), fl = f.floor_points.view(), ob = f.obstacle_points.view();
  std::vector<std::uint32_t> labels(v.size, 0u);
  std::size_t a = 0, b = 0;
  for (std::size_t i = 0; i < v.size; ++i) {
    auto same = [&](cloud::CloudView c, std::size_t k) {
      return k < c.size && c.x[k] == v.x[i] && c.y[k] == v.y[i] && c.z[k] == v.z[i];
    };
    if (same(fl, a)) {
      labels[i] = 1;
      ++a;
    } else if (same(ob, b)) {
      labels[i] = 2;
      ++b;
    }
  }
  io::write_labeled_pcd(path, v, labels.data(), io::PcdEncoding::kBinary);
}

// A disparity PNG with the rectified camera of its calibration.
struct DisparityInput {
  io::GrayImage16 image;
  filter::DisparityImage view;
  cloud::ReprojectParams reproject;
};

DisparityInput load_disparity(const std::string& png, const std::string& calib_path, double scale) {
  DisparityInput in;
  const stereo::StereoCalibration calib = stereo::load_calibration(calib_path);
  stereo::Rectifier rect;
  rect.init(calib);
  const stereo::RectifiedGeometry& g = rect.geometry();
  in.image = io::read_png_gray16(png);
  if (in.image.width != g.width || in.image.height != g.height) {
    throw std::runtime_error(png + " is " + std::to_string(in.image.width) + "x" + std::to_string(in.image.height) +
                     " but " + calib_path + " calibrates " + std::to_string(g.width) + "x" + std::to_string(g.height) +
                     " images: a disparity image must be in the rectified geometry of its calibration");
  }
  in.reproject.f_px = static_cast<float>(g.f_px);
  in.reproject.cx_px = static_cast<float>(g.cx_px);
  in.reproject.cy_px = static_cast<float>(g.cy_px);
  in.reproject.baseline_m = static_cast<float>(g.baseline_m);
  in.view.data = in.image.pixels.data();
  in.view.type = filter::DisparityType::kUint16;
  in.view.stride = static_cast<std::size_t>(in.image.width);
  in.view.width = static_cast<std::uint32_t>(in.image.width);
  in.view.height = static_cast<std::uint32_t>(in.image.height);
  in.view.scale = static_cast<float>(scale);
  return in;
}

}  // namespace

int cmd_process(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {
      {"help", false}, {"pcd", true}, {"frame", true}, {"camera-height", true}, {"camera-pitch", true},
      {"camera-roll", true}, {"camera-yaw", true}, {"ceiling", true}, {"floor-tolerance", true},
      {"voxel", true}, {"max-voxels", true}, {"max-floor-tilt", true}, {"distance-threshold", true},
      {"min-obstacle-height", true}, {"min-range", true}, {"max-range", true}, {"seed", true},
      {"min-floor-fraction", true}, {"max-floor-offset", true}, {"unfused", false}, {"repeat", true},
      {"abort-on-allocation", false}, {"allow-degraded", false}, {"out-pcd", true}, {"json", false},
      {"disparity", true}, {"calib", true}, {"disparity-scale", true}, {"two-step", false}};
  const CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const auto disparity_path = args.str("disparity");
  const auto path = disparity_path ? disparity_path : args.str("pcd");
  if (!path) throw UsageError("--pcd FILE or --disparity FILE is required");
  if (disparity_path) {
    if (args.has("pcd")) throw UsageError("--pcd and --disparity are two inputs: give one");
    if (args.has("frame")) throw UsageError("--frame applies to --pcd only (a disparity image is in the optical frame)");
    if (!args.has("calib")) throw UsageError("--disparity needs --calib C.yaml (the stereo calibration it was matched in)");
    if (args.has("unfused")) throw UsageError("--unfused applies to --pcd only (--two-step compares the disparity paths)");
  } else {
    for (const char* opt : {"calib", "disparity-scale", "two-step"}) {
      if (args.has(opt)) throw UsageError(std::string("--") + opt + " applies to --disparity only");
    }
  }
  const std::string frame = args.str_or("frame", "optical");
  if (frame != "optical" && frame != "robot") throw UsageError("--frame must be 'optical' or 'robot', not '" + frame + "'");
  const bool optical = frame == "optical";
  if (!optical) {
    for (const char* opt : {"camera-height", "camera-pitch", "camera-roll", "camera-yaw"}) {
      if (args.has(opt)) throw UsageError(std::string("--") + opt + " applies to --frame optical only");
    }
  }

  pipeline::CoreConfig cfg;
  const auto height = args.number("camera-height", 0.0, 100.0);
  cloud::Extrinsics ext;
  ext.height_m = static_cast<float>(height.value_or(0.0));
  ext.pitch_rad = deg_to_rad(static_cast<float>(args.number_or("camera-pitch", 0.0, -90.0, 90.0)));
  ext.roll_rad = deg_to_rad(static_cast<float>(args.number_or("camera-roll", 0.0, -90.0, 90.0)));
  ext.yaw_rad = deg_to_rad(static_cast<float>(args.number_or("camera-yaw", 0.0, -180.0, 180.0)));
  // The floor height is known when the camera height is given, or when points are in the robot frame.
  cfg.filter.passthrough = !optical || height.has_value();
  cfg.filter.ceiling_m = static_cast<float>(args.number_or("ceiling", cfg.filter.ceiling_m, 0.0, 1000.0));
  cfg.obstacle.ceiling_m = cfg.filter.ceiling_m;
  cfg.filter.floor_tolerance_m =
      static_cast<float>(args.number_or("floor-tolerance", cfg.filter.floor_tolerance_m, 0.0, 1000.0));
  cfg.filter.min_range_m = static_cast<float>(args.number_or("min-range", cfg.filter.min_range_m, 0.0, 1e6));
  cfg.filter.max_range_m = static_cast<float>(args.number_or("max-range", cfg.filter.max_range_m, 0.0, 1e6));
  cfg.voxel.leaf_m = static_cast<float>(args.number_or("voxel", cfg.voxel.leaf_m, 0.0, 100.0));
  cfg.voxel.max_voxels = static_cast<std::uint32_t>(args.integer_or("max-voxels", cfg.voxel.max_voxels, 1, 1 << 26));
  cfg.ransac.max_tilt_rad =
      deg_to_rad(static_cast<float>(args.number_or("max-floor-tilt", rad_to_deg(cfg.ransac.max_tilt_rad), 0.0, 89.9)));
  cfg.ransac.distance_threshold_m =
      static_cast<float>(args.number_or("distance-threshold", cfg.ransac.distance_threshold_m, 0.0, 10.0));
  // The floor's height is checked against the extrinsics only where they give it (the robot frame
  // puts the floor at z = 0); without --camera-height the optical cloud's floor is at an unknown z.
  const bool height_known = !optical || height.has_value();
  if (!height_known && args.has("max-floor-offset")) {
    throw UsageError("--max-floor-offset needs --camera-height (or --frame robot): without it the floor height is unknown");
  }
  cfg.ransac.max_floor_offset_m =
      height_known ? static_cast<float>(args.number_or("max-floor-offset", cfg.ransac.max_floor_offset_m, 0.0, 1000.0))
                   : std::numeric_limits<float>::infinity();
  cfg.ransac.min_inlier_fraction =
      static_cast<float>(args.number_or("min-floor-fraction", cfg.ransac.min_inlier_fraction, 0.0, 1.0));
  cfg.ransac.seed = static_cast<std::uint64_t>(
      args.integer_or("seed", static_cast<std::int64_t>(cfg.ransac.seed), 0, std::int64_t{1} << 53));
  cfg.obstacle.min_obstacle_height_m =
      static_cast<float>(args.number_or("min-obstacle-height", cfg.obstacle.min_obstacle_height_m, 0.0, 10.0));
  const auto repeat = static_cast<std::size_t>(args.integer_or("repeat", 1, 1, 1000000));
  const bool json = args.has("json");
  const bool allow_degraded = args.has("allow-degraded");

  cloud::PointCloud cloud;
  DisparityInput disp;
  io::PcdInfo info;
  if (disparity_path) {
    disp = load_disparity(*disparity_path, *args.str("calib"), args.number_or("disparity-scale", 16.0, 1e-6, 1e6));
    info.width = static_cast<std::uint32_t>(disp.image.width);
    info.height = static_cast<std::uint32_t>(disp.image.height);
    cloud.reserve_at_init(disp.image.pixels.size());  // --two-step's cloud
  } else {
    info = io::read_pcd(*path, cloud);
  }
  const bool two_step = args.has("two-step");
  cfg.fuse_filter_voxel = !args.has("unfused");
  cfg.max_input_points = std::max<std::size_t>(cloud.size(), 1);
  if (const ConfigError bad = validate(cfg)) throw UsageError(explain(bad));

  const cloud::RigidTransform to_robot = optical ? cloud::optical_to_robot(ext) : cloud::RigidTransform{};
  pipeline::CorePipeline pipeline(cfg);
  hal::SteadyClock clock;
  ClockStageTimer timer(clock);
  std::array<std::vector<std::int64_t>, ClockStageTimer::kStages> stage_ns;
  std::vector<std::int64_t> total_ns, cloud_ns;
  for (auto& v : stage_ns) v.reserve(repeat);
  total_ns.reserve(repeat);
  cloud_ns.reserve(repeat);
  cloud::ReprojectStats reprojected;

  Status status = Status::kOk;
  std::uint64_t allocations_after_first = 0;
  const bool abort_on_allocation = args.has("abort-on-allocation");
  for (std::size_t i = 0; i < repeat; ++i) {
    hal::alloc_guard::Scope guard;
    timer.reset();
    // The first frame may warm anything up; from the second on, the loop must not allocate.
    hal::alloc_guard::set_abort_on_allocation(abort_on_allocation && i > 0);
    std::int64_t total = 0;
    if (!disparity_path) {
      status = pipeline.process(cloud.view(), to_robot, &timer);
    } else if (two_step) {
      const std::int64_t t0 = clock.now_ns();
      status = cloud::reproject_disparity(disp.image.pixels.data(), disp.view.stride, disp.view.width,
                                          disp.view.height, disp.view.scale, disp.reproject, cloud, &reprojected);
      const std::int64_t t1 = clock.now_ns();
      cloud_ns.push_back(t1 - t0);
      total += t1 - t0;
      if (status == Status::kOk) status = pipeline.process(cloud.view(), to_robot, &timer);
    } else {
      status = pipeline.process_disparity(disp.view, disp.reproject, to_robot, &timer, &reprojected);
    }
    hal::alloc_guard::set_abort_on_allocation(false);
    if (i > 0) allocations_after_first += guard.allocations();
    for (std::size_t s = 0; s < ClockStageTimer::kStages; ++s) {
      const std::int64_t ns = timer.ns(static_cast<pipeline::Stage>(s));
      stage_ns[s].push_back(ns);
      total += ns;
    }
    total_ns.push_back(total);
  }
  // The config was validated above and the PCD reader caps the size, so this means a frame over
  // the pipeline's point limit.
  if (status == Status::kInvalidArgument) {
    throw std::runtime_error(std::string(disparity_path ? "the image has more pixels" : "the cloud has more points") +
                             " than one frame may hold (" +
                             std::to_string(filter::VoxelGrid::kMaxFramePoints) + ")");
  }

  const pipeline::CoreFrame& f = pipeline.frame();
  // Allocations are counted in frames 2..N only: with one frame nothing was measured.
  const bool allocations_measured = repeat > 1;
  const int exit_code = (f.degraded || status == Status::kCapacityExceeded) && !allow_degraded ? kExitDegraded : 0;
  auto report_degraded = [&] {
    if (exit_code == kExitDegraded) {
      std::fprintf(stderr,
                   "stereonav process: degraded frame (%s): the voxel table overflowed or points fell outside its key "
                   "range, results are partial; exit %d (--allow-degraded accepts it)\n",
                   to_string(status), kExitDegraded);
    }
  };
  if (const auto out_pcd = args.str("out-pcd")) write_labeled_cloud(*out_pcd, f);
  const cloud::Plane floor_in_file = cloud::transform_plane(f.floor.plane, to_robot.inverse());
  auto ms = [&](pipeline::Stage s) { return median_ms(stage_ns[static_cast<std::size_t>(s)]); };

  if (!json) {
    std::printf("%s: %llu %s (%ux%u), %llu valid, %llu kept, %u voxels%s\n", path->c_str(),
                static_cast<unsigned long long>(f.filter.points_in), disparity_path ? "pixels" : "points", info.width,
                info.height, static_cast<unsigned long long>(f.filter.points_valid),
                static_cast<unsigned long long>(f.filter.points_kept), f.voxel.voxels,
                f.degraded ? " (DEGRADED: voxel capacity exceeded)" : "");
    if (f.floor.found) {
      std::printf("floor: n = (%.4f, %.4f, %.4f), d = %.4f m, %u inliers\n", floor_in_file.n.x(),
                  floor_in_file.n.y(), floor_in_file.n.z(), floor_in_file.d, f.floor.inliers);
    } else {
      std::printf("floor: none found\n");
    }
    std::printf("obstacle voxels: %u, floor voxels: %u\n", f.split.obstacle_points, f.split.floor_points);
    const std::string allocations = allocations_measured ? std::to_string(allocations_after_first)
                                                         : std::string("not measured (--repeat 1)");
    std::printf("median ms over %zu: filter %.3f, voxel %.3f, ransac %.3f, total %.3f; heap allocations after the "
                "first frame: %s\n",
                repeat, ms(pipeline::Stage::kFilter), ms(pipeline::Stage::kVoxel), ms(pipeline::Stage::kRansac), median_ms(total_ns),
                allocations.c_str());
    report_degraded();
    return exit_code;
  }

  JsonWriter w;
  w.begin_object();
  w.value("points_in", static_cast<std::uint64_t>(f.filter.points_in));
  w.value("points_valid", static_cast<std::uint64_t>(f.filter.points_valid));
  w.value("points_kept", static_cast<std::uint64_t>(f.filter.points_kept));
  w.value("voxels", static_cast<std::uint64_t>(f.voxel.voxels));
  w.begin_object("floor");
  w.value("found", f.floor.found);
  if (f.floor.found) {
    w.begin_array("normal");
    w.value(nullptr, static_cast<double>(floor_in_file.n.x()));
    w.value(nullptr, static_cast<double>(floor_in_file.n.y()));
    w.value(nullptr, static_cast<double>(floor_in_file.n.z()));
    w.end_array();
    w.value("d", static_cast<double>(floor_in_file.d));
  } else {
    w.null("normal");
    w.null("d");
  }
  w.value("inliers", static_cast<std::uint64_t>(f.floor.inliers));
  w.value("hypotheses", static_cast<std::uint64_t>(f.floor.hypotheses));
  w.value("candidate_inliers", static_cast<std::uint64_t>(f.floor.candidate_inliers));
  w.value("rejected", to_string(f.floor.rejected));
  w.end_object();
  w.value("obstacle_points", static_cast<std::uint64_t>(f.split.obstacle_points));
  w.value("floor_points", static_cast<std::uint64_t>(f.split.floor_points));
  w.begin_object("timings_ms");
  w.value("filter", ms(pipeline::Stage::kFilter));
  w.value("voxel", ms(pipeline::Stage::kVoxel));
  w.value("ransac", ms(pipeline::Stage::kRansac));
  w.value("split", ms(pipeline::Stage::kSplit));
  if (!cloud_ns.empty()) w.value("cloud", median_ms(cloud_ns));
  w.value("total", median_ms(total_ns));
  w.end_object();
  // The same stages as p50 / p99 / max (timings_ms above keeps its medians, for existing scripts).
  w.begin_object("stages_ms");
  for (const pipeline::Stage st : {pipeline::Stage::kFilter, pipeline::Stage::kVoxel, pipeline::Stage::kRansac,
                                   pipeline::Stage::kSplit}) {
    write_spread_ms(w, to_string(st), stage_ns[static_cast<std::size_t>(st)]);
  }
  if (!cloud_ns.empty()) write_spread_ms(w, "cloud", cloud_ns);
  write_spread_ms(w, "total", total_ns);
  w.end_object();
  if (disparity_path) {
    w.value("input", "disparity");
    w.value("disparity_scale", static_cast<double>(disp.view.scale));
    w.value("disparity_bit_depth", static_cast<std::uint64_t>(disp.image.bit_depth));
    w.value("valid_disparities", static_cast<std::uint64_t>(reprojected.valid_points));
    w.value("two_step", two_step);
    w.begin_object("rectified");
    w.value("f_px", static_cast<double>(disp.reproject.f_px));
    w.value("cx_px", static_cast<double>(disp.reproject.cx_px));
    w.value("cy_px", static_cast<double>(disp.reproject.cy_px));
    w.value("baseline_m", static_cast<double>(disp.reproject.baseline_m));
    w.end_object();
  } else {
    w.value("input", "pcd");
  }
  if (allocations_measured) {
    w.value("heap_allocations", allocations_after_first);
  } else {
    w.null("heap_allocations");
  }
  w.value("degraded", f.degraded);
  w.value("voxel_overflow_points", f.voxel.overflow_points + f.voxel.out_of_range_points);
  w.value("fused", cfg.fuse_filter_voxel);
  w.value("frame", frame);
  w.value("repeat", static_cast<std::uint64_t>(repeat));
  w.value("status", std::string(to_string(status)));
  w.end_object();
  std::printf("%s\n", w.str().c_str());
  report_degraded();
  return exit_code;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("process", "run the point-cloud core (filter, voxel grid, RANSAC floor, obstacles) on a PCD file or a disparity image", stereonav::app::cmd_process)
