// `stereonav stereo`: one raw stereo pair (PNG) + calibration -> rectify, disparity, reprojection
// (eq. 1-2), with per-stage medians measured inside the process, optionally beside OpenCV StereoBM
// alone on the same pair (the speed criterion of issue 4), and the cloud written as PCD.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_args.h"
#include "cli/command_registry.h"
#include "out/json_writer.h"
#include "out/stage_timing.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "stereonav/io/pcd.h"
#include "stereonav/sim/stereo_renderer.h"
#include "stereonav/stereo/stereo_pipeline.h"

namespace stereonav::app {
namespace {

constexpr const char* kHelp =
    "usage: stereonav stereo (--left L.png --right R.png --calib FILE | --synthetic)\n"
    "         [--matcher bm|sgbm|fixed-bm|sgm] [--sgm-paths 4|5|8] [--threads N]\n"
    "         [--num-disparities N] [--block-size N] [--uniqueness PCT] [--texture-threshold N]\n"
    "         [--speckle-window PX] [--speckle-range PX] [--min-depth M] [--max-depth M]\n"
    "         [--alpha A] [--repeat N] [--stereobm-alone] [--json] [--pcd OUT.pcd]\n"
    "  L.png, R.png: the raw (unrectified) left and right images, read as 8-bit grey, of the\n"
    "      calibration's image size. FILE: OpenCV FileStorage YAML (image_width, image_height,\n"
    "      K1, D1, K2, D2, R, T; T in metres).\n"
    "  --matcher: OpenCV StereoBM (bm, default), OpenCV StereoSGBM 3-way (sgbm), or stereonav's\n"
    "      allocation-free block matcher (fixed-bm: the StereoBM algorithm, left-right check as bm),\n"
    "      or stereonav's allocation-free semi-global matcher (sgm: 5x5 census, --sgm-paths paths,\n"
    "      default 4; 5 = the paths from above and the sides in one pass, no cost volume), P1 10 /\n"
    "      P2 120, --threads worker threads, default the cores; --block-size and\n"
    "      --uniqueness do not apply to it).\n"
    "  --synthetic: instead of files, the 1280x720 demo room rendered by sim::StereoRenderer (an\n"
    "      exactly rectified pair, ideal calibration); adds within_3pct, the share of points\n"
    "      within 3 % of the rendered depth.\n"
    "  Timings are medians over --repeat frames; --stereobm-alone also times OpenCV StereoBM alone\n"
    "  on the same raw pair with the same settings, interleaved with the pipeline's frames.\n"
    "  Heap allocations are counted per frame over frames 2..N (all threads); with --repeat 1\n"
    "      they are not measured (null in JSON).\n"
    "  --pcd: the cloud (organized, left rectified optical frame: x right, y down, z forward,\n"
    "      metres; NaN where there is no depth), binary_compressed.\n";

cv::Mat read_grey(const std::string& path, const char* option) {
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error(std::string("--") + option + ": cannot read an image from " + path);
  if (!m.isContinuous()) m = m.clone();
  return m;
}

}  // namespace

int cmd_stereo(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {
      {"help", false},           {"left", true},           {"right", true},         {"calib", true},
      {"matcher", true},         {"num-disparities", true}, {"block-size", true},   {"uniqueness", true},
      {"texture-threshold", true}, {"speckle-window", true}, {"speckle-range", true}, {"min-depth", true},
      {"max-depth", true},       {"alpha", true},          {"repeat", true},        {"stereobm-alone", false},
      {"json", false},           {"pcd", true},            {"synthetic", false},    {"sgm-paths", true},
      {"threads", true}};
  const CliArgs args(argc, argv, 2, specs);
  if (args.has("help")) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const bool synthetic = args.has("synthetic");
  for (const char* file : {"left", "right", "calib"}) {
    if (synthetic && args.has(file)) throw UsageError(std::string("--") + file + " and --synthetic exclude each other");
    if (!synthetic && !args.has(file)) throw UsageError(std::string("--") + file + " is required");
  }
  stereo::StereoPipelineConfig cfg;
  const std::string matcher = args.str_or("matcher", "bm");
  if (!stereo::parse_matcher(matcher, &cfg.matcher.kind)) {
    throw UsageError("--matcher must be 'bm', 'sgbm', 'fixed-bm' or 'sgm', not '" + matcher + "'");
  }
  cfg.matcher.sgm_paths = static_cast<int>(args.integer_or("sgm-paths", cfg.matcher.sgm_paths, 4, 8));  // 4, 5, 8 (checked by the matcher)
  cfg.matcher.threads = static_cast<int>(args.integer_or("threads", cfg.matcher.threads, 0, 64));
  cfg.matcher.num_disparities = static_cast<int>(args.integer_or("num-disparities", 64, 16, 1024));
  cfg.matcher.block_size = static_cast<int>(args.integer_or("block-size", 0, 0, 255));
  cfg.matcher.uniqueness_ratio = static_cast<int>(args.integer_or("uniqueness", cfg.matcher.uniqueness_ratio, 0, 100));
  cfg.matcher.texture_threshold =
      static_cast<int>(args.integer_or("texture-threshold", cfg.matcher.texture_threshold, 0, 1 << 20));
  cfg.matcher.speckle_window = static_cast<int>(args.integer_or("speckle-window", cfg.matcher.speckle_window, 0, 1 << 20));
  cfg.matcher.speckle_range_px = static_cast<float>(args.number_or("speckle-range", cfg.matcher.speckle_range_px, 0, 1024));
  cfg.min_depth_m = static_cast<float>(args.number_or("min-depth", cfg.min_depth_m, 0, 1e6));
  cfg.max_depth_m = static_cast<float>(args.number_or("max-depth", cfg.max_depth_m, 0, 1e6));
  if (cfg.max_depth_m < cfg.min_depth_m) throw UsageError("--max-depth must not be below --min-depth");
  cfg.rectify_alpha = args.number_or("alpha", 0.0, 0.0, 1.0);
  const std::string bad = stereo::validate(cfg.matcher);
  if (!bad.empty()) throw UsageError("matcher settings: " + bad);
  const auto repeat = static_cast<std::size_t>(args.integer_or("repeat", 1, 1, 100000));
  const bool json = args.has("json");
  const bool bm_alone = args.has("stereobm-alone");

  stereo::StereoCalibration calib;
  cv::Mat left, right;
  std::vector<float> truth_depth;  // --synthetic: rendered depth per left pixel
  if (synthetic) {
    const sim::PinholeCamera cam;
    sim::StereoRenderer renderer;
    renderer.init(cam);
    left.create(static_cast<int>(cam.height), static_cast<int>(cam.width), CV_8U);
    right.create(left.size(), CV_8U);
    truth_depth.resize(left.total());
    renderer.render_pair(sim::stereo_demo_room(), sim::stereo_demo_pose(), stereo::as_view(left),
                         stereo::as_view(right));
    renderer.render_depth(sim::stereo_demo_room(), sim::stereo_demo_pose(), truth_depth.data());
    calib.image_width = left.cols;
    calib.image_height = left.rows;
    calib.K1 = {cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1};
    calib.K2 = calib.K1;
    calib.D1 = {0, 0, 0, 0, 0};
    calib.D2 = calib.D1;
    calib.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    calib.T = {-static_cast<double>(cam.baseline_m), 0, 0};
  } else {
    calib = stereo::load_calibration(*args.str("calib"));
    left = read_grey(*args.str("left"), "left");
    right = read_grey(*args.str("right"), "right");
  }
  for (const cv::Mat* m : {&left, &right}) {
    if (m->cols != calib.image_width || m->rows != calib.image_height) {
      throw std::runtime_error("image size " + std::to_string(m->cols) + "x" + std::to_string(m->rows) +
                               " differs from the calibration's " + std::to_string(calib.image_width) + "x" +
                               std::to_string(calib.image_height));
    }
  }

  hal::SteadyClock clock;
  stereo::StereoPipeline pipeline;
  pipeline.init(calib, cfg, &clock);
  cloud::PointCloud cloud(pipeline.points_capacity());
  cv::Mat left_in = left, right_in = right;
  const hal::ImageView lv = stereo::as_view(left_in), rv = stereo::as_view(right_in);

  // OpenCV StereoBM alone, configured like the pipeline's BM, on the same raw pair.
  stereo::MatcherConfig bm_cfg = cfg.matcher;
  bm_cfg.kind = stereo::MatcherKind::kBm;
  bm_cfg.block_size = cfg.matcher.kind == stereo::MatcherKind::kSgbm3Way ? 0 : cfg.matcher.block_size;
  stereo::DisparityMatcher bm;
  if (bm_alone) bm.init(bm_cfg, left.cols, left.rows);

  std::vector<std::int64_t> rect_ns, disp_ns, repr_ns, total_ns, bm_ns;
  for (auto* v : {&rect_ns, &disp_ns, &repr_ns, &total_ns, &bm_ns}) v->reserve(repeat);
  std::uint64_t allocations_after_first = 0;
  Status status = Status::kOk;
  for (std::size_t i = 0; i < repeat; ++i) {
    stereo::StereoTimings t;
    hal::alloc_guard::ProcessScope guard;  // OpenCV works on its own threads too
    status = pipeline.process(lv, rv, cloud, &t);
    if (i > 0) allocations_after_first += guard.allocations();
    if (status != Status::kOk) break;
    rect_ns.push_back(t.rectify_ns);
    disp_ns.push_back(t.disparity_ns);
    repr_ns.push_back(t.reproject_ns);
    total_ns.push_back(t.total_ns);
    if (bm_alone) {
      const std::int64_t b0 = clock.now_ns();
      bm.compute(left, right);
      bm_ns.push_back(clock.now_ns() - b0);
    }
  }
  if (status != Status::kOk) throw std::runtime_error(std::string("stereo pipeline: ") + to_string(status));

  if (const auto pcd = args.str("pcd")) io::write_pcd(*pcd, cloud.view(), io::PcdEncoding::kBinaryCompressed);

  const std::size_t points = pipeline.last_stats().valid_points;
  const double valid_fraction = static_cast<double>(points) / static_cast<double>(cloud.size());
  double within_3pct = 0.0;
  if (synthetic && points > 0) {
    std::size_t good = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const float z = cloud.z()[i], t = truth_depth[i];
      good += std::isfinite(z) && std::isfinite(t) && std::fabs(z - t) <= 0.03f * t ? 1 : 0;
    }
    within_3pct = static_cast<double>(good) / static_cast<double>(points);
  }
  // Counted over frames 2..N only (the first may warm up): with one frame nothing was measured.
  const bool allocations_measured = repeat > 1;
  const double per_frame_allocations =
      allocations_measured ? static_cast<double>(allocations_after_first) / static_cast<double>(repeat - 1) : 0.0;
  if (!json) {
    std::printf("%dx%d, matcher %s: %zu points (%.1f %% of pixels)\n", left.cols, left.rows, matcher.c_str(), points,
                100.0 * valid_fraction);
    if (synthetic) std::printf("within 3 %% of the rendered depth: %.2f %% of the points\n", 100.0 * within_3pct);
    std::printf("median ms over %zu: rectify %.3f, disparity %.3f, reproject %.3f, total %.3f\n", repeat,
                median_ms(rect_ns), median_ms(disp_ns), median_ms(repr_ns), median_ms(total_ns));
    if (bm_alone) {
      std::printf("OpenCV StereoBM alone: %.3f ms (total / StereoBM alone = %.3f)\n", median_ms(bm_ns),
                  median_ms(total_ns) / median_ms(bm_ns));
    }
    if (allocations_measured) {
      std::printf("heap allocations per frame after the first: %g\n", per_frame_allocations);
    } else {
      std::printf("heap allocations per frame after the first: not measured (--repeat 1)\n");
    }
    return 0;
  }
  JsonWriter w;
  w.begin_object();
  w.value("points", static_cast<std::uint64_t>(points));
  w.value("width", static_cast<std::uint64_t>(left.cols));
  w.value("height", static_cast<std::uint64_t>(left.rows));
  w.value("matcher", std::string(to_string(cfg.matcher.kind)));
  w.value("num_disparities", static_cast<std::int64_t>(cfg.matcher.num_disparities));
  w.value("block_size", static_cast<std::int64_t>(cfg.matcher.effective_block_size()));
  if (cfg.matcher.kind == stereo::MatcherKind::kSgm) {
    const stereo::SgmMatcher& sgm = pipeline.matcher().sgm();
    w.begin_object("sgm");
    w.value("census", std::string(sgm.config().census == stereo::SgmCensus::k5x5 ? "5x5" : "cs9x7"));
    w.value("paths", static_cast<std::int64_t>(sgm.config().paths));
    w.value("p1", static_cast<std::int64_t>(sgm.config().p1));
    w.value("p2", static_cast<std::int64_t>(sgm.config().p2));
    w.value("p2_gradient_k", static_cast<std::int64_t>(sgm.config().p2_gradient_k));
    w.value("uniqueness_ratio", static_cast<std::int64_t>(sgm.config().uniqueness_ratio));
    w.value("disp12_max_diff", static_cast<std::int64_t>(sgm.config().disp12_max_diff));
    w.value("threads", static_cast<std::int64_t>(sgm.threads()));
    w.value("simd", std::string(stereo::to_string(sgm.simd())));
    w.value("memory_bytes", static_cast<std::uint64_t>(
                                stereo::SgmMatcher::memory_bytes(sgm.config(), left.cols, left.rows)));
    w.end_object();
  }
  w.value("valid_fraction", valid_fraction);
  if (synthetic) w.value("within_3pct", within_3pct);
  w.begin_object("rectified");
  w.value("f_px", pipeline.geometry().f_px);
  w.value("cx_px", pipeline.geometry().cx_px);
  w.value("cy_px", pipeline.geometry().cy_px);
  w.value("baseline_m", pipeline.geometry().baseline_m);
  w.end_object();
  w.begin_object("timings_ms");
  w.value("rectify", median_ms(rect_ns));
  w.value("disparity", median_ms(disp_ns));
  w.value("reproject", median_ms(repr_ns));
  w.value("total", median_ms(total_ns));
  w.end_object();
  w.begin_object("stages_ms");  // the same stages as p50 / p99 / max
  write_spread_ms(w, "rectify", rect_ns);
  write_spread_ms(w, "disparity", disp_ns);
  write_spread_ms(w, "reproject", repr_ns);
  write_spread_ms(w, "total", total_ns);
  w.end_object();
  if (bm_alone) {
    w.value("stereobm_alone_ms", median_ms(bm_ns));
    w.value("total_over_stereobm", median_ms(total_ns) / median_ms(bm_ns));
  }
  // Heap allocations per frame after the first, all threads (OpenCV's matchers allocate inside
  // compute(): docs/stereo.md).
  if (allocations_measured) {
    w.value("heap_allocations_per_frame", per_frame_allocations);
  } else {
    w.null("heap_allocations_per_frame");
  }
  w.value("repeat", static_cast<std::uint64_t>(repeat));
  w.end_object();
  std::printf("%s\n", w.str().c_str());
  return 0;
}

}  // namespace stereonav::app

STEREONAV_COMMAND("stereo", "a raw stereo pair + calibration -> rectified disparity -> point cloud (PCD), with timings",
                  stereonav::app::cmd_stereo)
