// stereonav's core stages side by side with PCL 1.x on the same input, in one process:
// times (medians), heap allocations per frame, voxel counts and floor planes, with ratios.
// RANSAC is also compared at an equal budget of point tests (point-to-plane distance tests): ours
// scores hypotheses on a 512-point preview, PCL every hypothesis on every point, so the plain time
// ratio mixes the algorithm's budget with the speed of each test (docs/performance.md).
//   bench_vs_pcl [--repeat N] [--pcd FILE [--camera-height M] --camera-pitch DEG] [--max-floor-tilt DEG]
//                [--voxel M] [--max-voxels N]
// Default input: the 1280×720 synthetic stereo room (board/sim), camera 0.8 m up, 12° down.
#include <pcl/common/transforms.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "stereonav/algo/filter/filter_voxel_pass.h"
#include "stereonav/algo/segment/ransac_plane.h"
#include "bench_alloc_timing.h"
#include "stereonav/hal/alloc_guard.h"
#include "stereonav/io/pcd.h"
#include "stereonav/sim/synthetic_room.h"

namespace {

using namespace stereonav;

using bench::Timing;
using bench::time_it;

// A stage that did not return kOk is said on stderr (the timings of a failed stage mean little).
stereonav::Status g_last = stereonav::Status::kOk;
void note(stereonav::Status s, const char* what) {
  if (s != stereonav::Status::kOk && s != g_last) std::fprintf(stderr, "bench_vs_pcl: ours %s: status %d\n", what, static_cast<int>(s));
  g_last = s;
}

double angle_deg(Eigen::Vector3f a, Eigen::Vector3f b) {
  return std::acos(std::min(1.0f, std::fabs(a.normalized().dot(b.normalized())))) * 57.29578;
}

// PCL keeps the iteration count of the last computeModel() protected; read it through a
// pointer to the member taken in a derived class (legal access to a protected member).
struct SacIterations : pcl::SampleConsensus<pcl::PointXYZ> {
  static int of(const pcl::SampleConsensus<pcl::PointXYZ>& sac) { return sac.*(&SacIterations::iterations_); }
};

// Point tests of one RansacPlane::fit, an upper bound: every hypothesis on the preview, every
// finalist on all points, and each refinement round's passes (mean, covariance, recount) plus the
// final inlier selection on all points.
std::uint64_t ours_point_tests(const segment::RansacConfig& rc, const segment::FloorFit& fit, std::size_t n) {
  const std::uint64_t np = std::min<std::uint64_t>(n, rc.preview_points);
  return std::uint64_t{fit.hypotheses} * np + (std::uint64_t{rc.finalists} + 3u * rc.refine_iterations + 1u) * n;
}

// Point tests of one SACSegmentation::segment: every iteration on all points, plus the inlier
// selection and the optimisation's selection (one pass each).
std::uint64_t pcl_point_tests(int iterations, std::size_t n) { return (static_cast<std::uint64_t>(iterations) + 2u) * n; }

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(cloud::CloudView v) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->resize(v.size);
  c->width = v.width;
  c->height = v.height;
  c->is_dense = false;
  for (std::size_t i = 0; i < v.size; ++i) (*c)[i] = pcl::PointXYZ(v.x[i], v.y[i], v.z[i]);
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 15;
  std::string pcd;
  float pitch_deg = 12.0f, height_m = -1.0f, tilt_deg = 15.0f, leaf = 0.05f;
  bool passthrough = true;
  std::uint32_t max_voxels = 0;  // 0: VoxelGridConfig's default
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--repeat") repeat = std::atoi(v);
    else if (k == "--pcd") pcd = v;
    else if (k == "--camera-pitch") pitch_deg = static_cast<float>(std::atof(v));
    else if (k == "--camera-height") height_m = static_cast<float>(std::atof(v));
    else if (k == "--max-floor-tilt") tilt_deg = static_cast<float>(std::atof(v));
    else if (k == "--voxel") leaf = static_cast<float>(std::atof(v));
    else if (k == "--max-voxels") max_voxels = static_cast<std::uint32_t>(std::strtoul(v, nullptr, 10));
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }

  // Input: an organized optical-frame cloud and the extrinsics that take it to the robot frame.
  cloud::PointCloud optical;
  cloud::Extrinsics ext;
  ext.pitch_rad = deg_to_rad(pitch_deg);
  if (pcd.empty()) {
    sim::SyntheticCloudConfig cfg;
    optical.reserve_at_init(std::size_t{cfg.camera.width} * cfg.camera.height);
    sim::render_room_cloud(cfg, optical);
    ext = cfg.extrinsics;
    pcd = "synthetic room 1280x720";
  } else {
    io::read_pcd(pcd, optical);
    // Without a camera height there is no passthrough, as in `stereonav process`.
    passthrough = height_m >= 0.0f;
    ext.height_m = passthrough ? height_m : 0.0f;
  }
  const cloud::RigidTransform T = cloud::optical_to_robot(ext);

  // The robot-frame copy, organized with NaN kept (so both sides see the same input).
  cloud::PointCloud robot(optical.size());
  robot.resize(optical.size(), optical.width(), optical.height());
  for (std::size_t i = 0; i < optical.size(); ++i) {
    const Eigen::Vector3f p = T.apply({optical.x()[i], optical.y()[i], optical.z()[i]});
    robot.x()[i] = p.x();
    robot.y()[i] = p.y();
    robot.z()[i] = p.z();
  }
  std::size_t valid = 0;
  for (std::size_t i = 0; i < optical.size(); ++i) valid += std::isfinite(optical.z()[i]) ? 1 : 0;

  filter::FilterConfig fc;
  fc.passthrough = passthrough;
  fc.min_range_m = 0.0f;     // PCL's chain has no range limit: keep every finite point
  fc.max_range_m = 1.0e5f;
  // The product's capacity (VoxelGridConfig's default, as `stereonav process` runs), or --max-voxels;
  // doubled before timing only if this input does not fit it. The table's size is part of the cost:
  // a 16x larger one (128 MiB) was 16-70 % slower per frame (docs/performance.md).
  filter::VoxelGridConfig vc;
  vc.leaf_m = leaf;
  if (max_voxels != 0) vc.max_voxels = max_voxels;
  filter::FilterStats fs;
  filter::VoxelStats vs;
  for (;;) {
    filter::VoxelGrid probe(vc);
    cloud::PointCloud probe_out(vc.max_voxels);
    const Status s = filter::filter_and_voxelize(optical.view(), T, fc, probe, probe_out, fs, vs);
    if (s == Status::kOk && vs.overflow_points == 0) break;
    if (s != Status::kOk && s != Status::kCapacityExceeded) {
      note(s, "filter + voxel");
      return 1;
    }
    vc.max_voxels *= 2;
  }
  filter::VoxelGrid grid(vc);
  cloud::PointCloud ours_vox(vc.max_voxels);

  // ---- stereonav: filter + voxel, fused, from the optical cloud (transform included) ----
  const Timing ours_opt = time_it(repeat, [&] {
    note(filter::filter_and_voxelize(optical.view(), T, fc, grid, ours_vox, fs, vs), "filter + voxel (optical)");
  });
  const std::uint32_t ours_voxels_optical = vs.voxels;
  // ---- stereonav: the same on the robot-frame copy (identity transform) ----
  const Timing ours_rob = time_it(repeat, [&] {
    note(filter::filter_and_voxelize(robot.view(), cloud::RigidTransform{}, fc, grid, ours_vox, fs, vs), "filter + voxel (robot)");
  });
  const std::uint32_t ours_voxels_robot = vs.voxels;

  // ---- PCL: NaN removal + PassThrough + VoxelGrid on the robot-frame copy ----
  const auto pcl_robot = to_pcl(robot.view());
  pcl::PointCloud<pcl::PointXYZ>::Ptr no_nan(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::PointXYZ>::Ptr passed(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::PointCloud<pcl::PointXYZ>::Ptr pcl_vox(new pcl::PointCloud<pcl::PointXYZ>);
  std::vector<int> idx;
  const Timing pcl_filter = time_it(repeat, [&] {
    pcl::removeNaNFromPointCloud(*pcl_robot, *no_nan, idx);
    pcl::PointCloud<pcl::PointXYZ>::Ptr src = no_nan;
    if (passthrough) {
      pcl::PassThrough<pcl::PointXYZ> pass;
      pass.setInputCloud(no_nan);
      pass.setFilterFieldName("z");
      pass.setFilterLimits(-fc.floor_tolerance_m, fc.ceiling_m);
      pass.filter(*passed);
      src = passed;
    }
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setInputCloud(src);
    vg.setLeafSize(leaf, leaf, leaf);
    vg.filter(*pcl_vox);
  });
  // PCL's transform, for reference (we fuse ours into the pass above).
  const auto pcl_optical = to_pcl(optical.view());
  pcl::PointCloud<pcl::PointXYZ> transformed;
  Eigen::Affine3f A = Eigen::Affine3f::Identity();
  A.linear() = T.R;
  A.translation() = T.t;
  const Timing pcl_transform = time_it(repeat, [&] { pcl::transformPointCloud(*pcl_optical, transformed, A); });

  // ---- RANSAC floor on the same voxel cloud (PCL's), both sides ----
  cloud::PointCloud seg_in(pcl_vox->size());
  for (const auto& p : *pcl_vox) seg_in.push_back(p.x, p.y, p.z);
  segment::RansacConfig rc;
  rc.max_tilt_rad = deg_to_rad(tilt_deg);
  // As `stereonav process`: the floor height is only checked where the extrinsics give it.
  if (!passthrough) rc.max_floor_offset_m = std::numeric_limits<float>::infinity();
  segment::RansacPlane ransac(seg_in.size(), rc);
  segment::FloorFit fit;
  const Timing ours_ransac = time_it(repeat, [&] { note(ransac.fit(seg_in.view(), fit), "RANSAC"); });

  pcl::ModelCoefficients coeff;
  pcl::PointIndices inliers;
  int pcl_iterations = 0;
  // max_iterations 0: SACSegmentation's default (50).
  auto pcl_segment = [&](int max_iterations, pcl::ModelCoefficients& c, pcl::PointIndices& in, int& iterations) {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(rc.distance_threshold_m);
    seg.setAxis(Eigen::Vector3f::UnitZ());
    seg.setEpsAngle(rc.max_tilt_rad);
    if (max_iterations > 0) seg.setMaxIterations(max_iterations);
    seg.setInputCloud(pcl_vox);
    seg.segment(in, c);
    iterations = seg.getMethod() ? SacIterations::of(*seg.getMethod()) : 0;
  };
  const Timing pcl_ransac = time_it(repeat, [&] { pcl_segment(0, coeff, inliers, pcl_iterations); });

  // ---- RANSAC at an equal budget of point tests ----
  const std::size_t nseg = seg_in.size();
  const std::uint64_t ours_tests = ours_point_tests(rc, fit, nseg);
  const std::uint64_t pcl_tests = pcl_point_tests(pcl_iterations, nseg);
  // (a) PCL given as many point tests as ours used: its iterations capped at ours / n.
  const int budget_iterations =
      std::max(1, static_cast<int>(ours_tests / std::max<std::size_t>(nseg, 1)) - 2);
  pcl::ModelCoefficients coeff_budget;
  pcl::PointIndices inliers_budget;
  int pcl_budget_iterations = 0;
  const Timing pcl_budget = time_it(
      repeat, [&] { pcl_segment(budget_iterations, coeff_budget, inliers_budget, pcl_budget_iterations); });
  const std::uint64_t pcl_budget_tests = pcl_point_tests(pcl_budget_iterations, nseg);
  // (b) ours scoring every hypothesis on every point (the preview as large as the cloud).
  segment::RansacConfig rc_full = rc;
  rc_full.preview_points = static_cast<std::uint32_t>(std::max<std::size_t>(nseg, 16));
  segment::RansacPlane ransac_full(nseg, rc_full);
  segment::FloorFit fit_full;
  const Timing ours_full = time_it(repeat, [&] { note(ransac_full.fit(seg_in.view(), fit_full), "RANSAC (full)"); });
  const std::uint64_t ours_full_tests = ours_point_tests(rc_full, fit_full, nseg);
  auto ns_per_test = [](const Timing& t, std::uint64_t tests) {
    return tests == 0 ? 0.0 : t.median_ms * 1e6 / static_cast<double>(tests);
  };
  Eigen::Vector3f pcl_n(0, 0, 1);
  float pcl_d = 0;
  if (coeff.values.size() == 4) {
    pcl_n = Eigen::Vector3f(coeff.values[0], coeff.values[1], coeff.values[2]);
    pcl_d = coeff.values[3] / pcl_n.norm();
    pcl_n.normalize();
    if (pcl_n.z() < 0) {
      pcl_n = -pcl_n;
      pcl_d = -pcl_d;
    }
  }
  // Both planes back in the input file's frame.
  const cloud::Plane ours_file = cloud::transform_plane(fit.plane, T.inverse());
  const cloud::Plane pcl_file = cloud::transform_plane(cloud::Plane{pcl_n, pcl_d}, T.inverse());

  const double filter_ratio = pcl_filter.median_ms / ours_opt.median_ms;
  const double ransac_ratio = pcl_ransac.median_ms / ours_ransac.median_ms;
  const double count_dev_robot =
      100.0 * (static_cast<double>(ours_voxels_robot) - static_cast<double>(pcl_vox->size())) / pcl_vox->size();
  const double count_dev_opt =
      100.0 * (static_cast<double>(ours_voxels_optical) - static_cast<double>(pcl_vox->size())) / pcl_vox->size();

  std::printf("input: %s, %zu points, %zu finite, leaf %.3f m, passthrough %s, %d repeats (medians)\n", pcd.c_str(),
              optical.size(), valid, leaf, passthrough ? "on" : "off", repeat);
  std::printf("voxel table   capacity %u voxels, %zu slots (%.1f MiB)\n", vc.max_voxels, grid.table_slots(),
              static_cast<double>(grid.table_slots()) * 32.0 / (1 << 20));
  std::printf("filter+voxel  stereonav fused, optical input   %8.3f ms  allocs/frame %llu  voxels %u\n",
              ours_opt.median_ms, static_cast<unsigned long long>(ours_opt.allocations_per_run), ours_voxels_optical);
  std::printf("filter+voxel  stereonav fused, robot input     %8.3f ms  allocs/frame %llu  voxels %u\n",
              ours_rob.median_ms, static_cast<unsigned long long>(ours_rob.allocations_per_run), ours_voxels_robot);
  std::printf("filter+voxel  PCL NaN+PassThrough+VoxelGrid    %8.3f ms  allocs/frame %llu  voxels %zu\n",
              pcl_filter.median_ms, static_cast<unsigned long long>(pcl_filter.allocations_per_run), pcl_vox->size());
  std::printf("              (PCL transformPointCloud alone   %8.3f ms, not counted above)\n", pcl_transform.median_ms);
  std::printf("ransac        stereonav                        %8.3f ms  allocs/frame %llu  inliers %u  hypotheses %u\n",
              ours_ransac.median_ms, static_cast<unsigned long long>(ours_ransac.allocations_per_run), fit.inliers,
              fit.hypotheses);
  std::printf("ransac        PCL SACSegmentation (perp. plane) %7.3f ms  allocs/frame %llu  inliers %zu\n",
              pcl_ransac.median_ms, static_cast<unsigned long long>(pcl_ransac.allocations_per_run),
              inliers.indices.size());
  std::printf("ratio PCL/stereonav: filter+voxel %.1fx, ransac %.1fx (unequal budgets, below)\n", filter_ratio,
              ransac_ratio);
  std::printf("ransac point tests per fit (one point-to-plane test each), %zu points:\n", nseg);
  std::printf("  stereonav, 512-point preview    %8.3f ms  %10llu tests (upper bound)  %6.2f ns/test  "
              "hypotheses %u  found %d\n",
              ours_ransac.median_ms, static_cast<unsigned long long>(ours_tests), ns_per_test(ours_ransac, ours_tests),
              fit.hypotheses, fit.found ? 1 : 0);
  std::printf("  PCL, default (max 50 iter.)     %8.3f ms  %10llu tests              %6.2f ns/test  iterations %d\n",
              pcl_ransac.median_ms, static_cast<unsigned long long>(pcl_tests), ns_per_test(pcl_ransac, pcl_tests),
              pcl_iterations);
  std::printf("  PCL, budget of stereonav's      %8.3f ms  %10llu tests              %6.2f ns/test  iterations %d "
              "(max %d)  inliers %zu\n",
              pcl_budget.median_ms, static_cast<unsigned long long>(pcl_budget_tests),
              ns_per_test(pcl_budget, pcl_budget_tests), pcl_budget_iterations, budget_iterations,
              inliers_budget.indices.size());
  std::printf("  stereonav, every point scored   %8.3f ms  %10llu tests (upper bound)  %6.2f ns/test  "
              "hypotheses %u  inliers %u\n",
              ours_full.median_ms, static_cast<unsigned long long>(ours_full_tests),
              ns_per_test(ours_full, ours_full_tests), fit_full.hypotheses, fit_full.inliers);
  std::printf("ratio at equal budget: PCL(budget of ours)/stereonav %.1fx; PCL default/stereonav every point %.1fx "
              "(tests %.2f : 1)\n",
              pcl_budget.median_ms / ours_ransac.median_ms, pcl_ransac.median_ms / ours_full.median_ms,
              static_cast<double>(pcl_tests) / static_cast<double>(std::max<std::uint64_t>(ours_full_tests, 1)));
  std::printf("voxel count vs PCL: robot input %+.3f%%, optical input + extrinsics %+.3f%%\n", count_dev_robot,
              count_dev_opt);
  std::printf("floor (file frame): stereonav n=(%.4f %.4f %.4f) d=%.4f | PCL n=(%.4f %.4f %.4f) d=%.4f | "
              "angle %.3f deg, d diff %.4f m\n",
              ours_file.n.x(), ours_file.n.y(), ours_file.n.z(), ours_file.d, pcl_file.n.x(), pcl_file.n.y(),
              pcl_file.n.z(), pcl_file.d, angle_deg(ours_file.n, pcl_file.n), std::fabs(ours_file.d - pcl_file.d));
  std::printf("{\"input\":\"%s\",\"ours_filter_voxel_ms\":%.4f,\"pcl_filter_voxel_ms\":%.4f,\"filter_ratio\":%.2f,"
              "\"ours_ransac_ms\":%.4f,\"pcl_ransac_ms\":%.4f,\"ransac_ratio\":%.2f,\"ours_voxels_robot\":%u,"
              "\"ours_voxels_optical\":%u,\"pcl_voxels\":%zu,\"plane_angle_deg\":%.4f,\"plane_d_diff_m\":%.5f,"
              "\"ours_allocs_per_frame\":%llu,\"pcl_allocs_per_frame\":%llu,\"ours_ransac_tests\":%llu,"
              "\"pcl_ransac_tests\":%llu,\"pcl_budget_ransac_ms\":%.4f,\"pcl_budget_ransac_tests\":%llu,"
              "\"ours_full_ransac_ms\":%.4f,\"ours_full_ransac_tests\":%llu}\n",
              pcd.c_str(), ours_opt.median_ms, pcl_filter.median_ms, filter_ratio, ours_ransac.median_ms,
              pcl_ransac.median_ms, ransac_ratio, ours_voxels_robot, ours_voxels_optical, pcl_vox->size(),
              angle_deg(ours_file.n, pcl_file.n), std::fabs(ours_file.d - pcl_file.d),
              static_cast<unsigned long long>(ours_opt.allocations_per_run + ours_ransac.allocations_per_run),
              static_cast<unsigned long long>(pcl_filter.allocations_per_run + pcl_ransac.allocations_per_run),
              static_cast<unsigned long long>(ours_tests), static_cast<unsigned long long>(pcl_tests),
              pcl_budget.median_ms, static_cast<unsigned long long>(pcl_budget_tests), ours_full.median_ms,
              static_cast<unsigned long long>(ours_full_tests));
  return 0;
}
