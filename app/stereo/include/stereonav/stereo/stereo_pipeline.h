// The stereo front end for one frame: rectify (ours, allocation-free) -> disparity (OpenCV BM or
// SGBM) -> reprojection (algo, eq. 1-2) into an organized cloud in the left rectified optical
// frame, metres. Everything is sized at init; per-stage durations come from an injected clock.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "stereonav/algo/cloud/point_cloud.h"
#include "stereonav/algo/cloud/reproject.h"
#include "stereonav/algo/filter/disparity_voxel_pass.h"
#include "stereonav/algo/fixed/status.h"
#include "stereonav/hal/camera.h"
#include "stereonav/hal/clock.h"
#include "stereonav/stereo/calibration.h"
#include "stereonav/stereo/disparity_matcher.h"
#include "stereonav/stereo/rectifier.h"

namespace stereonav::stereo {

struct StereoPipelineConfig {
  MatcherConfig matcher;
  double rectify_alpha = 0.0;  // stereoRectify free scaling (0 = crop to valid pixels)
  float min_depth_m = 0.f;     // optical Z limits of the cloud; outside -> NaN
  float max_depth_m = 20.f;
  cloud::DepthFilter depth_filter;  // the depth model's bound and the discontinuity test (reproject.h)
  // Frames that carry a camera-matched disparity (FrameKind::kDisparity): Disparity16 units per
  // pixel (hal::CameraInfo::disparity_scale).
  float camera_disparity_scale = 16.f;
};

// Durations of one frame's stages, nanoseconds (0 for a stage that did not run).
struct StereoTimings {
  std::int64_t rectify_ns = 0;
  std::int64_t disparity_ns = 0;
  std::int64_t reproject_ns = 0;
  std::int64_t total_ns = 0;
};

// A camera's Disparity16 image (unsigned, value / scale pixels, 0 = no match) -> `out`, organized:
// the one path of a disparity camera's frame on the CPU (process(StereoFrame) and the run loop).
// kInvalidArgument for another format or an odd stride; else as reproject_disparity.
Status reproject_camera_disparity(const hal::ImageView& d, float scale, const cloud::ReprojectParams& params, cloud::PointCloud& out,
                                  cloud::ReprojectStats* stats = nullptr);
// The same image for the fused disparity -> voxel pass (algo's disparity_to_voxels); false for
// another format, an odd stride, no pixels or a size of zero.
bool camera_disparity_image(const hal::ImageView& d, float scale, filter::DisparityImage* out);

class StereoPipeline {
 public:
  // Init-time (allocates): rectification maps, rectified images, matcher, its output. The caller's
  // cloud needs capacity() >= points_capacity(). `clock` (may be null: no timings) must outlive
  // the pipeline. Throws CalibrationError / std::invalid_argument.
  void init(const StereoCalibration& calib, const StereoPipelineConfig& config, const hal::Clock* clock = nullptr);
  std::size_t points_capacity() const;

  // A raw (unrectified) Mono8 pair of the calibration size -> `out`. kInvalidArgument for views of
  // another size/format, kCapacityExceeded for a cloud too small (counted on the cloud).
  Status process(const hal::ImageView& left_raw, const hal::ImageView& right_raw, cloud::PointCloud& out,
                 StereoTimings* timings = nullptr);
  // A camera frame: a raw pair (left/right), or a camera-matched Disparity16 image (`disparity`,
  // already rectified to this calibration's rectified geometry) which is reprojected directly.
  Status process(const hal::StereoFrame& frame, cloud::PointCloud& out, StereoTimings* timings = nullptr);

  const RectifiedGeometry& geometry() const { return rectifier_.geometry(); }
  const cloud::ReprojectParams& reproject_params() const { return reproject_; }
  const cloud::ReprojectStats& last_stats() const { return stats_; }
  const cv::Mat& rectified_left() const { return rect_[0]; }
  const cv::Mat& rectified_right() const { return rect_[1]; }
  const cv::Mat& disparity() const { return matcher_.disparity(); }  // CV_16S, 1/16 pixel
  // The last match() for the fused disparity -> voxel pass (CV_16S, scale kScale).
  filter::DisparityImage disparity_image() const;
  const DisparityMatcher& matcher() const { return matcher_; }
  // The three stages of process(), for callers that time or test them one by one. Each works on
  // the pipeline's own buffers (rectified_left/right, disparity) and never allocates, except
  // match(): OpenCV's compute() allocates internally (docs/stereo.md).
  bool rectify(const hal::ImageView& left_raw, const hal::ImageView& right_raw);  // false: bad views
  void match() { matcher_.compute(rect_[0], rect_[1]); }
  Status reproject(cloud::PointCloud& out);

 private:
  std::int64_t now() const { return clock_ != nullptr ? clock_->now_ns() : 0; }

  StereoPipelineConfig config_;
  const hal::Clock* clock_ = nullptr;
  Rectifier rectifier_;
  DisparityMatcher matcher_;
  cv::Mat rect_[2];  // rectified left, right (CV_8U)
  cloud::ReprojectParams reproject_;
  cloud::ReprojectStats stats_;
};

}  // namespace stereonav::stereo
