// Disparity image -> voxels, side by side in one process, one thread:
//   stereonav fused   disparity_to_voxels (reprojection, transform, range, passthrough, voxel hash
//                     in one read of the disparity);
//   stereonav 2-step  reproject_disparity into an organized cloud, then the fused cloud pass;
//   OpenCV + PCL      cv::reprojectImageTo3D, the copy into a pcl::PointCloud, removeNaN,
//                     PassThrough (optical z: the depth limits), transformPointCloud (sensor ->
//                     robot), PassThrough (robot z), VoxelGrid: what users of the two libraries run.
// Input: the synthetic room (board/sim) rendered as the CV_16S disparity a matcher outputs (1/16
// pixel, -16 = no match), at --width x --height (default 1280x720).
//   bench_disparity_vs_pcl [--repeat N] [--width PX --height PX] [--voxel M]
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <pcl/common/transforms.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "stereonav/algo/filter/disparity_voxel_pass.h"
#include "stereonav/algo/filter/filter_voxel_pass.h"
#include "bench_alloc_timing.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/sim/synthetic_room.h"

namespace {

using namespace stereonav;

using bench::Timing;
using bench::time_it;

void check(Status s, const char* what) {
  if (s != Status::kOk) {
    std::fprintf(stderr, "bench_disparity_vs_pcl: %s: status %d\n", what, static_cast<int>(s));
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 15, width = 1280, height = 720;
  float leaf = 0.05f;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--repeat") repeat = std::max(1, std::atoi(v));
    else if (k == "--width") width = std::atoi(v);
    else if (k == "--height") height = std::atoi(v);
    else if (k == "--voxel") leaf = static_cast<float>(std::atof(v));
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  cv::setNumThreads(1);  // one thread on both sides

  // ---- the input: the room as a matcher's CV_16S disparity ----
  sim::SyntheticCloudConfig cfg;
  cfg.camera.width = static_cast<std::uint32_t>(width);
  cfg.camera.height = static_cast<std::uint32_t>(height);
  cfg.camera.fx = cfg.camera.fy = 700.0f * static_cast<float>(width) / 1280.0f;
  cfg.camera.cx = (static_cast<float>(width) - 1.0f) / 2.0f;
  cfg.camera.cy = (static_cast<float>(height) - 1.0f) / 2.0f;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  cloud::PointCloud rendered(n);
  if (!sim::render_room_cloud(cfg, rendered).ok) return 1;
  cloud::ReprojectParams rp;
  rp.f_px = cfg.camera.fx;
  rp.cx_px = cfg.camera.cx;
  rp.cy_px = cfg.camera.cy;
  rp.baseline_m = cfg.camera.baseline_m;
  rp.min_depth_m = 0.f;
  rp.max_depth_m = 20.f;
  cv::Mat disp(height, width, CV_16S);
  std::size_t matched = 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const float z = rendered.z()[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
      const bool ok = std::isfinite(z);
      disp.at<std::int16_t>(v, u) = ok ? static_cast<std::int16_t>(std::lround(16.f * rp.f_px * rp.baseline_m / z)) : -16;
      matched += ok ? 1u : 0u;
    }
  }
  const cloud::RigidTransform T = cloud::optical_to_robot(cfg.extrinsics);
  // Passthrough on (robot z in [-0.15, 1.2] m). The depth limits (optical z in [0, 20] m, both
  // sides) decide which points are valid; our range limit (distance from the sensor) is set where
  // it cuts nothing (z <= 20 m within this field of view is under 30 m away), as the product runs
  // it: a range that lets the pass skip the per-point voxel key range test.
  filter::FilterConfig fc;
  fc.min_range_m = 0.f;
  fc.max_range_m = 60.f;
  filter::VoxelGridConfig vc;
  vc.leaf_m = leaf;
  filter::DisparityImage di;
  di.data = disp.ptr<std::int16_t>(0);
  di.type = filter::DisparityType::kInt16;
  di.stride = disp.step[0] / sizeof(std::int16_t);
  di.width = static_cast<std::uint32_t>(width);
  di.height = static_cast<std::uint32_t>(height);
  di.scale = 16.f;

  // ---- stereonav, fused ----
  filter::VoxelGrid grid(vc);
  cloud::PointCloud vox(vc.max_voxels);
  filter::FilterStats fs;
  filter::VoxelStats vs;
  const Timing fused = time_it(repeat, [&] {
    check(filter::disparity_to_voxels(di, rp, T, fc, grid, vox, fs, vs), "fused pass");
  });
  const std::uint32_t fused_voxels = vs.voxels;
  // ---- stereonav, two steps ----
  cloud::PointCloud organized(n);
  const Timing reproject = time_it(repeat, [&] {
    check(cloud::reproject_disparity(static_cast<const std::int16_t*>(di.data), di.stride, di.width, di.height, 16.f, rp,
                                     organized),
          "reprojection");
  });
  const Timing cloud_pass = time_it(repeat, [&] {
    check(filter::filter_and_voxelize(organized.view(), T, fc, grid, vox, fs, vs), "cloud pass");
  });
  const Timing two_step = time_it(repeat, [&] {
    check(cloud::reproject_disparity(static_cast<const std::int16_t*>(di.data), di.stride, di.width, di.height, 16.f, rp,
                                     organized),
          "reprojection");
    check(filter::filter_and_voxelize(organized.view(), T, fc, grid, vox, fs, vs), "cloud pass");
  });
  const std::uint32_t two_step_voxels = vs.voxels;

  // ---- OpenCV + PCL ----
  // Q of stereoRectify for this camera (equal principal points); the 1/16 of CV_16S folded into
  // it, as users do to skip a convertTo.
  cv::Matx44d Q(1, 0, 0, -rp.cx_px, 0, 1, 0, -rp.cy_px, 0, 0, 0, rp.f_px, 0, 0, 1.0 / (16.0 * rp.baseline_m), 0);
  cv::Mat xyz;
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>), no_nan(new pcl::PointCloud<pcl::PointXYZ>),
      in_depth(new pcl::PointCloud<pcl::PointXYZ>), robot(new pcl::PointCloud<pcl::PointXYZ>),
      banded(new pcl::PointCloud<pcl::PointXYZ>), pvox(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> idx;
  Eigen::Affine3f A = Eigen::Affine3f::Identity();
  A.linear() = T.R;
  A.translation() = T.t;
  // handleMissingValues: the image's minimum (-16, no match) becomes Z = 10000, dropped by the
  // depth PassThrough below.
  auto cv_reproject = [&] { cv::reprojectImageTo3D(disp, xyz, Q, true, CV_32F); };
  auto to_pcl = [&] {
    pc->resize(n);
    pc->width = static_cast<std::uint32_t>(width);
    pc->height = static_cast<std::uint32_t>(height);
    pc->is_dense = false;
    const cv::Vec3f* p = xyz.ptr<cv::Vec3f>(0);
    for (std::size_t i = 0; i < n; ++i) (*pc)[i] = pcl::PointXYZ(p[i][0], p[i][1], p[i][2]);
  };
  auto pcl_chain = [&] {
    pcl::removeNaNFromPointCloud(*pc, *no_nan, idx);
    pcl::PassThrough<pcl::PointXYZ> depth;
    depth.setInputCloud(no_nan);
    depth.setFilterFieldName("z");
    depth.setFilterLimits(rp.min_depth_m, rp.max_depth_m);
    depth.filter(*in_depth);
    pcl::transformPointCloud(*in_depth, *robot, A);
    pcl::PassThrough<pcl::PointXYZ> band;
    band.setInputCloud(robot);
    band.setFilterFieldName("z");
    band.setFilterLimits(-fc.floor_tolerance_m, fc.ceiling_m);
    band.filter(*banded);
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setInputCloud(banded);
    vg.setLeafSize(leaf, leaf, leaf);
    vg.filter(*pvox);
  };
  const Timing cv_time = time_it(repeat, cv_reproject);
  const Timing copy_time = time_it(repeat, to_pcl);
  const Timing pcl_time = time_it(repeat, pcl_chain);
  const Timing peer = time_it(repeat, [&] {
    cv_reproject();
    to_pcl();
    pcl_chain();
  });

  const double vs_peer = peer.median_ms / fused.median_ms;
  const double vs_two_step = fused.median_ms / two_step.median_ms;
  const double dev = 100.0 * (static_cast<double>(fused_voxels) - static_cast<double>(pvox->size())) /
                     static_cast<double>(std::max<std::size_t>(pvox->size(), 1));
  std::printf("input: synthetic room %dx%d as CV_16S disparity (%zu matched), leaf %.3f m, %d repeats (medians), one thread\n",
              width, height, matched, leaf, repeat);
  std::printf("stereonav fused disparity -> voxels     %8.3f ms  allocs/frame %llu  voxels %u\n", fused.median_ms,
              static_cast<unsigned long long>(fused.allocations_per_run), fused_voxels);
  std::printf("stereonav two-step (reproject + cloud)  %8.3f ms  allocs/frame %llu  voxels %u  (reproject %.3f + cloud pass %.3f)\n",
              two_step.median_ms, static_cast<unsigned long long>(two_step.allocations_per_run), two_step_voxels,
              reproject.median_ms, cloud_pass.median_ms);
  std::printf("OpenCV reprojectImageTo3D + PCL chain   %8.3f ms  allocs/frame %llu  voxels %zu  (reproject %.3f, copy %.3f, PCL %.3f)\n",
              peer.median_ms, static_cast<unsigned long long>(peer.allocations_per_run), pvox->size(), cv_time.median_ms,
              copy_time.median_ms, pcl_time.median_ms);
  std::printf("ratio: OpenCV+PCL / fused %.1fx (without the copy %.1fx); fused / two-step %.2fx; voxel count vs PCL %+.3f%%, fused vs two-step %s\n",
              vs_peer, (cv_time.median_ms + pcl_time.median_ms) / fused.median_ms, vs_two_step, dev,
              fused_voxels == two_step_voxels ? "equal" : "DIFFERENT");
  std::printf("{\"width\":%d,\"height\":%d,\"leaf_m\":%.4f,\"fused_ms\":%.4f,\"two_step_ms\":%.4f,\"reproject_ms\":%.4f,"
              "\"cloud_pass_ms\":%.4f,\"opencv_pcl_ms\":%.4f,\"opencv_reproject_ms\":%.4f,\"pcl_copy_ms\":%.4f,"
              "\"pcl_chain_ms\":%.4f,\"ratio_vs_opencv_pcl\":%.2f,\"ratio_fused_to_two_step\":%.3f,\"fused_voxels\":%u,"
              "\"two_step_voxels\":%u,\"pcl_voxels\":%zu,\"fused_allocs_per_frame\":%llu,\"peer_allocs_per_frame\":%llu}\n",
              width, height, leaf, fused.median_ms, two_step.median_ms, reproject.median_ms, cloud_pass.median_ms,
              peer.median_ms, cv_time.median_ms, copy_time.median_ms, pcl_time.median_ms, vs_peer, vs_two_step,
              fused_voxels, two_step_voxels, pvox->size(), static_cast<unsigned long long>(fused.allocations_per_run),
              static_cast<unsigned long long>(peer.allocations_per_run));
  return fused_voxels == two_step_voxels ? 0 : 1;
}
