// stereonav_gpu_sgm_bench: the semi-global matcher on the CPU (SgmMatcher: its threads and SIMD, as
// `stereonav stereo` runs it) and on the GPU (cuda::GpuSgm) on the same rendered room, one JSON line:
// median wall milliseconds of each, the GPU's event time, and whether the outputs are identical.
//   stereonav_gpu_sgm_bench [--width W] [--disparities N] [--paths 4|8] [--census 5x5|9x7]
//                           [--repeat N] [--threads N]
// Default 1280x720 (height 9/16 of the width), 128 disparities, 4 paths. Without a device (or in the
// no-CUDA build) it times the CPU alone and says why in "gpu"; exit status 0 either way, 2 on bad usage.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "stereo_test_scene.h"
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_sgm.h"
#include "stereonav/hal/clock.h"
#include "stereonav/stereo/sgm_matcher.h"

namespace {

using namespace stereonav;

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr, "stereonav_gpu_sgm_bench: %s\n", msg);
  std::exit(2);
}

int integer(const char* s, int lo, int hi, const char* opt) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < lo || v > hi) usage((std::string("bad value for ") + opt).c_str());
  return static_cast<int>(v);
}

double median_ms(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int run(int argc, char** argv) {
  int width = 1280, repeat = 20;
  stereo::SgmConfig c;
  c.num_disparities = 128;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (i + 1 >= argc) usage("every option takes a value");
    const char* v = argv[++i];
    if (std::strcmp(a, "--width") == 0) width = integer(v, 64, 4096, a);
    else if (std::strcmp(a, "--disparities") == 0) c.num_disparities = integer(v, 2, 512, a);
    else if (std::strcmp(a, "--paths") == 0) c.paths = integer(v, 4, 8, a);
    else if (std::strcmp(a, "--census") == 0) c.census = std::strcmp(v, "9x7") == 0 ? stereo::SgmCensus::kCs9x7 : stereo::SgmCensus::k5x5;
    else if (std::strcmp(a, "--repeat") == 0) repeat = integer(v, 1, 10000, a);
    else if (std::strcmp(a, "--threads") == 0) c.threads = integer(v, 0, 64, a);
    else usage((std::string("unknown option ") + a).c_str());
  }
  const test::RenderedPair pair = test::render_test_pair(test::scaled_camera(width));  // the stereo tests' room
  const hal::ImageView l = pair.left.view(), rv = pair.right.view();
  const int w = l.width, h = l.height;

  hal::SteadyClock clock;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::int16_t> cpu_out(n), gpu_out(n);
  stereo::SgmMatcher cpu;
  cpu.init(c, w, h);
  std::vector<double> cpu_ms;
  for (int k = 0; k < repeat; ++k) {
    const std::int64_t t0 = clock.now_ns();
    cpu.compute(l.data, l.stride, rv.data, rv.stride, cpu_out.data(), static_cast<std::size_t>(w));
    cpu_ms.push_back(static_cast<double>(clock.now_ns() - t0) * 1e-6);
  }
  std::printf("{\"width\": %d, \"height\": %d, \"disparities\": %d, \"paths\": %d, \"census\": \"%s\", \"cpu_ms\": %.3f, "
              "\"cpu_threads\": %d, \"cpu_simd\": \"%s\"",
              w, h, c.num_disparities, c.paths, c.census == stereo::SgmCensus::k5x5 ? "5x5" : "9x7", median_ms(cpu_ms),
              cpu.threads(), stereo::to_string(cpu.simd()));

  cuda::GpuSgmConfig g;
  g.num_disparities = c.num_disparities;
  g.paths = c.paths;
  g.census = c.census == stereo::SgmCensus::k5x5 ? stereo::sgm_pixel::CensusWindow::k5x5
                                                 : stereo::sgm_pixel::CensusWindow::kCs9x7;
  cuda::GpuSgm gpu;
  if (!gpu.init(g, w, h)) {
    std::printf(", \"gpu\": \"unavailable: %s\"}\n", gpu.error().c_str());
    return 0;
  }
  std::vector<double> gpu_ms, dev_ms;
  for (int k = 0; k < repeat; ++k) {
    const std::int64_t t0 = clock.now_ns();
    if (gpu.compute(l.data, l.stride, rv.data, rv.stride, gpu_out.data(), static_cast<std::size_t>(w)) != Status::kOk) {
      std::printf(", \"gpu\": \"failed: %s\"}\n", gpu.error().c_str());
      return 0;
    }
    gpu_ms.push_back(static_cast<double>(clock.now_ns() - t0) * 1e-6);
    dev_ms.push_back(static_cast<double>(gpu.last_device_ms()));
  }
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) differ += cpu_out[i] != gpu_out[i] ? 1 : 0;
  std::printf(", \"gpu\": \"%s\", \"gpu_ms\": %.3f, \"gpu_device_ms\": %.3f, \"device_mib\": %zu, \"identical\": %s, "
              "\"differing_pixels\": %zu}\n",
              cuda::device_summary().c_str(), median_ms(gpu_ms), median_ms(dev_ms),
              cuda::GpuSgm::device_bytes(g, w, h) >> 20, differ == 0 ? "true" : "false", differ);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return run(argc, argv); }
