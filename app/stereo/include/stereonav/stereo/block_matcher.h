// stereonav's own block matcher: the StereoBM algorithm (x-Sobel prefilter, SAD over a square
// window, texture threshold, uniqueness ratio, parabolic sub-pixel fit; StereoBM fits a V) with every buffer sized
// at init, so compute() never allocates. OpenCV's StereoBM builds its scratch buffers on every
// call (docs/stereo.md); this is the matcher for the allocation-free per-frame path.
//
// Column sums are updated incrementally row by row (add the new row, drop the old one) and the
// window is slid along the row, so the cost per pixel is O(disparities), independent of the window.
// The optional left-right check reuses the same costs (one more O(disparities) pass per pixel).
// Costs fit int16 (block^2 * 2 * prefilter_cap <= 32767 is checked at init), which lets the
// compiler use 16-bit SIMD lanes; on x86-64 an AVX2 clone is selected at run time when available.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace stereonav::stereo {

struct BlockMatcherConfig {
  int num_disparities = 64;  // searched from 0, pixels; multiple of 16
  int block_size = 15;       // odd window side, pixels
  int prefilter_cap = 31;    // x-Sobel clip, 1..63
  int texture_threshold = 10;  // minimum sum of |prefiltered - cap| in the window; 0 = off
  int uniqueness_ratio = 15;   // percent; 0 = off
  int threads = 2;             // 1 or 2: a second thread, started at init, takes the lower half
  // Left-right check (StereoBM's disp12MaxDiff): a left pixel matched at d keeps its match only if
  // the right pixel x - d, matched the other way over the same costs, lands within this many pixels
  // of d. Removes most matches in occluded bands beside depth edges; < 0 = off.
  int disp12_max_diff = -1;
};

class BlockMatcher {
 public:
  BlockMatcher() = default;
  BlockMatcher(const BlockMatcher&) = delete;
  BlockMatcher& operator=(const BlockMatcher&) = delete;
  ~BlockMatcher();  // stops the worker thread

  static constexpr std::int16_t kNoMatch = -16;  // as OpenCV with min disparity 0
  // Init-time: allocates, and starts the worker thread when threads == 2. Throws std::invalid_argument for a config the int16 costs cannot hold
  // or an image narrower than num_disparities + block_size.
  void init(const BlockMatcherConfig& config, int width, int height);
  // Rectified Mono8 views of the init size (strides in bytes) -> disparity in 1/16 pixel (left x
  // matches right x - d), kNoMatch where there is none; `out_stride` in elements. Never allocates
  // (the worker is woken through a mutex and condition variable, which do not allocate).
  void compute(const std::uint8_t* left, std::size_t left_stride, const std::uint8_t* right, std::size_t right_stride,
               std::int16_t* out, std::size_t out_stride);

 private:
  // One thread's running sums over its band of rows.
  struct Band {
    std::vector<std::int16_t> columns;  // per column, per disparity: SAD summed over the window's rows
    std::vector<std::int32_t> texture;  // per column: sum of |prefiltered - cap| over the window's rows
    std::vector<std::int16_t> cost;     // per disparity: the window's SAD
    // Left-right check, per right column of the current row (reversed: index w - 1 - x_right):
    // the lowest cost any left window gave it, and at which disparity.
    std::vector<std::int16_t> right_cost, right_disp;
  };
  void match_rows(Band& band, int y_begin, int y_end, std::int16_t* out, std::size_t out_stride);
  void prefilter_right();
  void worker_loop();
  void stop_worker();

  BlockMatcherConfig config_;
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> left_;       // prefiltered left, width * height
  std::vector<std::uint8_t> right_rev_;  // prefiltered right, each row reversed (so x - d runs forward)
  std::vector<std::int16_t> zeros_;      // per disparity: 0 (the nothing-to-subtract column)
  Band bands_[2];

  // The frame handed to the worker (valid between a job's start and its finish).
  const std::uint8_t* job_right_ = nullptr;
  std::size_t job_right_stride_ = 0;
  std::int16_t* job_out_ = nullptr;
  std::size_t job_out_stride_ = 0;
  int split_row_ = 0;  // the worker matches rows [split_row_, height)
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t job_ = 0, left_ready_ = 0, right_ready_ = 0, finished_ = 0;  // frame numbers
  bool quit_ = false;
  bool worker_started_ = false;
};

}  // namespace stereonav::stereo
