// OpenCV StereoBM / StereoSGBM behind one interface, configured once (see disparity_matcher.h).
#include "stereonav/stereo/disparity_matcher.h"

#include <cmath>
#include <stdexcept>

namespace stereonav::stereo {

const char* to_string(MatcherKind kind) {
  switch (kind) {
    case MatcherKind::kBm: return "bm";
    case MatcherKind::kSgbm3Way: return "sgbm";
    case MatcherKind::kFixedBm: return "fixed-bm";
    case MatcherKind::kSgm: return "sgm";
  }
  return "unknown";
}

bool parse_matcher(const std::string& text, MatcherKind* kind) {
  if (text == "bm") {
    *kind = MatcherKind::kBm;
  } else if (text == "sgbm") {
    *kind = MatcherKind::kSgbm3Way;
  } else if (text == "fixed-bm") {
    *kind = MatcherKind::kFixedBm;
  } else if (text == "sgm") {
    *kind = MatcherKind::kSgm;
  } else {
    return false;
  }
  return true;
}

std::string validate(const MatcherConfig& c) {
  if (c.num_disparities <= 0 || c.num_disparities % 16 != 0 || c.num_disparities > 1024) {
    return "num_disparities must be a positive multiple of 16, at most 1024";
  }
  if (c.min_disparity < -1024 || c.min_disparity > 1024) return "min_disparity must be in [-1024, 1024]";
  const int b = c.effective_block_size();
  if (b % 2 == 0 || b < (c.kind == MatcherKind::kSgbm3Way ? 1 : 5) || b > 255) {
    return c.kind == MatcherKind::kSgbm3Way ? "block_size must be odd, in [1, 255]" : "block_size must be odd, in [5, 255] for bm";
  }
  if (c.uniqueness_ratio < 0 || c.uniqueness_ratio > 100) return "uniqueness_ratio must be in [0, 100] percent";
  if (c.texture_threshold < 0) return "texture_threshold must be >= 0";
  if (c.prefilter_cap < 1 || c.prefilter_cap > 63) return "prefilter_cap must be in [1, 63]";
  if (c.speckle_window < 0) return "speckle_window must be >= 0 pixels";
  if (!(c.speckle_range_px >= 0.f) || c.speckle_range_px > 1024.f) return "speckle_range_px must be in [0, 1024]";
  if (c.kind == MatcherKind::kFixedBm) {
    if (c.num_disparities > 256 || c.min_disparity != 0) return "fixed-bm searches num_disparities <= 256 from min_disparity 0";
    if (c.fixed_bm_threads != 1 && c.fixed_bm_threads != 2) return "fixed_bm_threads must be 1 or 2";
    if (b * b * 2 * c.prefilter_cap > 32767) return "fixed-bm needs block_size^2 * 2 * prefilter_cap <= 32767";
  }
  if (c.kind == MatcherKind::kSgm) {
    if (c.min_disparity != 0) return "sgm searches from min_disparity 0";
    if (c.num_disparities > 512) return "sgm searches num_disparities <= 512";
    if (c.sgm_paths != 4 && c.sgm_paths != 5 && c.sgm_paths != 8) return "sgm_paths must be 4, 5 or 8";
    if (c.threads < 0 || c.threads > 64) return "threads must be in [0, 64] (0 = the cores)";
    if (c.sgm_p2_gradient_k < 0 || c.sgm_p2_gradient_k > 255) return "sgm_p2_gradient_k must be in [0, 255]";
    if (c.sgm_uniqueness_ratio < 0 || c.sgm_uniqueness_ratio > 99) return "sgm_uniqueness_ratio must be in [0, 99] percent";
    const SgmConfig s = c.sgm_config();
    if (s.p2 <= s.p1 || s.p2 > 223) return "sgm needs p1 < p2 <= 223 (its path costs are bytes)";
  }
  if (c.p1 < 0 || c.p2 < 0 || (c.p2 != 0 && c.p2 <= c.p1)) return "p2 must exceed p1 (both >= 0; 0 = default)";
  return "";
}

SgmConfig MatcherConfig::sgm_config() const {
  SgmConfig s;
  s.num_disparities = num_disparities;
  s.paths = sgm_paths;
  s.census = sgm_census;
  if (p1 > 0) s.p1 = p1;
  if (p2 > 0) s.p2 = p2;
  s.p2_gradient_k = sgm_p2_gradient_k;
  s.uniqueness_ratio = sgm_uniqueness_ratio;
  s.disp12_max_diff = disp12_max_diff;
  s.threads = threads;
  s.simd = sgm_simd;
  return s;
}

void DisparityMatcher::init(const MatcherConfig& config, int width, int height) {
  const std::string bad = validate(config);
  if (!bad.empty()) throw std::invalid_argument("matcher: " + bad);
  config_ = config;
  const int b = config.effective_block_size();
  if (config.kind == MatcherKind::kFixedBm) {
    fixed_.init(BlockMatcherConfig{config.num_disparities, b, config.prefilter_cap, config.texture_threshold,
                                   config.uniqueness_ratio, config.fixed_bm_threads, config.disp12_max_diff},
                width, height);
    speckle_.init(width, height);
  } else if (config.kind == MatcherKind::kSgm) {
    sgm_.init(config.sgm_config(), width, height);
    speckle_.init(width, height);
  } else if (config.kind == MatcherKind::kBm) {
    auto bm = cv::StereoBM::create(config.num_disparities, b);
    bm->setMinDisparity(config.min_disparity);
    bm->setUniquenessRatio(config.uniqueness_ratio);
    bm->setTextureThreshold(config.texture_threshold);
    bm->setPreFilterType(cv::StereoBM::PREFILTER_XSOBEL);
    bm->setPreFilterCap(config.prefilter_cap);
    bm->setSpeckleWindowSize(config.speckle_window);
    // StereoBM compares speckle steps in its 1/16-pixel units.
    bm->setSpeckleRange(static_cast<int>(std::lround(config.speckle_range_px * kScale)));
    bm->setDisp12MaxDiff(config.disp12_max_diff);
    matcher_ = bm;
  } else {
    const int p1 = config.p1 > 0 ? config.p1 : 8 * b * b;
    const int p2 = config.p2 > 0 ? config.p2 : 32 * b * b;
    // StereoSGBM multiplies its speckle range by 16 itself: whole pixels here.
    matcher_ = cv::StereoSGBM::create(config.min_disparity, config.num_disparities, b, p1, p2,
                                      config.disp12_max_diff, config.prefilter_cap, config.uniqueness_ratio,
                                      config.speckle_window,
                                      static_cast<int>(std::lround(config.speckle_range_px)),
                                      cv::StereoSGBM::MODE_SGBM_3WAY);
  }
  disparity_.create(height, width, CV_16S);
}

void DisparityMatcher::compute(const cv::Mat& left, const cv::Mat& right) {
  if (config_.kind == MatcherKind::kSgm) {
    sgm_.compute(left.data, left.step[0], right.data, right.step[0], disparity_.ptr<std::int16_t>(0),
                 disparity_.step[0] / sizeof(std::int16_t));
  } else if (config_.kind == MatcherKind::kFixedBm) {
    fixed_.compute(left.data, left.step[0], right.data, right.step[0], disparity_.ptr<std::int16_t>(0),
                   disparity_.step[0] / sizeof(std::int16_t));
  } else {
    matcher_->compute(left, right, disparity_);
    return;
  }
  if (config_.speckle_window > 0) {
    speckle_.apply(disparity_.ptr<std::int16_t>(0), disparity_.step[0] / sizeof(std::int16_t), BlockMatcher::kNoMatch,
                   config_.speckle_window, static_cast<int>(std::lround(config_.speckle_range_px * kScale)));
  }
}

}  // namespace stereonav::stereo
