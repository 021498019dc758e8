// Disparity of a rectified Mono8 pair, selectable: OpenCV StereoBM, OpenCV StereoSGBM (3-way),
// stereonav's allocation-free block matcher (block_matcher.h, the StereoBM algorithm), or
// stereonav's allocation-free semi-global matcher (sgm_matcher.h, census + 4/8 paths). The matcher
// object and its CV_16S output are created at init and reused for every frame. OpenCV's matchers
// allocate inside compute() on every call (counts in docs/stereo.md), which this wrapper cannot
// prevent; kFixedBm and kSgm never allocate (their speckle filter, speckle_filter.h, is sized at init).
#pragma once

#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "stereonav/stereo/block_matcher.h"
#include "stereonav/stereo/sgm_matcher.h"
#include "stereonav/stereo/speckle_filter.h"

namespace stereonav::stereo {

enum class MatcherKind { kBm, kSgbm3Way, kFixedBm, kSgm };

const char* to_string(MatcherKind kind);
// "bm", "sgbm", "fixed-bm" or "sgm"; false for anything else.
bool parse_matcher(const std::string& text, MatcherKind* kind);

struct MatcherConfig {
  MatcherKind kind = MatcherKind::kBm;
  int min_disparity = 0;       // pixels
  int num_disparities = 64;    // pixels searched from min_disparity; a positive multiple of 16
  int block_size = 0;          // odd window side, pixels; 0 = the matcher's default (BM 15, SGBM 5)
  int uniqueness_ratio = 15;   // percent by which the best cost must beat the second best
  int texture_threshold = 10;  // BM: minimum prefiltered texture in the window (0 = off)
  int prefilter_cap = 31;      // clip of the prefiltered image (BM: 1..63; SGBM: derivative clip)
  int speckle_window = 100;    // largest blob (pixels) treated as a speckle; 0 = no speckle filter
  float speckle_range_px = 2.f;  // disparity step that splits blobs, pixels
  int p1 = 0, p2 = 0;          // smoothness penalties; 0 = the matcher's default: SGBM 8 * 1 * block^2 and
                               // 32 * 1 * block^2 (grey levels); sgm 10 and 120 (census Hamming units, libSGM's)
  int fixed_bm_threads = 2;    // kFixedBm: 1 or 2 threads (the second started at init)
  int disp12_max_diff = 1;     // left-right consistency check, pixels; < 0 = off (all matchers)
  // kSgm: paths aggregated (4, 5 or 8: SgmConfig::paths), worker threads including the caller (0 = the cores), the P2
  // gradient constant (SgmConfig::p2_gradient_k) and its own uniqueness ratio (percent; the
  // aggregated census costs are flatter than SAD, 15 % would reject good matches).
  int sgm_paths = 4;
  SgmCensus sgm_census = SgmCensus::k5x5;
  int threads = 0;
  int sgm_p2_gradient_k = 16;
  int sgm_uniqueness_ratio = 5;
  SgmSimd sgm_simd = SgmSimd::kAuto;

  // kSgm has no block: its census window is 9x7 (reported as 9).
  int effective_block_size() const {
    if (kind == MatcherKind::kSgm) return 9;
    return block_size > 0 ? block_size : (kind == MatcherKind::kSgbm3Way ? 5 : 15);
  }
  SgmConfig sgm_config() const;  // kSgm: the SgmMatcher settings these fields give
};

// Empty string when valid; otherwise which field and which rule, for error messages.
std::string validate(const MatcherConfig& config);

class DisparityMatcher {
 public:
  static constexpr float kScale = 16.f;  // OpenCV's fixed-point disparity: value / 16 pixels
  // Init-time: creates the OpenCV matcher and the width x height CV_16S output. Throws
  // std::invalid_argument for an invalid config.
  void init(const MatcherConfig& config, int width, int height);
  // left, right: rectified Mono8 of the init size. Result in disparity() (CV_16S, 1/16 pixel,
  // values below min_disparity * 16 = no match).
  void compute(const cv::Mat& left, const cv::Mat& right);
  const cv::Mat& disparity() const { return disparity_; }
  const MatcherConfig& config() const { return config_; }
  const SgmMatcher& sgm() const { return sgm_; }  // kSgm: its settings, threads and kernels in use

 private:
  MatcherConfig config_;
  cv::Ptr<cv::StereoMatcher> matcher_;  // kBm, kSgbm3Way
  BlockMatcher fixed_;                  // kFixedBm
  SgmMatcher sgm_;                      // kSgm
  SpeckleFilter speckle_;               // kFixedBm, kSgm (the OpenCV matchers filter inside compute)
  cv::Mat disparity_;
};

}  // namespace stereonav::stereo
