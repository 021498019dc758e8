// The disparity stage of stereonav's semi-global matcher beside OpenCV StereoSGBM MODE_SGBM_3WAY
// (block 5, P1 200, P2 800: the `sgbm` matcher) on the same rectified pair, interleaved frame by
// frame in one process (issue 17's speed criterion: sgm <= 0.7 x SGBM at 1280x720, 128 disparities).
// The pair is the synthetic room rendered by sim::StereoRenderer at the size asked for; OpenCV uses
// its default threads, sgm its `threads` (default: the cores). Prints medians, the ratio, and the
// heap allocations per frame of each (all threads). A timing binary, not a test: nothing asserts.
//   bench_sgm_vs_sgbm [--width 1280] [--height 720] [--disparities 128] [--frames 10] [--paths 4]
//                     [--threads 0] [--simd auto|scalar|sse2|avx2|avx512|neon] [--opencv-threads N]
// Besides wall-clock medians it prints each matcher's CPU time on the calling thread
// (CLOCK_THREAD_CPUTIME_ID): with --threads 1 --opencv-threads 1 that is all of each one's work,
// a comparison that other load on the machine does not distort (preemption is not counted).
// Last, the speckle filter alone (stereo::SpeckleFilter, which sgm's time includes) beside
// cv::filterSpeckles on sgm's unfiltered output, interleaved, and whether the two images agree.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <time.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/stereo_renderer.h"
#include "stereonav/stereo/disparity_matcher.h"
#include "stereonav/stereo/rectifier.h"
#include "stereonav/stereo/speckle_filter.h"

namespace {

using namespace stereonav;
using Clock = std::chrono::steady_clock;

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int width = 1280, height = 720, nd = 128, frames = 10, paths = 4, threads = 0, cv_threads = -1;
  stereo::SgmSimd simd = stereo::SgmSimd::kAuto;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--width") width = std::atoi(v);
    else if (k == "--height") height = std::atoi(v);
    else if (k == "--disparities") nd = std::atoi(v);
    else if (k == "--frames") frames = std::max(1, std::atoi(v));
    else if (k == "--paths") paths = std::atoi(v);
    else if (k == "--threads") threads = std::atoi(v);
    else if (k == "--opencv-threads") cv_threads = std::atoi(v);
    else if (k == "--simd") {
      for (stereo::SgmSimd s : {stereo::SgmSimd::kAuto, stereo::SgmSimd::kScalar, stereo::SgmSimd::kSse2,
                                stereo::SgmSimd::kAvx2, stereo::SgmSimd::kAvx512, stereo::SgmSimd::kNeon}) {
        if (std::strcmp(v, stereo::to_string(s)) == 0) simd = s;
      }
    } else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (cv_threads >= 0) cv::setNumThreads(cv_threads);
  sim::PinholeCamera cam;  // the 1280x720 rig's field of view, scaled to the size asked for
  const float scale = static_cast<float>(width) / static_cast<float>(cam.width);
  cam.width = static_cast<std::uint32_t>(width);
  cam.height = static_cast<std::uint32_t>(height);
  cam.fx *= scale;
  cam.fy *= scale;
  cam.cx = (width - 1) / 2.f;
  cam.cy = (height - 1) / 2.f;
  sim::StereoRenderer renderer;
  renderer.init(cam);
  cv::Mat left(height, width, CV_8U), right(height, width, CV_8U);
  renderer.render_pair(sim::stereo_demo_room(), sim::stereo_demo_pose(), stereo::as_view(left), stereo::as_view(right));

  stereo::MatcherConfig sgm_cfg;
  sgm_cfg.kind = stereo::MatcherKind::kSgm;
  sgm_cfg.num_disparities = nd;
  sgm_cfg.sgm_paths = paths;
  sgm_cfg.threads = threads;
  sgm_cfg.sgm_simd = simd;
  stereo::MatcherConfig sgbm_cfg;
  sgbm_cfg.kind = stereo::MatcherKind::kSgbm3Way;
  sgbm_cfg.num_disparities = nd;
  stereo::DisparityMatcher sgm, sgbm;
  sgm.init(sgm_cfg, width, height);
  sgbm.init(sgbm_cfg, width, height);
  // Heap allocations of sgm alone over its first frames (OpenCV's pool threads, once SGBM has run,
  // may still allocate after its compute() returned and would be counted in sgm's frames below).
  std::uint64_t a_sgm_alone = 0;
  {
    stereonav::hal::alloc_guard::ProcessScope guard;
    for (int f = 0; f < 3; ++f) sgm.compute(left, right);  // also the warm-up (page faults of the volume)
    a_sgm_alone = guard.allocations();
  }
  sgbm.compute(left, right);

  std::vector<double> t_sgm, t_sgbm, c_sgm, c_sgbm;
  std::uint64_t a_sgm = 0, a_sgbm = 0;
  for (int f = 0; f < frames; ++f) {
    {
      stereonav::hal::alloc_guard::ProcessScope guard;
      const double c0 = thread_cpu_ms();
      const auto t0 = Clock::now();
      sgm.compute(left, right);
      t_sgm.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      c_sgm.push_back(thread_cpu_ms() - c0);
      a_sgm += guard.allocations();
    }
    {
      stereonav::hal::alloc_guard::ProcessScope guard;
      const double c0 = thread_cpu_ms();
      const auto t0 = Clock::now();
      sgbm.compute(left, right);
      t_sgbm.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      c_sgbm.push_back(thread_cpu_ms() - c0);
      a_sgbm += guard.allocations();
    }
  }
  const double ms_sgm = median(t_sgm), ms_sgbm = median(t_sgbm);
  const stereo::SgmMatcher& m = sgm.sgm();
  std::printf("%dx%d, %d disparities, %d frames; sgm: %d paths, %d threads, %s kernels, %.1f MiB\n", width, height, nd,
              frames, m.config().paths, m.threads(), stereo::to_string(m.simd()),
              static_cast<double>(stereo::SgmMatcher::memory_bytes(m.config(), width, height)) / (1 << 20));
  std::printf("sgm  (incl. speckle filter): median %.1f ms; heap allocations in its first 3 frames alone: %llu "
              "(per frame when interleaved with SGBM, OpenCV's threads included: %.1f)\n",
              ms_sgm, static_cast<unsigned long long>(a_sgm_alone), static_cast<double>(a_sgm) / frames);
  std::printf("OpenCV SGBM 3-way, block 5:  median %.1f ms, heap allocations per frame %.1f\n", ms_sgbm,
              static_cast<double>(a_sgbm) / frames);
  std::printf("ratio sgm / sgbm: %.3f\n", ms_sgm / ms_sgbm);
  std::printf("CPU time on the calling thread (OpenCV threads: %d): sgm %.1f ms, sgbm %.1f ms, ratio %.3f\n",
              cv::getNumThreads(), median(c_sgm), median(c_sgbm), median(c_sgm) / median(c_sgbm));

  stereo::MatcherConfig raw_cfg = sgm_cfg;
  raw_cfg.speckle_window = 0;
  stereo::DisparityMatcher raw;
  raw.init(raw_cfg, width, height);
  raw.compute(left, right);
  const int range = static_cast<int>(sgm_cfg.speckle_range_px * stereo::DisparityMatcher::kScale);
  const auto none = static_cast<std::int16_t>(stereo::BlockMatcher::kNoMatch);
  stereo::SpeckleFilter ours;
  ours.init(width, height);
  cv::Mat a(height, width, CV_16S), b(height, width, CV_16S), cv_buffer;
  std::vector<double> t_ours, t_cv;
  for (int f = 0; f < frames; ++f) {
    raw.disparity().copyTo(a);
    auto t0 = Clock::now();
    ours.apply(a.ptr<std::int16_t>(0), a.step[0] / sizeof(std::int16_t), none, sgm_cfg.speckle_window, range);
    t_ours.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    raw.disparity().copyTo(b);
    t0 = Clock::now();
    cv::filterSpeckles(b, none, sgm_cfg.speckle_window, range, cv_buffer);
    t_cv.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::printf("speckle filter (window %d px, range %d/16 px) on sgm's raw output: SpeckleFilter %.2f ms, "
              "cv::filterSpeckles %.2f ms, ratio %.3f, same image: %s\n",
              sgm_cfg.speckle_window, range, median(t_ours), median(t_cv), median(t_ours) / median(t_cv),
              cv::countNonZero(a != b) == 0 ? "yes" : "NO");
  return 0;
}
