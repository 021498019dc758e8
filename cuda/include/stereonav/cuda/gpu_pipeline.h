// The core pipeline (filter → voxel → RANSAC floor → obstacles) with the per-point stages on a CUDA
// GPU: the same inputs and outputs as stereonav::pipeline::CorePipeline (algo/), so the app can pick either
// from its `compute: cuda|cpu` setting. Host-only header: no CUDA types.
//
// Every device buffer, pinned host buffer, the stream and the events are created in the constructor;
// process() allocates, creates and frees nothing (async copies on the one stream).
// Differences from the CPU pipeline (docs/cuda.md): voxel counts and membership are exactly the
// CPU's; centroids agree within float rounding (sums are exact fixed-point on the GPU); voxels come
// out ordered by their first point, RANSAC scores all hypotheses on all points, so the plane agrees
// within tolerance, not bit for bit.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/algo/pipeline/core_pipeline.h"

namespace stereonav::cuda {

// Device-side detail of the last frame (the CPU pipeline has no counterpart).
struct GpuFrameStats {
  std::uint32_t occupied_slots = 0;      // distinct voxels the hash table held (before the capacity cut)
  std::uint64_t probe_overflow_points = 0;  // points refused because the table had no free slot
  std::uint32_t hypotheses_scored = 0;   // RANSAC hypotheses scored on every point
  float device_ms_voxel = 0.0f;          // GPU time (events) of upload + filter + voxel hash + compaction
  float device_ms_ransac = 0.0f;         // GPU time of the scoring and refinement kernels
};

class GpuPipeline {
 public:
  // Sizes every buffer for frames of up to `max_input_points` (and c.voxel.max_voxels voxels).
  // `c` must validate. On failure (no device, out of device memory, built without CUDA) ready()
  // is false and error() says why; process() then returns kInvalidArgument.
  GpuPipeline(const pipeline::CoreConfig& c, std::size_t max_input_points);
  ~GpuPipeline();
  GpuPipeline(const GpuPipeline&) = delete;
  GpuPipeline& operator=(const GpuPipeline&) = delete;

  bool ready() const;
  const std::string& error() const;
  const pipeline::CoreConfig& config() const;

  // As CorePipeline::process. kInvalidArgument also for a frame over max_input_points or when not
  // ready(). The timer sees host wall time per stage (the stream is synchronised at stage ends).
  Status process(cloud::CloudView in, const cloud::RigidTransform& sensor_to_robot, pipeline::StageTimer* timer = nullptr);

  // Disparity straight to voxels (float pixels, `stride` elements between row starts, the left
  // rectified optical frame): eq. 1–2 (reproject_pixel) fused with the filter and the voxel hash;
  // the rest as process(). points_in counts pixels. kInvalidArgument for unusable params, more
  // pixels than max_input_points, or a build without GPU reprojection (reprojection_on_gpu()).
  Status process_disparity(const float* disparity, std::size_t stride, std::uint32_t width, std::uint32_t height,
                           const cloud::ReprojectParams& params, const cloud::RigidTransform& sensor_to_robot,
                           pipeline::StageTimer* timer = nullptr);
  // True in CUDA builds (reproject.h's per-pixel function is STEREONAV_HD); false in the stub.
  static bool reprojection_on_gpu();

  const pipeline::CoreFrame& frame() const;
  const GpuFrameStats& gpu_stats() const;

  // Pinned host memory for one input frame (SoA, max_input_points each). A frame written here and
  // given to process() as a view of these arrays skips one host copy before the upload.
  struct PinnedInput {
    float* x = nullptr;
    float* y = nullptr;
    float* z = nullptr;
    std::size_t capacity = 0;
  };
  PinnedInput pinned_input();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::cuda
