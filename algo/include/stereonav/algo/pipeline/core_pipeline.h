// The core point-cloud pipeline for one frame: filter → voxel → RANSAC floor → obstacles.
// Everything is sized in the constructor; process() allocates nothing.
#pragma once

#include <cstdint>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/algo/common/config_error.h"
#include "stereonav/algo/filter/disparity_voxel_pass.h"
#include "stereonav/algo/filter/point_filter.h"
#include "stereonav/algo/filter/voxel_grid.h"
#include "stereonav/algo/segment/obstacle_split.h"
#include "stereonav/algo/segment/ransac_plane.h"

namespace stereonav::pipeline {

struct CoreConfig {
  filter::FilterConfig filter;
  filter::VoxelGridConfig voxel;
  segment::RansacConfig ransac;  // runs in the robot frame: `up` is +z
  segment::ObstacleConfig obstacle;
  bool fuse_filter_voxel = true;            // one pass over the input (fast path)
  std::size_t max_input_points = 1280 * 720;  // only used unfused: the filtered-cloud buffer
};

// The first invalid field of a CoreConfig: its section ("filter", "voxel", "ransac", "obstacle",
// "core") and field name ("leaf_m").
ConfigError validate(const CoreConfig& c);

enum class Stage : std::uint8_t { kFilter = 0, kVoxel, kRansac, kSplit, kCount };
constexpr const char* to_string(Stage s) {
  switch (s) {
    case Stage::kFilter: return "filter";
    case Stage::kVoxel: return "voxel";
    case Stage::kRansac: return "ransac";
    case Stage::kSplit: return "split";
    case Stage::kCount: break;
  }
  return "unknown";
}

// Time is the caller's: the app passes one backed by its clock; tests may pass none.
class StageTimer {
 public:
  virtual ~StageTimer() = default;
  virtual void stage_begin(Stage s) = 0;
  virtual void stage_end(Stage s) = 0;
};

struct CoreFrame {
  filter::FilterStats filter;
  filter::VoxelStats voxel;
  segment::FloorFit floor;
  segment::SplitStats split;
  // The voxel table overflowed, a point fell outside the voxel key range, or the filtered cloud
  // overflowed its buffer (unfused mode): the results are partial, do not trust them fully.
  bool degraded = false;
  cloud::PointCloud voxels;          // robot frame
  cloud::PointCloud floor_points;    // robot frame, floor inliers (free-space evidence)
  cloud::PointCloud obstacle_points; // robot frame
};

class CorePipeline {
 public:
  // Sizes every buffer. `c` must validate (checked by the caller at init, where it can report).
  explicit CorePipeline(const CoreConfig& c);

  const CoreConfig& config() const { return config_; }

  // kOk; kNoFloor (obstacles still extracted against the predicted floor); kCapacityExceeded
  // (frame degraded, results partial but consistent); kInvalidArgument (bad filter config or a
  // frame over VoxelGrid::kMaxFramePoints: the frame's outputs are then empty).
  Status process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, StageTimer* timer = nullptr);
  // The same from a rectified disparity image, through the fused disparity -> voxel pass (no
  // cloud; timed as the voxel stage): voxels identical to reproject_disparity + process() with
  // fuse_filter_voxel. Statuses as process(); `reproject_stats` (optional) as reproject_disparity's.
  Status process_disparity(const filter::DisparityImage& d, const cloud::ReprojectParams& reproject,
                           const cloud::RigidTransform& sensor_to_robot, StageTimer* timer = nullptr,
                           cloud::ReprojectStats* reproject_stats = nullptr);

  const CoreFrame& frame() const { return frame_; }

 private:
  Status finish_frame(Status voxel_status, StageTimer* timer);  // RANSAC + split after the voxel stage

  CoreConfig config_;
  filter::VoxelGrid grid_;
  segment::RansacPlane ransac_;
  cloud::PointCloud filtered_;  // unfused mode only
  CoreFrame frame_;
};

}  // namespace stereonav::pipeline
