#include "stereonav/algo/pipeline/core_pipeline.h"

#include "stereonav/algo/filter/filter_voxel_pass.h"

namespace stereonav::pipeline {
namespace {

struct ScopedStage {
  ScopedStage(StageTimer* t, Stage s) : timer(t), stage(s) {
    if (timer != nullptr) timer->stage_begin(stage);
  }
  ~ScopedStage() {
    if (timer != nullptr) timer->stage_end(stage);
  }
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;
  StageTimer* timer;
  Stage stage;
};

}  // namespace

ConfigError validate(const CoreConfig& c) {
  if (const ConfigError e = validate(c.filter)) return in_section("filter", e);
  if (const ConfigError e = validate(c.voxel)) return in_section("voxel", e);
  if (const ConfigError e = validate(c.ransac)) return in_section("ransac", e);
  if (const ConfigError e = validate(c.obstacle)) return in_section("obstacle", e);
  if (!c.fuse_filter_voxel && c.max_input_points == 0) return {"core", "max_input_points"};
  return {};
}

CorePipeline::CorePipeline(const CoreConfig& c)
    : config_(c), grid_(c.voxel), ransac_(c.voxel.max_voxels, c.ransac) {
  if (!c.fuse_filter_voxel) filtered_.reserve_at_init(c.max_input_points);
  frame_.voxels.reserve_at_init(c.voxel.max_voxels);
  frame_.floor_points.reserve_at_init(c.voxel.max_voxels);
  frame_.obstacle_points.reserve_at_init(c.voxel.max_voxels);
}

Status CorePipeline::process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, StageTimer* timer) {
  frame_.degraded = false;
  Status st = Status::kOk;
  if (config_.fuse_filter_voxel) {
    ScopedStage s(timer, Stage::kVoxel);
    st = filter::filter_and_voxelize(in, sensor_to_robot, config_.filter, grid_, frame_.voxels, frame_.filter,
                             frame_.voxel);
  } else {
    {
      ScopedStage s(timer, Stage::kFilter);
      st = filter::filter_points(in, sensor_to_robot, config_.filter, filtered_, frame_.filter);
    }
    ScopedStage s(timer, Stage::kVoxel);
    // Points that did not fit the filtered buffer are lost for voxelisation: degraded.
    const Status vs = grid_.downsample(filtered_.view(), frame_.voxels, frame_.voxel);
    if (st == Status::kOk) st = vs;
  }
  return finish_frame(st, timer);
}

Status CorePipeline::process_disparity(const filter::DisparityImage& d, const cloud::ReprojectParams& reproject,
                                       const cloud::RigidTransform& sensor_to_robot, StageTimer* timer,
                                       cloud::ReprojectStats* reproject_stats) {
  frame_.degraded = false;
  Status st;
  {
    ScopedStage s(timer, Stage::kVoxel);
    st = filter::disparity_to_voxels(d, reproject, sensor_to_robot, config_.filter, grid_, frame_.voxels,
                                     frame_.filter, frame_.voxel, reproject_stats);
  }
  return finish_frame(st, timer);
}

Status CorePipeline::finish_frame(Status st, StageTimer* timer) {
  if (st == Status::kInvalidArgument) {
    // Nothing of this frame is valid: leave no stale result of the previous one behind.
    frame_.voxels.clear();
    frame_.floor = segment::FloorFit{};
    frame_.split = segment::SplitStats{};
    frame_.floor_points.clear();
    frame_.obstacle_points.clear();
    return st;
  }
  if (st == Status::kCapacityExceeded) frame_.degraded = true;

  Status floor_status;
  {
    ScopedStage s(timer, Stage::kRansac);
    floor_status = ransac_.fit(frame_.voxels.view(), frame_.floor);
  }
  {
    ScopedStage s(timer, Stage::kSplit);
    // Refused only when the outputs hold fewer points than the voxels (sized so at init): degraded.
    if (segment::split_obstacles(frame_.voxels.view(), frame_.floor, ransac_.inlier_mask(), config_.obstacle,
                        frame_.floor_points, frame_.obstacle_points, frame_.split) != Status::kOk) {
      frame_.degraded = true;
    }
  }
  if (frame_.degraded) return Status::kCapacityExceeded;
  return floor_status == Status::kOk ? Status::kOk : Status::kNoFloor;
}

}  // namespace stereonav::pipeline
