// The simulated pair camera's cost beside the matchers' on its images: per frame, render_pair with
// the module's sensor model (noise, eyes that differ) and fixed-bm / sgm on the pair, on the
// mixed-texture office (tests/support/sim_office.h) at the size asked for, with the search the sim
// board composes (surfaces down to 0.5 m), the renderer with its worker thread as SimCamera runs it
// (and without). Prints medians and the share of the frame the renderer
// takes. A timing binary, not a test: nothing asserts.
//   bench_sim_camera [--width 640] [--height 480] [--frames 10] [--threads 0]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "bench_timing.h"
#include "sim_office.h"
#include "stereonav/sim/sim_camera.h"
#include "stereonav/stereo/disparity_matcher.h"
#include "stereonav/stereo/rectifier.h"

using namespace stereonav;
using bench::Clock;
using bench::median;

int main(int argc, char** argv) {
  int width = 640, height = 480, frames = 10, threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const int v = std::atoi(argv[i + 1]);
    if (k == "--width") width = v;
    else if (k == "--height") height = v;
    else if (k == "--frames") frames = std::max(1, v);
    else if (k == "--threads") threads = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  const sim::PinholeCamera cam = test::module_camera(static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height));
  sim::StereoRenderer renderer;
  renderer.init(cam);
  renderer.set_sensor(sim::module_sensor());
  renderer.start_worker();  // as SimCamera renders pairs
  const sim::Scene scene = test::mixed_texture_office();
  const Eigen::Isometry3f pose = test::robot_camera_pose();
  cv::Mat left(height, width, CV_8U), right(height, width, CV_8U);
  const int nd = std::clamp(static_cast<int>(std::ceil(cam.fx * cam.baseline_m / 0.5f / 16.f)) * 16, 64, 256);

  stereo::MatcherConfig base;
  base.num_disparities = nd;
  base.uniqueness_ratio = 25;
  base.disp12_max_diff = -1;
  base.threads = threads;
  stereo::MatcherConfig bm_cfg = base, sgm_cfg = base;
  bm_cfg.kind = stereo::MatcherKind::kFixedBm;
  sgm_cfg.kind = stereo::MatcherKind::kSgm;
  stereo::DisparityMatcher bm, sgm;
  bm.init(bm_cfg, width, height);
  sgm.init(sgm_cfg, width, height);

  std::vector<double> t_render, t_bm, t_sgm;
  for (int f = 0; f <= frames; ++f) {  // frame 0: warm-up
    const auto t0 = Clock::now();
    renderer.render_pair(scene, pose, stereo::as_view(left), stereo::as_view(right), static_cast<std::uint64_t>(f));
    const auto t1 = Clock::now();
    bm.compute(left, right);
    const auto t2 = Clock::now();
    sgm.compute(left, right);
    const auto t3 = Clock::now();
    if (f == 0) continue;
    t_render.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    t_bm.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    t_sgm.push_back(std::chrono::duration<double, std::milli>(t3 - t2).count());
  }
  std::vector<double> t_one;  // the same pair without the worker thread
  sim::StereoRenderer single;
  single.init(cam);
  single.set_sensor(sim::module_sensor());
  for (int f = 0; f < frames; ++f) {
    const auto t0 = Clock::now();
    single.render_pair(scene, pose, stereo::as_view(left), stereo::as_view(right), static_cast<std::uint64_t>(f));
    t_one.push_back(bench::ms_since(t0));
  }
  const double r = median(t_render), b = median(t_bm), s = median(t_sgm);
  std::printf("%dx%d, f %.1f px, %d disparities, %d frames, sgm %d threads\n", width, height, static_cast<double>(cam.fx), nd,
              frames, sgm.sgm().threads());
  std::printf("render_pair (both eyes, module sensor): median %.1f ms with the worker thread, %.1f ms without\n", r,
              median(t_one));
  std::printf("fixed-bm: median %.1f ms (renderer %.0f %% of render + match)\n", b, 100.0 * r / (r + b));
  std::printf("sgm:      median %.1f ms (renderer %.0f %% of render + match)\n", s, 100.0 * r / (r + s));
  return 0;
}
