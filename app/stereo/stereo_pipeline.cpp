// One frame through rectify -> disparity -> reprojection, all buffers from init (see header).
#include "stereonav/stereo/stereo_pipeline.h"

#include <algorithm>
#include <stdexcept>

namespace stereonav::stereo {

void StereoPipeline::init(const StereoCalibration& calib, const StereoPipelineConfig& config, const hal::Clock* clock) {
  config_ = config;
  clock_ = clock;
  rectifier_.init(calib, config.rectify_alpha);
  const RectifiedGeometry& g = rectifier_.geometry();
  matcher_.init(config.matcher, g.width, g.height);
  for (cv::Mat& m : rect_) m.create(g.height, g.width, CV_8U);
  reproject_.f_px = static_cast<float>(g.f_px);
  reproject_.cx_px = static_cast<float>(g.cx_px);
  reproject_.cy_px = static_cast<float>(g.cy_px);
  reproject_.baseline_m = static_cast<float>(g.baseline_m);
  // OpenCV marks "no match" as (min_disparity - 1) * 16; a zero disparity has no finite depth.
  reproject_.min_disparity_px = static_cast<float>(std::max(config.matcher.min_disparity, 0));
  reproject_.min_depth_m = config.min_depth_m;
  reproject_.max_depth_m = config.max_depth_m;
  reproject_.filter = config.depth_filter;
  if (validate(reproject_)) {
    throw std::invalid_argument("stereo pipeline: depth limits must satisfy 0 <= min_depth_m <= max_depth_m, and the depth filter its ranges");
  }
}

std::size_t StereoPipeline::points_capacity() const {
  return static_cast<std::size_t>(geometry().width) * static_cast<std::size_t>(geometry().height);
}

Status StereoPipeline::process(const hal::ImageView& left_raw, const hal::ImageView& right_raw, cloud::PointCloud& out,
                               StereoTimings* timings) {
  if (out.capacity() < points_capacity()) {
    out.resize(points_capacity());  // refused: bumps the cloud's overflow counter
    return Status::kCapacityExceeded;
  }
  const std::int64_t t0 = now();
  if (!rectify(left_raw, right_raw)) return Status::kInvalidArgument;
  const std::int64_t t1 = now();
  match();
  const std::int64_t t2 = now();
  const Status s = reproject(out);
  const std::int64_t t3 = now();
  if (timings != nullptr) *timings = StereoTimings{t1 - t0, t2 - t1, t3 - t2, t3 - t0};
  return s;
}

bool StereoPipeline::rectify(const hal::ImageView& left_raw, const hal::ImageView& right_raw) {
  return rectifier_.rectify(left_raw, right_raw, as_view(rect_[0]), as_view(rect_[1]));
}

Status StereoPipeline::reproject(cloud::PointCloud& out) {
  const cv::Mat& d = matcher_.disparity();
  return cloud::reproject_disparity(d.ptr<std::int16_t>(0), d.step[0] / sizeof(std::int16_t),
                             static_cast<std::uint32_t>(d.cols), static_cast<std::uint32_t>(d.rows),
                             DisparityMatcher::kScale, reproject_, out, &stats_);
}

Status reproject_camera_disparity(const hal::ImageView& d, float scale, const cloud::ReprojectParams& params, cloud::PointCloud& out,
                                  cloud::ReprojectStats* stats) {
  if (d.format != hal::PixelFormat::kDisparity16 || d.stride % 2 != 0) return Status::kInvalidArgument;
  return cloud::reproject_disparity(reinterpret_cast<const std::uint16_t*>(d.data), d.stride / 2,
                             static_cast<std::uint32_t>(d.width), static_cast<std::uint32_t>(d.height), scale, params,
                             out, stats);
}

bool camera_disparity_image(const hal::ImageView& d, float scale, filter::DisparityImage* out) {
  if (d.format != hal::PixelFormat::kDisparity16 || d.stride % 2 != 0 || d.data == nullptr || d.width <= 0 ||
      d.height <= 0) {
    return false;
  }
  out->data = d.data;
  out->type = filter::DisparityType::kUint16;
  out->stride = d.stride / 2;
  out->width = static_cast<std::uint32_t>(d.width);
  out->height = static_cast<std::uint32_t>(d.height);
  out->scale = scale;
  return true;
}

filter::DisparityImage StereoPipeline::disparity_image() const {
  const cv::Mat& d = matcher_.disparity();
  filter::DisparityImage im;
  im.data = d.ptr<std::int16_t>(0);
  im.type = filter::DisparityType::kInt16;
  im.stride = d.step[0] / sizeof(std::int16_t);
  im.width = static_cast<std::uint32_t>(d.cols);
  im.height = static_cast<std::uint32_t>(d.rows);
  im.scale = DisparityMatcher::kScale;
  return im;
}

Status StereoPipeline::process(const hal::StereoFrame& frame, cloud::PointCloud& out, StereoTimings* timings) {
  if (frame.disparity.data == nullptr) return process(frame.left, frame.right, out, timings);
  const hal::ImageView& d = frame.disparity;
  if (d.width != geometry().width || d.height != geometry().height) return Status::kInvalidArgument;
  const std::int64_t t0 = now();
  const Status s = reproject_camera_disparity(d, config_.camera_disparity_scale, reproject_, out, &stats_);
  const std::int64_t t1 = now();
  if (timings != nullptr) *timings = StereoTimings{0, 0, t1 - t0, t1 - t0};
  return s;
}

}  // namespace stereonav::stereo
