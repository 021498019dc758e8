// The core point-cloud pipeline for one frame: filter → voxel → RANSAC floor → obstacles.
// Everything is sized in the constructor; process() allocates nothing.
#pragma once

#include <cstdint>

#include "stereonav/algo/cloud/extrinsics.h"
#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/filter/point_filter.h"
#include "stereonav/algo/filter/voxel_grid.h"
#include "stereonav/algo/segment/obstacle_split.h"
#include "stereonav/algo/segment/ransac_plane.h"

namespace stereonav {

struct CoreConfig {
  FilterConfig filter;
  VoxelGridConfig voxel;
  RansacConfig ransac;  // runs in the robot frame: `up` is +z
  ObstacleConfig obstacle;
  bool fuse_filter_voxel = true;            // one pass over the input (fast path)
  std::size_t max_input_points = 1280 * 720;  // only used unfused: the filtered-cloud buffer
};

// Returns the dotted name of the first invalid field ("voxel.leaf_m"), or nullptr.
const char* validate(const CoreConfig& c);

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
  FilterStats filter;
  VoxelStats voxel;
  FloorFit floor;
  SplitStats split;
  bool degraded = false;  // voxel table overflowed or the input exceeded a buffer: do not trust fully
  PointCloud voxels;          // robot frame
  PointCloud floor_points;    // robot frame, floor inliers (free-space evidence)
  PointCloud obstacle_points; // robot frame
};

class CorePipeline {
 public:
  explicit CorePipeline(const CoreConfig& c);  // c must validate

  const CoreConfig& config() const { return config_; }

  // kOk; kNoFloor (obstacles still extracted against the predicted floor); kCapacityExceeded
  // (frame degraded, results partial but consistent); kInvalidArgument (bad filter config).
  Status process(CloudView in, const RigidTransform& sensor_to_robot, StageTimer* timer = nullptr);

  const CoreFrame& frame() const { return frame_; }

 private:
  CoreConfig config_;
  VoxelGrid grid_;
  RansacPlane ransac_;
  PointCloud filtered_;  // unfused mode only
  CoreFrame frame_;
};

}  // namespace stereonav
