// stereonav_gpu_bench: the core pipeline on the CPU or the GPU, printing `stereonav process --json`'s
// fields (plus "compute", "device" and the GPU's event timings). Input: a 1280×720 synthetic room
// (default, camera 0.8 m high, pitched 12° down) or a PCD in the optical frame.
//   stereonav_gpu_bench [--compute cuda|cpu] [--pcd FILE] [--camera-height M] [--camera-pitch DEG]
//                       [--voxel M] [--max-voxels N] [--repeat N] [--pinned]
// --compute cuda without a device (or in the no-CUDA build) falls back to the CPU with a message on
// stderr and "compute": "cpu" in the JSON; exit status 0 either way, 2 on bad usage.
#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "stereonav/algo/pipeline/core_pipeline.h"
#include "out/stage_timing.h"
#include "stereonav/cuda/cuda.h"
#include "stereonav/cuda/gpu_pipeline.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/hal/clock.h"
#include "stereonav/io/pcd.h"
#include "stereonav/sim/synthetic_room.h"

namespace {

using namespace stereonav;

double median_f(std::vector<float> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return static_cast<double>(v[v.size() / 2]);
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += (static_cast<unsigned char>(c) < 0x20) ? ' ' : c;
  }
  return out;
}

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr, "stereonav_gpu_bench: %s\n", msg);
  std::exit(2);
}

double number(const char* s, double lo, double hi, const char* opt) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi)) usage((std::string("bad value for ") + opt).c_str());
  return v;
}

int run(int argc, char** argv) {
  std::string compute = "cuda", pcd;
  cloud::Extrinsics ext{0.8f, deg_to_rad(12.0f)};
  pipeline::CoreConfig cfg;
  std::size_t repeat = 20;
  bool pinned = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage((a + " needs a value").c_str());
      return argv[++i];
    };
    if (a == "--compute") {
      compute = next();
    } else if (a == "--pcd") {
      pcd = next();
    } else if (a == "--camera-height") {
      ext.height_m = static_cast<float>(number(next(), 0, 100, "--camera-height"));
    } else if (a == "--camera-pitch") {
      ext.pitch_rad = deg_to_rad(static_cast<float>(number(next(), -90, 90, "--camera-pitch")));
    } else if (a == "--voxel") {
      cfg.voxel.leaf_m = static_cast<float>(number(next(), 1e-4, 100, "--voxel"));
    } else if (a == "--max-voxels") {
      cfg.voxel.max_voxels = static_cast<std::uint32_t>(number(next(), 1, 1 << 26, "--max-voxels"));
    } else if (a == "--repeat") {
      repeat = static_cast<std::size_t>(number(next(), 1, 1e6, "--repeat"));
    } else if (a == "--pinned") {
      pinned = true;
    } else if (a == "--help") {
      std::puts("usage: stereonav_gpu_bench [--compute cuda|cpu] [--pcd FILE] [--camera-height M] [--camera-pitch DEG]\n"
                "                           [--voxel M] [--max-voxels N] [--repeat N] [--pinned]");
      return 0;
    } else {
      usage(("unknown option " + a).c_str());
    }
  }
  if (compute != "cuda" && compute != "cpu") usage("--compute must be cuda or cpu");
  if (validate(cfg)) usage("invalid configuration");

  cloud::PointCloud cloud;
  std::uint32_t width = 1280, height = 720;
  if (pcd.empty()) {
    sim::SyntheticCloudConfig sc;
    sc.extrinsics = ext;
    cloud.reserve_at_init(std::size_t{sc.camera.width} * sc.camera.height);
    if (!sim::render_room_cloud(sc, cloud).ok) usage("synthetic room failed");
  } else {
    const io::PcdInfo info = io::read_pcd(pcd, cloud);
    width = info.width;
    height = info.height;
  }
  const cloud::RigidTransform to_robot = cloud::optical_to_robot(ext);

  std::string why;
  std::unique_ptr<cuda::GpuPipeline> gpu;
  if (compute == "cuda") {
    if (cuda::available(&why)) {
      gpu = std::make_unique<cuda::GpuPipeline>(cfg, std::max<std::size_t>(cloud.size(), 1));
      if (!gpu->ready()) {
        why = gpu->error();
        gpu.reset();
      }
    }
    if (!gpu) {
      std::fprintf(stderr, "stereonav_gpu_bench: compute cuda unavailable (%s): falling back to the CPU\n", why.c_str());
      compute = "cpu";
    }
  }
  pipeline::CorePipeline cpu(cfg);
  cloud::CloudView view = cloud.view();
  if (gpu && pinned) {
    const auto pin = gpu->pinned_input();
    std::copy_n(cloud.x(), cloud.size(), pin.x);
    std::copy_n(cloud.y(), cloud.size(), pin.y);
    std::copy_n(cloud.z(), cloud.size(), pin.z);
    view = cloud::CloudView{pin.x, pin.y, pin.z, cloud.size(), width, height};
  }

  hal::SteadyClock clock;
  ClockStageTimer timer(clock);
  std::array<std::vector<std::int64_t>, ClockStageTimer::kStages> stage_ns;
  std::vector<std::int64_t> total_ns;
  std::vector<float> dev_voxel, dev_ransac;
  Status status = Status::kOk;
  std::uint64_t allocations_after_first = 0;
  for (std::size_t i = 0; i < repeat; ++i) {
    hal::alloc_guard::Scope guard;
    timer.reset();
    status = gpu ? gpu->process(view, to_robot, &timer) : cpu.process(view, to_robot, &timer);
    if (i > 0) allocations_after_first += guard.allocations();
    std::int64_t total = 0;
    for (std::size_t s = 0; s < ClockStageTimer::kStages; ++s) {
      stage_ns[s].push_back(timer.ns(static_cast<pipeline::Stage>(s)));
      total += timer.ns(static_cast<pipeline::Stage>(s));
    }
    total_ns.push_back(total);
    if (gpu) {
      dev_voxel.push_back(gpu->gpu_stats().device_ms_voxel);
      dev_ransac.push_back(gpu->gpu_stats().device_ms_ransac);
    }
  }
  const pipeline::CoreFrame& f = gpu ? gpu->frame() : cpu.frame();
  const cloud::Plane floor_in_file = cloud::transform_plane(f.floor.plane, to_robot.inverse());
  auto ms = [&](pipeline::Stage s) { return median_ms(stage_ns[static_cast<std::size_t>(s)]); };

  std::printf("{\"points_in\": %llu, \"points_valid\": %llu, \"points_kept\": %llu, \"voxels\": %u, ",
              static_cast<unsigned long long>(f.filter.points_in), static_cast<unsigned long long>(f.filter.points_valid),
              static_cast<unsigned long long>(f.filter.points_kept), f.voxel.voxels);
  if (f.floor.found) {
    std::printf("\"floor\": {\"found\": true, \"normal\": [%.6f, %.6f, %.6f], \"d\": %.6f, ", floor_in_file.n.x(),
                floor_in_file.n.y(), floor_in_file.n.z(), floor_in_file.d);
  } else {
    std::printf("\"floor\": {\"found\": false, \"normal\": null, \"d\": null, ");
  }
  std::printf("\"inliers\": %u, \"hypotheses\": %u}, ", f.floor.inliers, f.floor.hypotheses);
  std::printf("\"obstacle_points\": %u, \"floor_points\": %u, ", f.split.obstacle_points, f.split.floor_points);
  std::printf("\"timings_ms\": {\"filter\": %.4f, \"voxel\": %.4f, \"ransac\": %.4f, \"split\": %.4f, \"total\": %.4f",
              ms(pipeline::Stage::kFilter), ms(pipeline::Stage::kVoxel), ms(pipeline::Stage::kRansac), ms(pipeline::Stage::kSplit), median_ms(total_ns));
  if (gpu) std::printf(", \"device_voxel\": %.4f, \"device_ransac\": %.4f", median_f(dev_voxel), median_f(dev_ransac));
  std::printf("}, \"heap_allocations\": %llu, \"degraded\": %s, \"voxel_overflow_points\": %llu, \"fused\": true, ",
              static_cast<unsigned long long>(allocations_after_first), f.degraded ? "true" : "false",
              static_cast<unsigned long long>(f.voxel.overflow_points + f.voxel.out_of_range_points));
  std::printf("\"frame\": \"optical\", \"repeat\": %zu, \"status\": \"%s\", \"compute\": \"%s\", \"pinned_input\": %s, "
              "\"device\": \"%s\"}\n",
              repeat, to_string(status), compute.c_str(), (gpu && pinned) ? "true" : "false",
              json_escape(gpu ? cuda::device_summary() : why).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereonav_gpu_bench: %s\n", e.what());
    return 1;
  }
}
