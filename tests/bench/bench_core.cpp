// Per-stage benchmarks of the core pipeline on a 1280×720 synthetic stereo room (and the shared
// PCL clouds when present). Memory bandwidth is measured too: the floor for the fused pass.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stereonav/algo/filter/disparity_voxel_pass.h"
#include "stereonav/algo/filter/filter_voxel_pass.h"
#include "stereonav/algo/pipeline/core_pipeline.h"
#include "stereonav/io/pcd.h"
#include "stereonav/sim/synthetic_room.h"

namespace stereonav {
namespace {

struct Scene {
  sim::SyntheticCloudConfig cfg;
  cloud::PointCloud cloud{1280 * 720};
  cloud::RigidTransform to_robot;
  Scene() {
    sim::render_room_cloud(cfg, cloud);
    to_robot = cloud::optical_to_robot(cfg.extrinsics);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

void BM_ReadInputOnce(benchmark::State& state) {
  const cloud::CloudView v = scene().cloud.view();
  for (auto _ : state) {
    float sx = 0, sy = 0, sz = 0;
    for (std::size_t i = 0; i < v.size; ++i) {
      sx += std::isnan(v.x[i]) ? 0.0f : v.x[i];
      sy += std::isnan(v.y[i]) ? 0.0f : v.y[i];
      sz += std::isnan(v.z[i]) ? 0.0f : v.z[i];
    }
    benchmark::DoNotOptimize(sx + sy + sz);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(v.size));
}
BENCHMARK(BM_ReadInputOnce)->Unit(benchmark::kMillisecond);

void BM_FilterOnly(benchmark::State& state) {
  const Scene& s = scene();
  cloud::PointCloud out(s.cloud.size());
  filter::FilterStats st;
  filter::FilterConfig c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter::filter_points(s.cloud.view(), s.to_robot, c, out, st));
    benchmark::DoNotOptimize(out.x());
  }
  state.counters["kept"] = static_cast<double>(st.points_kept);
}
BENCHMARK(BM_FilterOnly)->Unit(benchmark::kMillisecond);

void BM_FilterVoxelFused(benchmark::State& state) {
  const Scene& s = scene();
  filter::VoxelGridConfig vc;
  vc.leaf_m = static_cast<float>(state.range(0)) / 1000.0f;
  // The product's default capacity (the table's size is part of the cost); at 2 cm the room has
  // more voxels than that, so that run gets a table that fits.
  if (state.range(0) < 50) vc.max_voxels = 1 << 20;
  filter::VoxelGrid grid(vc);
  cloud::PointCloud out(vc.max_voxels);
  filter::FilterStats fs;
  filter::VoxelStats vs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter::filter_and_voxelize(s.cloud.view(), s.to_robot, filter::FilterConfig{}, grid, out, fs, vs));
    benchmark::DoNotOptimize(out.x());
  }
  state.counters["voxels"] = vs.voxels;
}
BENCHMARK(BM_FilterVoxelFused)->Arg(20)->Arg(50)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// The room as a matcher's CV_16S disparity (1/16 pixel, -16 = no match) and its camera.
struct DisparityScene {
  std::vector<std::int16_t> d;
  filter::DisparityImage image;
  cloud::ReprojectParams rp;
  filter::FilterConfig fc;
  DisparityScene() {
    const Scene& s = scene();
    const sim::PinholeCamera& cam = s.cfg.camera;
    rp.f_px = cam.fx;
    rp.cx_px = cam.cx;
    rp.cy_px = cam.cy;
    rp.baseline_m = cam.baseline_m;
    rp.max_depth_m = 20.f;
    d.resize(s.cloud.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      const float z = s.cloud.z()[i];
      d[i] = std::isfinite(z) ? static_cast<std::int16_t>(std::lround(16.f * rp.f_px * rp.baseline_m / z)) : -16;
    }
    image.data = d.data();
    image.type = filter::DisparityType::kInt16;
    image.stride = cam.width;
    image.width = cam.width;
    image.height = cam.height;
    image.scale = 16.f;
    fc.max_range_m = 60.f;  // the depth limit (20 m) decides
  }
};
const DisparityScene& disparity_scene() {
  static const DisparityScene s;
  return s;
}

void BM_DisparityToVoxels(benchmark::State& state) {
  const DisparityScene& d = disparity_scene();
  filter::VoxelGrid grid{filter::VoxelGridConfig{}};
  cloud::PointCloud out(grid.config().max_voxels);
  filter::FilterStats fs;
  filter::VoxelStats vs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter::disparity_to_voxels(d.image, d.rp, scene().to_robot, d.fc, grid, out, fs, vs));
  }
  state.counters["voxels"] = vs.voxels;
}
BENCHMARK(BM_DisparityToVoxels)->Unit(benchmark::kMillisecond);

void BM_DisparityTwoStep(benchmark::State& state) {
  const DisparityScene& d = disparity_scene();
  filter::VoxelGrid grid{filter::VoxelGridConfig{}};
  cloud::PointCloud organized(d.d.size()), out(grid.config().max_voxels);
  filter::FilterStats fs;
  filter::VoxelStats vs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cloud::reproject_disparity(d.d.data(), d.image.stride, d.image.width, d.image.height, 16.f,
                                                        d.rp, organized));
    benchmark::DoNotOptimize(filter::filter_and_voxelize(organized.view(), scene().to_robot, d.fc, grid, out, fs, vs));
  }
  state.counters["voxels"] = vs.voxels;
}
BENCHMARK(BM_DisparityTwoStep)->Unit(benchmark::kMillisecond);

void BM_Ransac(benchmark::State& state) {
  const Scene& s = scene();
  pipeline::CoreConfig cc;
  pipeline::CorePipeline p(cc);
  benchmark::DoNotOptimize(p.process(s.cloud.view(), s.to_robot));
  segment::RansacPlane r(cc.voxel.max_voxels, cc.ransac);
  segment::FloorFit fit;
  for (auto _ : state) {
    benchmark::DoNotOptimize(r.fit(p.frame().voxels.view(), fit));
    benchmark::DoNotOptimize(fit);
  }
  state.counters["voxels"] = static_cast<double>(p.frame().voxels.size());
  state.counters["hypotheses"] = fit.hypotheses;
}
BENCHMARK(BM_Ransac)->Unit(benchmark::kMillisecond);

void BM_CorePipeline(benchmark::State& state) {
  const Scene& s = scene();
  pipeline::CorePipeline p(pipeline::CoreConfig{});
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.process(s.cloud.view(), s.to_robot));
    benchmark::DoNotOptimize(p.frame().floor);
  }
}
BENCHMARK(BM_CorePipeline)->Unit(benchmark::kMillisecond);

// The table scene of PCL's test suite (640×480 stereo), when the shared data is present.
void BM_CorePipelinePclTableScene(benchmark::State& state) {
  static cloud::PointCloud cloud;
  static bool loaded = false;
  if (!loaded) {
    try {
      io::read_pcd(std::string(STEREONAV_SHARED_DATA) + "/pcl/table_scene_mug_stereo_textured.pcd", cloud);
      loaded = true;
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      return;
    }
  }
  pipeline::CoreConfig cc;
  cc.filter.passthrough = false;
  cc.ransac.max_tilt_rad = deg_to_rad(20.0f);
  cc.voxel.leaf_m = 0.01f;
  pipeline::CorePipeline p(cc);
  cloud::Extrinsics e;
  e.pitch_rad = deg_to_rad(33.0f);
  const cloud::RigidTransform T = cloud::optical_to_robot(e);
  for (auto _ : state) {
    benchmark::DoNotOptimize(p.process(cloud.view(), T));
    benchmark::DoNotOptimize(p.frame().floor);
  }
  state.counters["voxels"] = p.frame().voxel.voxels;
}
BENCHMARK(BM_CorePipelinePclTableScene)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace stereonav

BENCHMARK_MAIN();
